#!/usr/bin/env bash
# Placeholder replaced below when the track command lands.
exit 0

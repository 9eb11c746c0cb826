#pragma once
/// @file
/// The GStreamer element `tmtrack`: a video filter that tracks one target with a tmtrack tracker, in place.
/// Registration is separate from the plugin (plugin.cpp) so that tests register the element into their own process.

#include <gst/gst.h>

G_BEGIN_DECLS

/// Registers the element factory `tmtrack` with `plugin` (nullptr: a static registration for this process).
gboolean gst_tmtrack_register(GstPlugin* plugin);

/// The plugin descriptor's init function, for gst_plugin_register_static in tests.
gboolean gst_tmtrack_plugin_init(GstPlugin* plugin);

G_END_DECLS

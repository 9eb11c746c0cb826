#!/usr/bin/env bash
# The element tmtrack beside gst-plugins-bad's cvtracker (CSRT, KCF, MedianFlow) on the same H.264 videos of real
# sequences: pipeline fps, the element's time per buffer, success AUC (docs/gstreamer.md, "Beside cvtracker").
# Usage: scripts/gst-peers.sh [BUILD_DIR] [OUT_DIR] [SEQUENCE ...]   (run it with nice: it is a timing run)
set -euo pipefail
build=${1:-build}
out=${2:-out/gst-peers}
shift $(( $# > 2 ? 2 : $# )) || true
sequences=("$@")
if ((${#sequences[@]} == 0)); then
  sequences=(OTB_Football1 OTB_Deer OTB_Bird2 OTB_Crossing OTB_Skiing OTB_Couple OTB_DragonBaby)
fi
datasets=${DATASETS:-../shared/datasets}
mkdir -p "$out"
args=()
for s in "${sequences[@]}"; do
  video=$out/$s.mp4
  if [[ ! -s $video ]]; then
    gst-launch-1.0 -q multifilesrc location="$datasets/$s/img/%04d.jpg" index=1 caps=image/jpeg,framerate=30/1 \
      ! jpegdec ! videoconvert ! x264enc speed-preset=ultrafast ! mp4mux ! filesink location="$video"
  fi
  args+=("$datasets/$s" "$video")
done
"$build/gst/tmtrack_gst_peers" "$out/peers.json" "${args[@]}" | tee "$out/peers.md"

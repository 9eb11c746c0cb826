#!/usr/bin/env bash
# `make demo`: generate the bundled default data (the `satellite` synthetic scene), track it with tmtrack's best
# tracker, and write results, CSV, JSON and an annotated video to one folder.
set -euo pipefail
tmtrack=${1:?usage: demo.sh TMTRACK_BINARY OUT_DIR}
out=${2:?usage: demo.sh TMTRACK_BINARY OUT_DIR}
tracker=${TMTRACK_DEMO_TRACKER:-dtm}

mkdir -p "$out"
scene="$out/satellite"
if [[ ! -f "$scene/groundtruth_rect.txt" ]]; then
  "$tmtrack" synth satellite "$scene" --frames 300 --seed 1
fi
echo
"$tmtrack" track "$scene" --tracker "$tracker" \
  --output "$out/$tracker.txt" --csv "$out/$tracker.csv" --json "$out/$tracker.json" --video "$out/$tracker.avi"
echo
# The TSR pipeline of Cai et al. 2015: approach 100 m -> 20 m, track, angles (Eq. 18), PD with dead zone (Eq. 19).
"$tmtrack" servo --out "$out/servo"
echo
echo "demo: results are in $out/ (open $out/$tracker.avi to watch the track;" \
  "$out/servo/angles.png and path.png for the servoing loop)"

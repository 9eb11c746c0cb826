#!/usr/bin/env bash
# `tmtrack track --show` under a virtual X server: the window shows the frame with the box, status and score (a
# screenshot compared with the annotated video's frame, which draw_track draws the same way, and the box edge at its
# place), and the key q stops the run as an interrupt does (exit 3, every output whole).
# Usage: test_show_xvfb.sh TMTRACK_CLI DATASETS_DIR. Exit 77 (CTest: skipped) without Xvfb, xdotool or ffmpeg.
set -euo pipefail
cli=$1
datasets=$2
for tool in Xvfb xdotool ffmpeg /usr/bin/python3; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool is not installed (make deps installs xvfb, xdotool, ffmpeg)"; exit 77; }
done
frame=$datasets/OTB_Football1/img/0001.jpg
[[ -f $frame ]] || { echo "SKIP: $frame is missing"; exit 77; }

dir=$(mktemp -d)
display=""
for n in $(seq 90 140); do
  if [[ ! -e /tmp/.X11-unix/X$n && ! -e /tmp/.X$n-lock ]]; then display=$n; break; fi
done
[[ -n $display ]] || { echo "FAIL: no free X display number in 90..140"; exit 1; }
Xvfb ":$display" -screen 0 640x480x24 -nolisten tcp >"$dir/xvfb.log" 2>&1 &
xvfb=$!
run=""
cleanup() {
  [[ -n $run ]] && kill "$run" 2>/dev/null || true
  kill "$xvfb" 2>/dev/null || true
  wait 2>/dev/null || true
  [[ -n ${KEEP:-} ]] || rm -rf "$dir"
}
trap cleanup EXIT
for _ in $(seq 100); do [[ -e /tmp/.X11-unix/X$display ]] && break; sleep 0.1; done
export DISPLAY=":$display"
# Under make test-sanitize the CLI is instrumented: Qt, fontconfig and the X libraries keep allocations until exit,
# which LeakSanitizer would report as the exit code; leaks of tmtrack's own code are checked by the other tests.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"

# A real frame held still, live at 30 fps for up to 100 s: the box stays where it starts, so every frame shown is
# that frame with that box.
box_x=152 box_y=104 box_w=26 box_h=43
"$cli" track "filesrc location=$frame ! jpegdec ! imagefreeze num-buffers=3000 is-live=true ! video/x-raw,framerate=30/1 ! videoconvert ! appsink" \
  -t dtm --box "$box_x,$box_y,$box_w,$box_h" --show -o "$dir/results.txt" --json "$dir/summary.json" \
  --video "$dir/annotated.avi" >"$dir/run.log" 2>&1 &
run=$!
window=""
for _ in $(seq 300); do
  window=$(xdotool search --name "tmtrack dtm" 2>/dev/null | head -1 || true)
  [[ -n $window ]] && break
  kill -0 "$run" 2>/dev/null || { cat "$dir/run.log"; echo "FAIL: tmtrack ended before its window opened"; exit 1; }
  sleep 0.1
done
[[ -n $window ]] || { echo "FAIL: no window named 'tmtrack dtm' within 30 s"; exit 1; }
sleep 2  # frames flow into the window
eval "$(xdotool getwindowgeometry --shell "$window")"
ffmpeg -v error -y -f x11grab -draw_mouse 0 -video_size "${WIDTH}x${HEIGHT}" -i ":$display+$X,$Y" -frames:v 1 "$dir/shot.png"
xdotool key --window "$window" q
set +e
wait "$run"
code=$?
set -e
run=""
cat "$dir/run.log"
[[ $code -eq 3 ]] || { echo "FAIL: exit code $code after q, expected 3 (interrupted)"; exit 1; }

/usr/bin/python3 - "$dir" "$frame" "$box_x" "$box_y" "$box_w" "$box_h" <<'PY'
import json, sys, cv2, numpy as np
d, source = sys.argv[1], sys.argv[2]
bx, by, bw, bh = map(int, sys.argv[3:])
summary = json.load(open(f"{d}/summary.json"))
frames = summary["frames"]
results = open(f"{d}/results.txt").read().split()
assert summary["interrupted"] is True, summary["interrupted"]
assert len(results) == frames > 0, (len(results), frames)
cap = cv2.VideoCapture(f"{d}/annotated.avi")
count = 0
ok, reference = cap.read()
while ok:
    count += 1
    ok, _ = cap.read()
assert count == frames, (count, frames)
shot = cv2.imread(f"{d}/shot.png")
assert shot.shape == reference.shape, (shot.shape, reference.shape)
# Below the caption (whose frame number differs) the window is the annotated frame, up to Motion JPEG's loss.
diff = np.abs(shot[40:].astype(int) - reference[40:].astype(int)).mean()
print(f"screenshot {shot.shape[1]}x{shot.shape[0]}, mean abs difference to the annotated frame below the caption: {diff:.2f}")
assert diff < 4.0, diff
# Away from the caption and the box, the window shows the frame's own pixels.
mask = np.ones(shot.shape[:2], bool)
mask[:40] = False
mask[by - 8:by + bh + 8, bx - 8:bx + bw + 8] = False
# the frame as the pipeline decodes it (GStreamer's jpegdec, not OpenCV's)
ok, frame = cv2.VideoCapture(f"filesrc location={source} ! jpegdec ! videoconvert ! appsink", cv2.CAP_GSTREAMER).read()
assert ok, "cannot decode the source frame through GStreamer"
away = np.abs(shot.astype(int) - frame.astype(int))[mask].mean()
print(f"mean abs difference to the source frame away from caption and box: {away:.3f}")
assert away < 0.01, away
# The box's left edge, green (status tracking), where the box is.
edge = shot[by + bh // 2, bx]
print("left edge pixel (BGR):", edge)
assert edge[1] > 150 and edge[2] < 100, edge
print(f"PASS: {frames} frames shown, q stopped the run with every output whole")
PY

"""Tracks one target through a video with tmtrack and prints one box per frame.

Usage: track_video.py VIDEO X Y W H [TRACKER]   (the box in the first frame, 0-based pixels; tracker default rtm)
"""
import sys

import cv2
import tmtrack

if len(sys.argv) < 6:
    sys.exit(__doc__)
video = cv2.VideoCapture(sys.argv[1])
ok, frame = video.read()
if not ok:
    sys.exit(f"cannot read {sys.argv[1]}")
tracker = tmtrack.create(sys.argv[6] if len(sys.argv) > 6 else "rtm")
tracker.init(frame, tuple(float(v) for v in sys.argv[2:6]))
i = 1
while True:
    ok, frame = video.read()
    if not ok:
        break
    i += 1
    r = tracker.update(frame)
    if r.box is None:
        print(i, r.status)
    else:
        print(i, r.status, "%.2f,%.2f,%.2f,%.2f" % r.box, "score %.3f" % r.score)

"""Tracks one target through a video with tmtrack and prints one box per frame.

Usage: track_video.py VIDEO X Y W H [TRACKER]   (the box in the first frame, 0-based pixels; tracker default rtm)
"""
import sys

import cv2
import tmtrack


def main(argv):
    if len(argv) < 6:
        return __doc__
    try:
        box = tuple(float(v) for v in argv[2:6])
    except ValueError:
        return f"X Y W H must be numbers, got {' '.join(argv[2:6])}"
    video = cv2.VideoCapture(argv[1])
    ok, frame = video.read()
    if not ok:
        return f"cannot read the video {argv[1]}"
    try:
        tracker = tmtrack.create(argv[6] if len(argv) > 6 else "rtm")
        tracker.init(frame, box)
    except (ValueError, KeyError, RuntimeError) as e:  # tmtrack's errors: a bad box, an unknown tracker
        return str(e.args[0]) if e.args else str(e)
    i = 1
    while True:
        ok, frame = video.read()
        if not ok:
            return 0
        i += 1
        r = tracker.update(frame)
        if r.box is None:
            print(i, r.status)
        else:
            print(i, r.status, "%.2f,%.2f,%.2f,%.2f" % r.box, "score %.3f" % r.score)


if __name__ == "__main__":
    sys.exit(main(sys.argv))

"""The Python module's overhead per update, against the C++ update it wraps: dtm, a 35x35 box, 640x480 frames.

For every frame, the wall time of `tracker.update(frame)` in Python (numpy frame -> cv::Mat, GIL release, lock,
result object) minus the C++ tracker's own time for the same call (`Result.update_ms`, measured inside
tmtrack::Tracker::update around the algorithm) is the overhead; both come from the same run. With --cli, the CLI
tracks the same scene and its per-frame CSV gives a second, independent C++ figure.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--frames 300] [--repeats 3] [--bgr]
       [--cli PATH]
"""
import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import tmtrack


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cli", help="the tmtrack binary, for the CLI's per-frame update times on the same scene")
    ap.add_argument("--bgr", action="store_true", help="BGR frames (H×W×3, as cv2 reads video) instead of grey")
    args = ap.parse_args()

    source = f"synth:satellite?frames={args.frames}&size=640x480"
    seq = tmtrack.open_sequence(source)
    frames = list(seq)  # grey 640x480, as the scene renders
    if args.bgr:
        frames = [np.ascontiguousarray(np.repeat(f[:, :, None], 3, axis=2)) for f in frames]
    cx = seq.groundtruth[0][0] + seq.groundtruth[0][2] / 2
    cy = seq.groundtruth[0][1] + seq.groundtruth[0][3] / 2
    box = (cx - 17.5, cy - 17.5, 35.0, 35.0)

    python_ms, cpp_ms = [], []
    for _ in range(args.repeats):
        t = tmtrack.create("dtm")
        t.init(frames[0], box)
        for f in frames[1:]:
            start = time.perf_counter()
            r = t.update(f)
            python_ms.append((time.perf_counter() - start) * 1e3)
            cpp_ms.append(r.update_ms)
    overhead = [p - c for p, c in zip(python_ms, cpp_ms)]
    med_cpp = statistics.median(cpp_ms)
    med_over = statistics.median(overhead)
    kind = "BGR" if args.bgr else "grey"
    print(f"dtm 35x35 on 640x480 {kind} frames, {len(cpp_ms)} updates ({args.repeats} x {args.frames - 1})")
    print(f"  C++ update (Result.update_ms): median {med_cpp:.4f} ms, mean {statistics.fmean(cpp_ms):.4f} ms")
    print(f"  Python update (wall):          median {statistics.median(python_ms):.4f} ms, "
          f"mean {statistics.fmean(python_ms):.4f} ms")
    print(f"  overhead per update:           median {med_over * 1e3:.1f} us, "
          f"mean {statistics.fmean(overhead) * 1e3:.1f} us")
    print(f"  overhead / C++ update:         {100 * med_over / med_cpp:.2f} % (median), "
          f"{100 * statistics.fmean(overhead) / statistics.fmean(cpp_ms):.2f} % (mean)")
    if args.cli:
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([args.cli, "track", source, "-t", "dtm", "-b", ",".join(str(v) for v in box), "--csv",
                            f"{d}/f.csv", "-q"], check=True)
            with open(f"{d}/f.csv") as fh:
                cli_ms = [float(row["update_ms"]) for row in csv.DictReader(fh)][1:]
        print(f"  CLI's C++ update (same scene): median {statistics.median(cli_ms):.4f} ms; overhead / that: "
              f"{100 * med_over / statistics.median(cli_ms):.2f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())

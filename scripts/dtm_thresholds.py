#!/usr/bin/python3
"""What sets dtm's decision thresholds, frame by frame, on OTB-layout sequences.

dtm's thresholds are m + k*s (k = 2, 3, 6), m and s the median and spread of the evidence e over the recent
tracking frames of the sequence (docs/dtm.md, "The decision layer"). The spread has two floors: a quarter of m, and a
quarter of the first frame's one-pixel misregistration disagreement u1. This script runs dtm (the Python module, the
same tracker as the CLI) over every sequence of a folder and counts, per sequence and in all, the frames on which s
was the measured spread, the floor m/4, the floor u1/4, or not yet calibrated (the first 5 tracking frames).

    PYTHONPATH=build/python /usr/bin/python3 scripts/dtm_thresholds.py ../shared/datasets [--set dtm.x=v ...]
"""
import argparse
import math
import pathlib
import sys

try:
    import tmtrack
except ImportError as e:  # the module is built by `make build` for /usr/bin/python3
    sys.exit(f"dtm_thresholds.py: cannot import tmtrack ({e}); run `make build`, then "
             "PYTHONPATH=build/python /usr/bin/python3 scripts/dtm_thresholds.py DATASETS")

SOURCES = ("measured", "m/4", "u1/4", "uncalibrated")


def source(t):
    """Which of the spread's terms set it (the largest; the measured one on a tie)."""
    if math.isnan(t["measured_spread"]):
        return "uncalibrated"
    if t["spread"] <= t["measured_spread"]:
        return "measured"
    if t["spread"] <= t["level"] / 4:
        return "m/4"
    return "u1/4"


def parse_set(values):
    params = {}
    for v in values:
        name, sep, value = v.partition("=")
        if not sep or not name.startswith("dtm."):
            sys.exit(f"dtm_thresholds.py: --set {v!r}: expected dtm.FIELD=VALUE")
        params[name[len("dtm."):]] = value
    return params


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("datasets", type=pathlib.Path, help="folder of OTB-layout sequences (img/, groundtruth_rect.txt)")
    ap.add_argument("--set", action="append", default=[], metavar="dtm.FIELD=VALUE", help="a dtm parameter")
    args = ap.parse_args()
    if not args.datasets.is_dir():
        sys.exit(f"dtm_thresholds.py: {args.datasets} is not a folder of sequences")
    folders = sorted(p for p in args.datasets.iterdir() if (p / "groundtruth_rect.txt").is_file())
    if not folders:
        sys.exit(f"dtm_thresholds.py: no OTB-layout sequence (a folder with groundtruth_rect.txt) in {args.datasets}")
    params = parse_set(args.set)
    try:
        tmtrack.create("dtm", params=params)
    except (KeyError, ValueError) as e:
        sys.exit(f"dtm_thresholds.py: --set: {e.args[0] if e.args else e}")
    total = dict.fromkeys(SOURCES, 0)
    print(f"{'sequence':28}" + "".join(f"{s:>14}" for s in SOURCES))
    for folder in folders:
        tracker = tmtrack.create("dtm", params=params)
        counts = dict.fromkeys(SOURCES, 0)
        try:
            seq = tmtrack.open_sequence(str(folder))
            truth = seq.groundtruth
            for i, frame in enumerate(seq):
                if i == 0:
                    if not truth or truth[0] is None:
                        raise ValueError("its first frame has no ground-truth box to start from")
                    tracker.init(frame, truth[0])
                    continue
                counts[source(tracker.thresholds())] += 1  # the thresholds this frame is judged by
                tracker.update(frame)
        except (RuntimeError, ValueError) as e:
            sys.exit(f"dtm_thresholds.py: sequence {folder}: {e}")
        if not any(counts.values()):
            print(f"{folder.name:28} (one frame: nothing to count)")
            continue
        n = sum(counts.values())
        print(f"{folder.name:28}" + "".join(f"{counts[s]:>8} {100 * counts[s] / n:3.0f} %" for s in SOURCES))
        for s in SOURCES:
            total[s] += counts[s]
    n = max(1, sum(total.values()))
    print(f"{'all frames':28}" + "".join(f"{total[s]:>8} {100 * total[s] / n:3.0f} %" for s in SOURCES))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""How much a tracker's OTB one-pass result depends on its exact start.

Runs `tmtrack track` on every OTB sequence of a folder from the ground truth's first box and from that box moved
by one pixel left, right, up and down (5 starts), and prints each sequence's success AUC per start, their mean and
range, and the mean over the sequences per start and of the per-sequence means. A tracker whose result flips
between starts one pixel apart has a one-pass AUC that is one draw of a wide distribution: compare settings by
the mean over starts.

`--starts 13` adds the moves by two pixels along each axis and by one along both (13 starts: a comparison of two
settings with about half the spread of 5). `--starts sre` is OTB's spatial robustness evaluation (Wu et al. 2013):
the box's centre moved by 10 % of its size in the 8 directions, and the box scaled by 0.8, 0.9, 1.1 and 1.2 about
its centre (12 starts, the unmoved one not among them).

usage: scripts/perturbed_starts.py DATASET_DIR [-t TRACKER] [-j JOBS] [--set section.field=value ...]
       [--starts 5|13|sre] [--tmtrack build/apps/tmtrack/tmtrack] [--json OUT.json]
"""
import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys
import tempfile

# A start: (dx, dy) in pixels, or (fx, fy, scale): the centre moved by fx, fy times the box's size and the box
# scaled about its centre.
STARTS = {
    "5": [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)],
    "13": [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1), (-2, 0), (2, 0), (0, -2), (0, 2), (-1, -1), (1, -1), (-1, 1),
           (1, 1)],
    "sre": [(fx, fy, 1.0) for fx, fy in ((-0.1, -0.1), (0.0, -0.1), (0.1, -0.1), (-0.1, 0.0), (0.1, 0.0),
                                         (-0.1, 0.1), (0.0, 0.1), (0.1, 0.1))] +
           [(0.0, 0.0, f) for f in (0.8, 0.9, 1.1, 1.2)],
}


def first_box(sequence_dir):
    """The ground truth's first box, 0-based (OTB files are 1-based)."""
    with open(os.path.join(sequence_dir, "groundtruth_rect.txt")) as f:
        x, y, w, h = (float(v) for v in re.split(r"[,\s]+", f.readline().strip())[:4])
    return x - 1.0, y - 1.0, w, h


def start_box(box, start):
    """The first box moved (and scaled) as `start` says (see STARTS)."""
    x, y, w, h = box
    if len(start) == 2:
        return x + start[0], y + start[1], w, h
    fx, fy, f = start
    cx, cy = x + w / 2.0 + fx * w, y + h / 2.0 + fy * h
    return cx - f * w / 2.0, cy - f * h / 2.0, f * w, f * h


def run(tmtrack, tracker, sets, sequence_dir, start):
    x, y, w, h = start_box(first_box(sequence_dir), start)
    box = f"{x:g},{y:g},{w:g},{h:g}"
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run.json")
        cmd = [tmtrack, "track", sequence_dir, "-t", tracker, "-q", f"--box={box}", "--json", out]
        for s in sets:
            cmd += ["--set", s]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
        with open(out) as f:
            return json.load(f)["auc"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dataset")
    ap.add_argument("-t", "--tracker", default="dtm")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], dest="sets")
    ap.add_argument("--starts", choices=sorted(STARTS), default="5")
    ap.add_argument("--tmtrack", default=os.path.join(os.path.dirname(__file__), "..", "build", "apps", "tmtrack",
                                                      "tmtrack"))
    ap.add_argument("--json", help="write the per-sequence, per-start AUCs here")
    args = ap.parse_args()
    sequences = sorted(d for d in os.listdir(args.dataset)
                       if os.path.isfile(os.path.join(args.dataset, d, "groundtruth_rect.txt")))
    if not sequences:
        sys.exit(f"perturbed_starts: no OTB sequence (a folder with groundtruth_rect.txt) in {args.dataset}")
    starts = STARTS[args.starts]
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {(s, i): pool.submit(run, args.tmtrack, args.tracker, args.sets, os.path.join(args.dataset, s), d)
                   for s in sequences for i, d in enumerate(starts)}
        auc = {s: [futures[(s, i)].result() for i in range(len(starts))] for s in sequences}
    print(f"{args.tracker} {' '.join(args.sets)}: success AUC per start {starts}")
    for s in sequences:
        a = auc[s]
        print(f"  {s:26s} " + " ".join(f"{v:.2f}" for v in a) +
              f"   mean {sum(a) / len(a):.3f}  range {max(a) - min(a):.2f}")
    per_start = [sum(auc[s][i] for s in sequences) / len(sequences) for i in range(len(starts))]
    means = [sum(auc[s]) / len(starts) for s in sequences]
    print("  mean over sequences per start: " + " ".join(f"{v:.3f}" for v in per_start))
    print(f"  mean of the per-sequence means: {sum(means) / len(means):.3f}"
          f"  (starts' range {max(per_start) - min(per_start):.3f};"
          f" sequences whose AUC ranges over 0.2: {sum(1 for s in sequences if max(auc[s]) - min(auc[s]) > 0.2)})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"tracker": args.tracker, "sets": args.sets, "starts": starts, "auc": auc}, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""How much a tracker's OTB one-pass result depends on its exact start.

Runs `tmtrack track` on every OTB sequence of a folder from the ground truth's first box and from that box moved
by one pixel left, right, up and down (5 starts), and prints each sequence's success AUC per start, their mean and
range, and the mean over the sequences per start and of the per-sequence means. A tracker whose result flips
between starts one pixel apart has a one-pass AUC that is one draw of a wide distribution: compare settings by
the mean over starts.

usage: scripts/perturbed_starts.py DATASET_DIR [-t TRACKER] [-j JOBS] [--set section.field=value ...]
       [--tmtrack build/apps/tmtrack/tmtrack] [--json OUT.json]
"""
import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys
import tempfile

STARTS = [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]


def first_box(sequence_dir):
    """The ground truth's first box, 0-based (OTB files are 1-based)."""
    with open(os.path.join(sequence_dir, "groundtruth_rect.txt")) as f:
        x, y, w, h = (float(v) for v in re.split(r"[,\s]+", f.readline().strip())[:4])
    return x - 1.0, y - 1.0, w, h


def run(tmtrack, tracker, sets, sequence_dir, shift):
    x, y, w, h = first_box(sequence_dir)
    box = f"{x + shift[0]:g},{y + shift[1]:g},{w:g},{h:g}"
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
    ap.add_argument("--tmtrack", default=os.path.join(os.path.dirname(__file__), "..", "build", "apps", "tmtrack",
                                                      "tmtrack"))
    ap.add_argument("--json", help="write the per-sequence, per-start AUCs here")
    args = ap.parse_args()
    sequences = sorted(d for d in os.listdir(args.dataset)
                       if os.path.isfile(os.path.join(args.dataset, d, "groundtruth_rect.txt")))
    if not sequences:
        sys.exit(f"perturbed_starts: no OTB sequence (a folder with groundtruth_rect.txt) in {args.dataset}")
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {(s, i): pool.submit(run, args.tmtrack, args.tracker, args.sets, os.path.join(args.dataset, s), d)
                   for s in sequences for i, d in enumerate(STARTS)}
        auc = {s: [futures[(s, i)].result() for i in range(len(STARTS))] for s in sequences}
    print(f"{args.tracker} {' '.join(args.sets)}: success AUC per start {STARTS}")
    for s in sequences:
        a = auc[s]
        print(f"  {s:26s} " + " ".join(f"{v:.2f}" for v in a) +
              f"   mean {sum(a) / len(a):.3f}  range {max(a) - min(a):.2f}")
    per_start = [sum(auc[s][i] for s in sequences) / len(sequences) for i in range(len(STARTS))]
    means = [sum(auc[s]) / len(STARTS) for s in sequences]
    print("  mean over sequences per start: " + " ".join(f"{v:.3f}" for v in per_start))
    print(f"  mean of the per-sequence means: {sum(means) / len(means):.3f}"
          f"  (starts' range {max(per_start) - min(per_start):.3f};"
          f" sequences whose AUC ranges over 0.2: {sum(1 for s in sequences if max(auc[s]) - min(auc[s]) > 0.2)})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"tracker": args.tracker, "sets": args.sets, "starts": STARTS, "auc": auc}, f, indent=1)


if __name__ == "__main__":
    main()

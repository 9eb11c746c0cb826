#!/usr/bin/python3
"""Claim-side figures of a `tmtrack eval` run, from its per-frame CSVs, per tracker and per half of the sequences.

For every result set under OUT/results/<tracker>/<key>/ and every sequence with a ground truth in DATASETS:

- claimed frames: status `tracking` or `reacquired` (the tracker says the target is there);
- false-claim rate: claimed frames whose box overlaps the ground truth by IoU < 0.1 (no box: IoU 0), over the
  claimed frames, pooled over the sequences;
- missed rate: unclaimed frames (any other status) whose box overlaps the ground truth by IoU >= 0.5, over the
  unclaimed frames (a box the tracker had but did not claim);
- ms/frame: the update time (`update_ms`) of every frame after the first, pooled (frame-weighted, as the eval's
  summary);
- AUC and precision@20 per sequence, as the eval's OTB protocol computes them (success AUC: the mean over the
  thresholds 0, 0.05, ..., 1 of the share of frames with IoU > threshold; precision@20: centre error <= 20 px; a
  frame without a box has IoU 0 and an infinite error), averaged over the sequences of the half. Computed here from
  the result files (every scored frame, the first included, as the eval), so a run still in progress can be read.

Frames without a valid ground-truth box (NaN) and the first frame (the initial box) are left out. The halves are
the sequences' sorted names: the first half (`dev`, the first ceil(n/2)... by default the first 10 of 19) and the rest
(`held-out`); `--dev N` changes the split.

    /usr/bin/python3 scripts/rtm_claims.py OUT DATASETS [--dev 10] [--above tm]
"""
import argparse
import csv
import math
import pathlib
import sys


def read_gt(path):
    boxes = []
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line:
            continue
        v = [float(x) for x in line.replace("\t", ",").split(",")[:4]]
        boxes.append((v[0] - 1.0, v[1] - 1.0, v[2], v[3]))  # OTB 1-based to 0-based
    return boxes


def iou(a, b):
    if a is None or any(math.isnan(x) for x in a) or a[2] <= 0 or a[3] <= 0:
        return 0.0
    w = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
    h = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    return inter / (a[2] * a[3] + b[2] * b[3] - inter)


def sequence_counts(frames_csv, gt):
    c = {"claimed": 0, "false": 0, "unclaimed": 0, "missed": 0, "ms": 0.0, "timed": 0}
    ious, hits = [], 0
    with frames_csv.open() as f:
        for i, row in enumerate(csv.DictReader(f)):
            if i < len(gt) and not any(math.isnan(x) for x in gt[i]):
                box = tuple(float(row[k]) for k in ("x", "y", "w", "h"))
                ious.append(iou(box, gt[i]))
                if not any(math.isnan(x) for x in box):
                    g = gt[i]
                    hits += math.hypot(box[0] + box[2] / 2 - g[0] - g[2] / 2, box[1] + box[3] / 2 - g[1] - g[3] / 2) <= 20
            if i == 0:
                continue
            if row.get("update_ms") not in (None, "", "nan"):
                c["ms"] += float(row["update_ms"])
                c["timed"] += 1
            if i >= len(gt) or any(math.isnan(x) for x in gt[i]):
                continue
            box = tuple(float(row[k]) for k in ("x", "y", "w", "h"))
            overlap = iou(box, gt[i])
            if row["status"] in ("tracking", "reacquired"):
                c["claimed"] += 1
                c["false"] += overlap < 0.1
            else:
                c["unclaimed"] += 1
                c["missed"] += overlap >= 0.5
    thresholds = [t * 0.05 for t in range(21)]
    c["auc"] = sum(sum(1 for v in ious if v > t) for t in thresholds) / (len(thresholds) * len(ious)) if ious else 0
    c["p20"] = hits / len(ious) if ious else 0.0
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", type=pathlib.Path, help="the --out folder of a `tmtrack eval` run")
    ap.add_argument("datasets", type=pathlib.Path, help="the DATASET_DIR of that run")
    ap.add_argument("--dev", type=int, default=10, help="the first this many sequences (sorted) are the dev half")
    ap.add_argument("--above", default="tm", help="count the sequences on which each set's AUC beats this tracker's")
    args = ap.parse_args()
    results = args.out / "results"
    if not results.is_dir():
        sys.exit(f"rtm_claims.py: {results} not found: give the --out folder of a `tmtrack eval` run")
    sequences = sorted(p.name for p in args.datasets.iterdir() if (p / "groundtruth_rect.txt").is_file())
    if not sequences:
        sys.exit(f"rtm_claims.py: no OTB-layout sequence (a folder with groundtruth_rect.txt) in {args.datasets}")
    halves = {"dev": sequences[: args.dev], "held-out": sequences[args.dev:], "all": sequences}
    sets = sorted(k for t in results.iterdir() for k in t.iterdir() if k.is_dir())
    names = {k: k.parent.name if sum(1 for j in sets if j.parent == k.parent) == 1 else f"{k.parent.name}@{k.name}"
             for k in sets}
    per_seq, all_counts = {}, {}
    for key in sets:
        counts = {}
        for seq in sequences:
            csv_path = key / f"{seq}_frames.csv"
            gt_path = args.datasets / seq / "groundtruth_rect.txt"
            if csv_path.is_file() and gt_path.is_file():
                counts[seq] = sequence_counts(csv_path, read_gt(gt_path))
                per_seq[(names[key], seq)] = {"auc": counts[seq]["auc"], "precision20": counts[seq]["p20"]}
        all_counts[key] = counts
    rows = []
    for key in sets:
        name, counts = names[key], all_counts[key]
        for half, seqs in halves.items():
            seqs = [s for s in seqs if s in counts and (name, s) in per_seq]
            if not seqs:
                continue
            tot = {k: sum(counts[s][k] for s in seqs) for k in counts[seqs[0]]}
            auc = sum(per_seq[(name, s)]["auc"] for s in seqs) / len(seqs)
            p20 = sum(per_seq[(name, s)]["precision20"] for s in seqs) / len(seqs)
            above = sum(1 for s in seqs if (args.above, s) in per_seq and
                        per_seq[(name, s)]["auc"] > per_seq[(args.above, s)]["auc"])
            rows.append((name, half, len(seqs), auc, p20,
                         tot["false"] / tot["claimed"] if tot["claimed"] else float("nan"),
                         tot["missed"] / tot["unclaimed"] if tot["unclaimed"] else float("nan"),
                         tot["claimed"], tot["unclaimed"],
                         tot["ms"] / tot["timed"] if tot["timed"] else float("nan"), above))
    print(f"| tracker | half | seq | AUC | P@20 | false-claim | missed | claimed | unclaimed | ms/frame | "
          f"AUC > {args.above} |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.3f} | {r[4]:.3f} | {100 * r[5]:.1f} % | {100 * r[6]:.1f} % | "
              f"{r[7]} | {r[8]} | {r[9]:.2f} | {r[10]} |")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Fits the target model's confidence (include/tmtrack/track/target_model.hpp) and judges it on held-out sequences.

Reads a `tmtrack eval` output folder (the tracker's `_frames.csv`, run with `dtm.target_model=false` so that the
boxes and statuses are the tracker's own), computes for every frame with a box the two terms of the target model
exactly as src/track/target_model.cpp does (the same roundings), and fits, on the development half of the dataset
(the first 10 sequences in sorted order), a logistic model of P(IoU >= 0.1 | terms) for each set of terms (both,
appearance only, colour only) by Newton's method. Prints the coefficients and, for each half, the false-claim rate
(claimed frames with IoU < 0.1 over claimed frames) and the share of on-target frames (IoU >= 0.5) kept if the
claim is made at confidence >= 0.5, as the tracker then makes it.

usage: scripts/target_model_fit.py EVAL_DIR [--tracker dtm] [--dataset ../shared/datasets] [--csv FEATURES.csv]
"""
import argparse
import csv
import glob
import math
import os
import sys

try:
    import cv2
    import numpy as np
except ImportError as e:  # Debian: python3-opencv python3-numpy (make deps installs them)
    sys.exit(f"target_model_fit.py: {e}; run it with /usr/bin/python3 after `make deps`")

LEVELS, SHIFT = 16, 4
MIN_PATCH, MAX_PATCH = 8, 32
CLAIMED = ("tracking", "reacquired")
TERMS = {"both": ("appearance", "colour"), "appearance": ("appearance",), "colour": ("colour",)}


def round_half_up(v):
    return int(math.floor(v + 0.5))


def appearance_patch(grey, box, size):
    x, y = round_half_up(box[0]), round_half_up(box[1])
    w, h = max(1, round_half_up(box[2])), max(1, round_half_up(box[3]))
    H, W = grey.shape
    x0, y0, x1, y1 = max(0, x), max(0, y), min(W, x + w), min(H, y + h)
    if x1 <= x0 or y1 <= y0:
        pixels = np.full((h, w), grey[min(max(y, 0), H - 1), min(max(x, 0), W - 1)], np.uint8)
    else:
        pixels = np.pad(grey[y0:y1, x0:x1], ((y0 - y, y + h - y1), (x0 - x, x + w - x1)), mode="edge")
    p = cv2.resize(pixels, size, interpolation=cv2.INTER_AREA).astype(np.float64)
    p -= p.mean()
    n = np.linalg.norm(p)
    return p / n if n > 1e-6 else p * 0.0


def extent(box, margin, shape):
    H, W = shape[:2]
    x0, y0 = max(0, math.floor(box[0] - margin)), max(0, math.floor(box[1] - margin))
    x1 = min(W, math.floor(box[0] + box[2] + margin))
    y1 = min(H, math.floor(box[1] + box[3] + margin))
    return x0, y0, max(x0, x1), max(y0, y1)


def quantised(bgr):
    q = (bgr >> SHIFT).astype(np.int64)
    return (q[..., 0] * LEVELS + q[..., 1]) * LEVELS + q[..., 2]


class Model:
    def __init__(self, bgr, box):
        self.size = (min(max(round_half_up(box[2]), MIN_PATCH), MAX_PATCH),
                     min(max(round_half_up(box[3]), MIN_PATCH), MAX_PATCH))
        self.first = appearance_patch(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY), box, self.size)
        q = quantised(bgr)
        ix0, iy0, ix1, iy1 = extent(box, 0.0, bgr.shape)
        ox0, oy0, ox1, oy1 = extent(box, 0.5 * max(box[2], box[3]), bgr.shape)
        obj = np.bincount(q[iy0:iy1, ix0:ix1].ravel(), minlength=LEVELS ** 3).astype(np.float64)
        allc = np.bincount(q[oy0:oy1, ox0:ox1].ravel(), minlength=LEVELS ** 3).astype(np.float64)
        sur = allc - obj
        po = obj / max(1.0, obj.sum())
        ps = sur / max(1.0, sur.sum())
        self.likelihood = ((po + 1e-6) / (po + ps + 2e-6)).astype(np.float32)

    def terms(self, bgr, box):
        appearance = float((self.first * appearance_patch(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY), box,
                                                          self.size)).sum())
        ix0, iy0, ix1, iy1 = extent(box, 0.0, bgr.shape)
        if ix1 <= ix0 or iy1 <= iy0:
            return appearance, 0.0
        ox0, oy0, ox1, oy1 = extent(box, 0.5 * max(box[2], box[3]), bgr.shape)
        q = quantised(bgr[oy0:oy1, ox0:ox1])
        lik = self.likelihood[q].astype(np.float64)
        all_sum = lik.sum()
        in_sum = lik[iy0 - oy0:iy1 - oy0, ix0 - ox0:ix1 - ox0].sum()
        n_in = (ix1 - ix0) * (iy1 - iy0)
        n_around = lik.size - n_in
        around = (all_sum - in_sum) / n_around if n_around > 0 else 0.5
        return appearance, in_sum / n_in - around


def ground_truth(seq_dir):
    rows = []
    with open(os.path.join(seq_dir, "groundtruth_rect.txt")) as f:
        for line in f:
            v = [float(t) for t in line.replace("\t", ",").replace(" ", ",").strip().split(",") if t]
            rows.append((v[0] - 1.0, v[1] - 1.0, v[2], v[3]))
    return rows


def iou(a, b):
    if any(math.isnan(v) for v in b):
        return float("nan")
    iw = max(0.0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0]))
    ih = max(0.0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
    inter = iw * ih
    union = a[2] * a[3] + b[2] * b[3] - inter
    return inter / union if union > 0 else 0.0


def features(eval_dir, tracker, dataset):
    paths = sorted(glob.glob(os.path.join(eval_dir, "results", tracker, "*", "*_frames.csv")))
    if not paths:
        sys.exit(f"target_model_fit.py: no {tracker} results under {eval_dir}/results/{tracker}/: "
                 f"run `tmtrack eval {dataset} --trackers {tracker} --out {eval_dir}` first")
    rows = []
    for path in paths:
        seq = os.path.basename(path)[:-len("_frames.csv")]
        seq_dir = os.path.join(dataset, seq)
        gt = ground_truth(seq_dir)
        with open(os.path.join(seq_dir, "frames.txt")) as f:
            images = [os.path.join(seq_dir, "img", line.strip()) for line in f if line.strip()]
        first = cv2.imread(images[0], cv2.IMREAD_COLOR)
        model = Model(first, gt[0])
        with open(path) as f:
            for r in csv.DictReader(f):
                i = int(r["frame"]) - 1  # the CSV's frames are 1-based
                if i == 0:
                    continue
                try:
                    box = tuple(float(r[k]) for k in ("x", "y", "w", "h"))
                except ValueError:
                    continue
                if any(math.isnan(v) for v in box):
                    continue
                a, c = model.terms(cv2.imread(images[i], cv2.IMREAD_COLOR), box)
                rows.append({"seq": seq, "frame": i, "status": r["status"], "iou": iou(box, gt[i]),
                             "appearance": a, "colour": c})
    return rows


def fit(X, y):
    Xb = np.hstack([X, np.ones((len(X), 1))])
    beta = np.zeros(Xb.shape[1])
    for _ in range(100):
        p = 1.0 / (1.0 + np.exp(-Xb @ beta))
        H = Xb.T @ (Xb * (p * (1 - p))[:, None]) + 1e-9 * np.eye(len(beta))
        step = np.linalg.solve(H, Xb.T @ (y - p))
        beta += step
        if np.abs(step).max() < 1e-10:
            break
    return beta


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("eval_dir")
    ap.add_argument("--tracker", default="dtm")
    ap.add_argument("--dataset", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                                      "shared", "datasets"))
    ap.add_argument("--csv", help="also write the per-frame terms here")
    args = ap.parse_args()
    if not os.path.isdir(args.dataset):
        sys.exit(f"target_model_fit.py: dataset folder {args.dataset} does not exist: pass --dataset DIR")
    seqs = sorted(d for d in os.listdir(args.dataset) if os.path.isdir(os.path.join(args.dataset, d)))
    dev = set(seqs[:10])
    rows = [r for r in features(args.eval_dir, args.tracker, args.dataset) if not math.isnan(r["iou"])]
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    claimed = [r for r in rows if r["status"] in CLAIMED]
    print(f"{len(claimed)} claimed frames of {args.tracker} ({sum(r['seq'] in dev for r in claimed)} in the "
          f"development half: {', '.join(sorted(dev))})")
    for half, members in (("development", dev), ("held out", set(seqs) - dev)):
        part = [r for r in claimed if r["seq"] in members]
        off = sum(r["iou"] < 0.1 for r in part)
        print(f"  {half}: false-claim rate as the tracker claims: {off / max(1, len(part)):.1%} ({off} of {len(part)})")
    for name, terms in TERMS.items():
        train = [r for r in claimed if r["seq"] in dev]
        beta = fit(np.array([[r[t] for t in terms] for r in train]), np.array([r["iou"] >= 0.1 for r in train], float))
        print(f"{name}: " + ", ".join(f"{t} {b:.3f}" for t, b in zip(terms + ("bias",), beta)))
        for half, members in (("development", dev), ("held out", set(seqs) - dev)):
            part = [r for r in claimed if r["seq"] in members]
            X = np.array([[r[t] for t in terms] + [1.0] for r in part])
            keep = 1.0 / (1.0 + np.exp(-X @ beta)) >= 0.5
            ious = np.array([r["iou"] for r in part])
            fc = (ious[keep] < 0.1).mean() if keep.any() else float("nan")
            kept = (keep & (ious >= 0.5)).sum() / max(1, (ious >= 0.5).sum())
            print(f"  {half}: false-claim rate {fc:.1%} ({(ious[keep] < 0.1).sum()} of {keep.sum()}), "
                  f"on-target frames (IoU >= 0.5) still claimed {kept:.1%}")


if __name__ == "__main__":
    main()

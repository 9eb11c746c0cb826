#!/usr/bin/python3
"""Success AUC (mean over IoU thresholds 0..1 step 0.05 of the share of frames with IoU > t, frames after the first),
false-claim and missed rates of every result set of a `tmtrack eval` folder, from its _frames.csv alone, with the
development half (the first 10 sequences of the dataset in sorted order) and the held-out half apart.
usage: scripts/frames_claims.py EVAL_DIR [-v]   (the dataset: ../shared/datasets beside the checkout)"""
import csv, glob, os, sys, math
import numpy as np
DS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "datasets")
SEQS = sorted(d for d in os.listdir(DS) if os.path.isdir(os.path.join(DS, d)))
DEV = set(SEQS[:10])
def gt(seq):
    rows = []
    for line in open(os.path.join(DS, seq, "groundtruth_rect.txt")):
        v = [float(x) for x in line.replace("\t", ",").replace(" ", ",").strip().split(",") if x]
        rows.append((v[0]-1, v[1]-1, v[2], v[3]))
    return rows
def iou(a, b):
    iw = max(0, min(a[0]+a[2], b[0]+b[2]) - max(a[0], b[0])); ih = max(0, min(a[1]+a[3], b[1]+b[3]) - max(a[1], b[1]))
    i = iw*ih; u = a[2]*a[3] + b[2]*b[3] - i
    return i/u if u > 0 else 0
run = sys.argv[1]
verbose = len(sys.argv) > 2
for tdir in sorted(glob.glob(os.path.join(run, "results", "*", "*"))):
    name = tdir.split("/")[-2] + "@" + tdir.split("/")[-1][:4]
    tot = {"dev": [0,0,0,0,[],0], "held": [0,0,0,0,[],0]}
    for path in sorted(glob.glob(os.path.join(tdir, "*_frames.csv"))):
        seq = os.path.basename(path)[:-11]; g = gt(seq)
        c = off = unc = miss = 0; ious = []; ms = 0.0
        for r in csv.DictReader(open(path)):
            i = int(r["frame"]) - 1
            if i == 0: continue
            try: b = tuple(float(r[k]) for k in "xywh")
            except ValueError: b = (float('nan'),)*4
            v = 0.0 if any(math.isnan(x) for x in b) else iou(b, g[i])
            ious.append(v); ms += float(r["update_ms"] or 0)
            if r["status"] in ("tracking", "reacquired"):
                c += 1; off += v < 0.1
            else:
                unc += 1; miss += v >= 0.5
        ious = np.array(ious); auc = np.mean([(ious > t).mean() for t in np.arange(0, 1.0001, 0.05)])
        h = "dev" if seq in DEV else "held"
        T = tot[h]; T[0] += c; T[1] += off; T[2] += unc; T[3] += miss; T[4].append(auc); T[5] += ms
        if verbose: print(f"  {name} {seq:28s} auc {auc:.3f} claimed {c:4d} fc {off/max(1,c):6.1%} unclaimed {unc:4d} missed {miss/max(1,unc):6.1%}")
    allc = sum(tot[h][0] for h in tot); alloff = sum(tot[h][1] for h in tot); allu = sum(tot[h][2] for h in tot); allm = sum(tot[h][3] for h in tot)
    aucs = tot["dev"][4] + tot["held"][4]
    print(f"{name}: AUC {np.mean(aucs):.3f} (dev {np.mean(tot['dev'][4]):.3f} held {np.mean(tot['held'][4]):.3f}) "
          f"false-claim {alloff/max(1,allc):.1%} ({alloff}/{allc}; dev {tot['dev'][1]/max(1,tot['dev'][0]):.1%} held {tot['held'][1]/max(1,tot['held'][0]):.1%}) "
          f"missed {allm/max(1,allu):.1%} ({allm}/{allu})")

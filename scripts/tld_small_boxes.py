#!/usr/bin/python3
"""How much OpenCV 4.6's own TLD (cv2.legacy.TrackerTLD, no tmtrack code) costs on small initial boxes.

For each frame size and box of a grid, a child process reads the first two frames of an OTB sequence (resized to
the frame size), initialises TLD on a box of that size centred on the ground truth's first box and runs one update
(what `tmtrack track SEQ -t tld --box ... -n 2` does). The child runs under a CPU-time limit (RLIMIT_CPU: the
figures are CPU seconds, so the load of a shared machine does not change them), an address-space limit, and
`timeout -s KILL` on the wall clock, so no case can hang or exhaust the machine. One line per case: the frame and box
sizes, the ratio of frame pixels to box pixels (TLD scans windows of the box's shape in steps of a tenth of its
sides, about 100 windows per scale per unit of this ratio), the CPU seconds of init and of the update and the peak
memory, or the limit the case ran into.

usage: scripts/tld_small_boxes.py [SEQUENCE_DIR] [--grid small|boundary] [--cpu-limit SECONDS] [--memory-gb GB]
       [--wall-limit SECONDS]   (defaults: ../shared/datasets/OTB_Deer, small, 20 CPU seconds, 4 GB, 1200 s)
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import time

# (frame size, boxes). "small": OTB_Deer's own 704x400, and the same frames at a quarter of the size, where the same
# small boxes are a 16 times smaller part of the frame. "boundary": around the frame/box ratio where TLD stops
# returning on 704x400 (between 4x4 and 3x3), on 704x400 and on the frames at twice the size.
GRIDS = {
    "small": [((704, 400), [(1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (6, 6), (8, 8), (10, 10), (12, 12), (16, 16),
                            (20, 20), (1, 5), (5, 1), (2, 10), (10, 2), (3, 20), (1, 40), (40, 1)]),
              ((176, 100), [(1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (1, 5), (5, 1)])],
    "boundary": [((704, 400), [(4, 3), (3, 4), (3, 5), (5, 3), (2, 8), (8, 2), (2, 7)]),
                 ((1408, 800), [(8, 8), (7, 7), (6, 6), (6, 8), (4, 16)])],
}


def child(seq, fw, fh, bw, bh, cpu_limit, memory_gb):
    memory = int(memory_gb * 2**30)
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    resource.setrlimit(resource.RLIMIT_CPU, (int(cpu_limit), int(cpu_limit) + 5))
    import cv2
    originals = [cv2.imread(os.path.join(seq, "img", "%04d.jpg" % i)) for i in (1, 2)]
    h0, w0 = originals[0].shape[:2]
    frames = [cv2.resize(f, (fw, fh)) for f in originals]
    with open(os.path.join(seq, "groundtruth_rect.txt")) as f:
        gx, gy, gw, gh = [float(v) for v in f.readline().replace(",", " ").split()[:4]]
    cx, cy = (gx - 1 + gw / 2) * fw / w0, (gy - 1 + gh / 2) * fh / h0
    box = (min(max(0, round(cx - bw / 2)), fw - bw), min(max(0, round(cy - bh / 2)), fh - bh), bw, bh)
    tracker = cv2.legacy.TrackerTLD_create()
    t0 = time.process_time()
    tracker.init(frames[0], box)
    t1 = time.process_time()
    tracker.update(frames[1])
    t2 = time.process_time()
    print(json.dumps({"init_s": t1 - t0, "update_s": t2 - t1,
                      "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sequence", nargs="?", default="../shared/datasets/OTB_Deer")
    ap.add_argument("--cpu-limit", type=float, default=20.0)
    ap.add_argument("--memory-gb", type=float, default=4.0)
    ap.add_argument("--wall-limit", type=float, default=1200.0)
    ap.add_argument("--grid", choices=sorted(GRIDS), default="small")
    ap.add_argument("--child", nargs=4, type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.sequence, *a.child, a.cpu_limit, a.memory_gb)
        return
    print("frame     box     frame/box  init_cpu_s  update_cpu_s  peak_MB  outcome", flush=True)
    for (fw, fh), boxes in GRIDS[a.grid]:
        for bw, bh in boxes:
            cmd = ["timeout", "-s", "KILL", "%g" % a.wall_limit, sys.executable, os.path.abspath(__file__),
                   a.sequence, "--cpu-limit", str(a.cpu_limit), "--memory-gb", str(a.memory_gb),
                   "--child", str(fw), str(fh), str(bw), str(bh)]
            r = subprocess.run(cmd, capture_output=True, text=True)
            head = "%-9s %-7s %9.0f" % ("%dx%d" % (fw, fh), "%dx%d" % (bw, bh), fw * fh / (bw * bh))
            if r.returncode == 0:
                j = json.loads(r.stdout.strip().splitlines()[-1])
                print("%s  %10.2f  %12.2f  %7.0f  returned" % (head, j["init_s"], j["update_s"], j["peak_mb"]),
                      flush=True)
                continue
            if r.returncode in (-24, 128 + 24, 152):  # SIGXCPU
                outcome = "over %g CPU s" % a.cpu_limit
            elif r.returncode in (124, 137, -9):
                outcome = "over %g s wall" % a.wall_limit
            else:
                last = (r.stderr.strip().splitlines() or [""])[-1]
                outcome = "failed (%d): %s" % (r.returncode, last[:90])
            print("%s  %10s  %12s  %7s  %s" % (head, "-", "-", "-", outcome), flush=True)


if __name__ == "__main__":
    main()

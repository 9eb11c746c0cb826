#!/usr/bin/env bash
# The README's library examples print what the examples print: makes the README's 100-frame satellite video (the
# recipe the README gives), runs examples/python/track_video.py on it with the README's arguments, and compares,
# exactly, every output line the README shows (under the Python and the C++ example; PackageExamples checks that
# the C++ example prints the Python example's lines) and the success AUC and precision@20 it quotes.
# With --update, rewrites those README lines from this run instead (after a change of a tracker's boxes or scores).
#
# Usage: scripts/readme_examples.sh [--update] [BUILD_DIR]     (BUILD_DIR default: build; run from anywhere)
# Exit 0 when the README matches (or was updated), 1 when it does not (the differences are printed), 2 on bad use.
set -euo pipefail
update=0
if [[ ${1:-} == --update ]]; then
  update=1
  shift
fi
source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$source_dir/build}
if [[ ! -d $build/python ]]; then
  echo "readme_examples.sh: no Python module in '$build/python'; build first (make build) or pass the build folder" >&2
  exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
PYTHONPATH=$build/python exec /usr/bin/python3 - "$source_dir" "$work" "$update" <<'PY'
import re
import subprocess
import sys
from pathlib import Path

import cv2
import tmtrack

source, work, update = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3] == "1"
readme_path = source / "README.md"
readme = readme_path.read_text()

# The video, as the README makes it.
video = work / "satellite.avi"
scene = tmtrack.make_scene("satellite", frames=100)
first = scene.render(1)
writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 25.0, (first.shape[1], first.shape[0]), True)
for i in range(1, 101):
    writer.write(cv2.cvtColor(scene.render(i), cv2.COLOR_GRAY2BGR))
writer.release()

# The command lines the README shows, each followed by its output lines up to the closing fence.
commands = [
    r"\$ PYTHONPATH=build/python /usr/bin/python3 examples/python/track_video\.py satellite\.avi ([\d ]+) (\w+)\n",
    r"\$ build-example/track_video satellite\.avi ([\d ]+) (\w+)\n",
]
blocks = []
for pattern in commands:
    m = re.search(pattern + r"((?:.*\n)*?)```", readme)
    if not m:
        sys.exit(f"readme_examples.sh: README.md has no example output after a line matching {pattern!r}")
    blocks.append(m)
args = {(m.group(1), m.group(2)) for m in blocks}
if len(args) != 1:
    sys.exit(f"readme_examples.sh: the README's two examples run with different arguments: {sorted(args)}")
box, tracker = args.pop()
run = subprocess.run([sys.executable, str(source / "examples/python/track_video.py"), str(video), *box.split(),
                      tracker], capture_output=True, text=True, check=False)
if run.returncode != 0:
    sys.exit(f"readme_examples.sh: the Python example failed (exit {run.returncode}):\n{run.stderr}")
printed = {line.split(" ", 1)[0]: line for line in run.stdout.splitlines()}

# The AUC and precision@20 the README quotes, from tmtrack.score of the printed boxes (frame 1: the initial box).
results = [tuple(float(v) for v in box.split())]
for i in range(2, 101):
    fields = printed[str(i)].split()
    results.append(tuple(float(v) for v in fields[2].split(",")) if len(fields) > 2 else None)
truth = [tuple(scene.truth(i)["box"]) for i in range(1, 101)]
s = tmtrack.score(results, truth)
quoted = "(success AUC %.3f and precision@20 %.1f against the scene's truth" % (s["auc"], s["precision20"])
quote_pattern = r"\(success AUC [\d.]+ and precision@20 [\d.]+ against the scene's truth"

failures = []
new = readme
for m in reversed(blocks):  # from the end, so the earlier block's offsets stay valid
    shown = m.group(3).splitlines()
    lines = []
    for line in shown:
        if line == "...":
            lines.append(line)
            continue
        frame = line.split(" ", 1)[0]
        actual = printed.get(frame)
        if actual is None:
            failures.append(f"README line {line!r}: the example printed no frame {frame}")
            lines.append(line)
        else:
            if actual != line:
                failures.append(f"README: {line!r}\nexample: {actual!r}")
            lines.append(actual)
    new = new[:m.start(3)] + "".join(l + "\n" for l in lines) + new[m.end(3):]
found = re.search(quote_pattern, new)
if not found:
    failures.append("README.md quotes no '(success AUC … and precision@20 … against the scene's truth'")
elif found.group(0) != quoted:
    failures.append(f"README: {found.group(0)!r}\nscored: {quoted!r}")
    new = new[:found.start()] + quoted + new[found.end():]

if update:
    if new != readme:
        tmp = readme_path.with_suffix(".md.partial")
        tmp.write_text(new)
        tmp.replace(readme_path)
        print(f"readme_examples.sh: README.md updated ({len(failures)} lines changed)")
    else:
        print("readme_examples.sh: README.md already matches the examples")
    sys.exit(0)
if failures:
    print("readme_examples.sh: the README's example output differs from what the example prints now "
          "(scripts/readme_examples.sh --update rewrites it):", file=sys.stderr)
    for f in failures:
        print(f, file=sys.stderr)
    sys.exit(1)
print(f"readme_examples.sh: the README's example lines and scores are the example's ({tracker}, box {box})")
PY

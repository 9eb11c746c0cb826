#!/usr/bin/env bash
# Installs tmtrack to a temporary prefix and uses it as an outside project would: builds examples/cpp with
# find_package(tmtrack) and with pkg-config, runs it on a video, and runs examples/python on the same video with the
# installed Python module. Both examples must print the same boxes.
# Usage: consumer.sh BUILD_DIR SOURCE_DIR PYTHON
set -euo pipefail
build=$1 source=$2 python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" >/dev/null
test -f "$prefix/lib/cmake/tmtrack/tmtrackConfig.cmake"
test -f "$prefix/lib/cmake/tmtrack/tmtrackConfigVersion.cmake"
test -f "$prefix/include/tmtrack/version.hpp"
test -x "$prefix/bin/tmtrack"
"$prefix/bin/tmtrack" --version

# The C++ example, built against the prefix only (a fresh project: nothing of the source tree on its paths).
cmake -S "$source/examples/cpp" -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/example" >/dev/null

# The same example through pkg-config.
pkg_flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs tmtrack)
pc_version=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --modversion tmtrack)
test "$pc_version" = "$("$prefix/bin/tmtrack" --version | cut -d' ' -f2)"
# shellcheck disable=SC2086
c++ -O1 -Wno-deprecated-enum-enum-conversion "$source/examples/cpp/track_video.cpp" -o "$work/track_video_pc" $pkg_flags

# A 20-frame BGR video of the satellite scene, written with cv2 from the installed Python module's scene.
pythonpath=$(find "$prefix/lib" -name 'tmtrack*.so' -path '*-packages*' -printf '%h\n' | head -1)
test -n "$pythonpath"
box=$(PYTHONPATH=$pythonpath "$python" - "$work/sat.avi" <<'PY'
import sys
import cv2
import tmtrack
scene = tmtrack.make_scene("satellite", frames=20, size=(320, 240), seed=1)
writer = cv2.VideoWriter(sys.argv[1], cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (320, 240), True)
for i in range(1, 21):
    writer.write(cv2.cvtColor(scene.render(i), cv2.COLOR_GRAY2BGR))
writer.release()
print(" ".join("%.2f" % v for v in scene.truth(1)["box"]))
PY
)
# shellcheck disable=SC2086
"$work/example/track_video" "$work/sat.avi" $box >"$work/cpp.txt"
# shellcheck disable=SC2086
"$work/track_video_pc" "$work/sat.avi" $box >"$work/cpp_pc.txt"
# shellcheck disable=SC2086
PYTHONPATH=$pythonpath "$python" "$source/examples/python/track_video.py" "$work/sat.avi" $box >"$work/py.txt"
head -3 "$work/cpp.txt"
test "$(wc -l <"$work/cpp.txt")" -eq 19
test "$(grep -c ' tracking ' "$work/cpp.txt")" -ge 15
diff "$work/cpp.txt" "$work/cpp_pc.txt"
diff "$work/cpp.txt" "$work/py.txt"
echo "package and examples: 1 passed, 0 failed"

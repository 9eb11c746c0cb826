#!/usr/bin/env bash
# Installs tmtrack to a temporary prefix and uses it as an outside project would: builds examples/cpp with
# find_package(tmtrack) and with pkg-config (-Wall -Wextra, and not one warning: the dependencies' headers are system
# headers), runs it on a video, and runs examples/python on the same video with the installed Python module. Both
# examples must print the same boxes, and on bad input (a box value that is no number, a box outside the frame) both
# must print the message and exit 1, without a crash or a traceback.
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
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_CXX_FLAGS="-Wall -Wextra" >/dev/null
cmake --build "$work/example" >"$work/cmake-build.txt"
if grep -q "warning:" "$work/cmake-build.txt"; then
  echo "the example built with find_package(tmtrack) and -Wall -Wextra has warnings:" >&2
  cat "$work/cmake-build.txt" >&2
  exit 1
fi

# The same example through pkg-config.
pkg_flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs tmtrack)
pc_version=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --modversion tmtrack)
test "$pc_version" = "$("$prefix/bin/tmtrack" --version | cut -d' ' -f2)"
# shellcheck disable=SC2086
c++ -O1 -Wall -Wextra "$source/examples/cpp/track_video.cpp" -o "$work/track_video_pc" $pkg_flags \
  2>"$work/pc-build.txt"
if [[ -s "$work/pc-build.txt" ]]; then
  echo "the example built with pkg-config's flags and -Wall -Wextra has warnings ($(grep -c "warning:" \
    "$work/pc-build.txt") of them; pkg-config --cflags tmtrack: $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" \
    pkg-config --cflags tmtrack)):" >&2
  head -20 "$work/pc-build.txt" >&2
  exit 1
fi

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

# Bad input: the message and exit 1 (no std::terminate, exit 134; no Python traceback).
expect_clean_failure() {  # WHAT MESSAGE COMMAND...
  local what=$1 message=$2 code=0
  shift 2
  "$@" >"$work/bad.out" 2>"$work/bad.err" || code=$?
  if [[ $code -ne 1 ]] || ! grep -qF -- "$message" "$work/bad.err" ||
     grep -qE "Traceback|terminate called" "$work/bad.err"; then
    echo "$what: expected exit 1 and '$message' on stderr, got exit $code:" >&2
    cat "$work/bad.err" >&2
    exit 1
  fi
}
for example in "$work/example/track_video" "$work/track_video_pc"; do
  expect_clean_failure "C++ example, H that is no number" "H must be a number, got 'x'" \
    "$example" "$work/sat.avi" 1 2 3 x
  expect_clean_failure "C++ example, a box outside the frame" "lies outside the 320x240 frame" \
    "$example" "$work/sat.avi" 1000 1000 20 20 dtm
  expect_clean_failure "C++ example, an unknown tracker" "nosuch" "$example" "$work/sat.avi" 10 10 20 20 nosuch
done
expect_clean_failure "Python example, H that is no number" "X Y W H must be numbers, got 1 2 3 x" \
  env PYTHONPATH="$pythonpath" "$python" "$source/examples/python/track_video.py" "$work/sat.avi" 1 2 3 x
expect_clean_failure "Python example, a box outside the frame" "lies outside the 320x240 frame" \
  env PYTHONPATH="$pythonpath" "$python" "$source/examples/python/track_video.py" "$work/sat.avi" 1000 1000 20 20
expect_clean_failure "Python example, an unknown tracker" "nosuch" \
  env PYTHONPATH="$pythonpath" "$python" "$source/examples/python/track_video.py" "$work/sat.avi" 10 10 20 20 nosuch
echo "package and examples: 1 passed, 0 failed"

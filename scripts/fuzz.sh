#!/usr/bin/env bash
# Runs each libFuzzer target for SECONDS on its seed corpus (fuzz/corpus/<name>/ plus a working corpus in the build
# folder). Any crash, sanitizer report or leak stops with a non-zero exit and leaves the input in BUILD_DIR/.
set -euo pipefail
build=${1:?usage: fuzz.sh BUILD_DIR SECONDS}
seconds=${2:?usage: fuzz.sh BUILD_DIR SECONDS}
root=$(cd "$(dirname "$0")/.." && pwd)
export ASAN_OPTIONS=detect_leaks=1
export LSAN_OPTIONS=suppressions=$root/tests/lsan.supp
for target in otb config update; do
  mkdir -p "$build/corpus/$target"
  echo "fuzz_$target: ${seconds}s"
  if ! "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$build/" \
      "$build/corpus/$target" "$root/fuzz/corpus/$target" >"$build/fuzz_$target.log" 2>&1; then
    tail -40 "$build/fuzz_$target.log"
    echo "fuzz_$target: FAILED (input saved under $build/)" >&2
    exit 1
  fi
  grep -E "stat::number_of_executed_units|Done" "$build/fuzz_$target.log" | tail -2
done

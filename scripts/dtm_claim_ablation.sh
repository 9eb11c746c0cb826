#!/usr/bin/env bash
# The target model's ablation (docs/dtm.md "A status a robot can trust"): dtm on every sequence of a dataset
# folder with its defaults, and with each of the target model's switches off in turn, one `tmtrack eval` per row
# into one output folder (the results of every parameter set are kept under their own key; the summary compares
# them side by side with the peers given, fed the same frames).
#
# usage: scripts/dtm_claim_ablation.sh [DATASET_DIR] [OUT_DIR] [PEERS]   (defaults: ../shared/datasets,
#        out/dtm-claims, csrt)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
dataset=${1:-$here/../shared/datasets}
out=${2:-$here/out/dtm-claims}
peers=${3:-csrt}
tmtrack=${TMTRACK:-$here/build/apps/tmtrack/tmtrack}
jobs=${JOBS:-1}
mkdir -p "$(dirname "$out")"
[[ -x $tmtrack ]] || { echo "dtm_claim_ablation.sh: $tmtrack not built: run make build first" >&2; exit 1; }
[[ -d $dataset ]] || { echo "dtm_claim_ablation.sh: dataset folder $dataset does not exist" >&2; exit 1; }
rows=("" "dtm.redetect=false" "dtm.model_colour=false" "dtm.model_appearance=false" "dtm.target_model=false")
for row in "${rows[@]}"; do
  args=()
  [[ -n $row ]] && args=(--set "$row")
  name=${row:-defaults}
  echo "dtm_claim_ablation.sh: dtm $name (+ $peers, computed once and reused)" >&2
  "$tmtrack" eval "$dataset" --trackers "dtm,$peers" "${args[@]}" --out "$out" -j "$jobs" >"$out.$name.log" 2>&1 ||
    { echo "dtm_claim_ablation.sh: the eval of $name failed: see $out.$name.log" >&2; exit 1; }
  cp "$out/summary.json" "$out/summary.$name.json"
  cp "$out/summary.md" "$out/summary.$name.md"
done
echo "dtm_claim_ablation.sh: one summary per row: $out/summary.<row>.{json,md}" >&2

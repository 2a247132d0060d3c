#!/usr/bin/env bash
# Measure each reference-code reading (docs/reference-notes.md "Corrections") alone on the
# paper's goal-seeking protocol: goal-search --config configs/goal_seeking/paper.json with one
# option set, RUNS runs per scenario (default 30), results in results/goal-search/paper+<option>/.
# Usage: scripts/measure-corrections.sh [RUNS] [extra goal-search flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-30}
shift || true
cargo build --release --bin goal-search
declare -a options=(
  "none"
  "c1 settings.appraisal.table2_or=true"
  "c2 settings.lidar.information_hit_only=true"
  "c3 settings.appraisal.float32_clamp=true settings.appraisal.log_space_conjunctions=false"
  "c4 settings.appraisal.accumulate_to_horizon=true"
  "c5 settings.appraisal.progress_available_weights=true settings.progress_reference_slice=true"
  "c6 settings.lidar.distance_to_cell_entry=true"
  "c7 settings.svi.decay_before_update=true"
  "c10 settings.appraisal.detached_information_mean=true"
  "c11 settings.lidar.wall_belief=0.990099"
)
for entry in "${options[@]}"; do
  read -r name sets <<<"$entry"
  args=()
  for s in ${sets:-}; do args+=(--set "$s"); done
  echo "== $name: $sets"
  ./target/release/goal-search --config configs/goal_seeking/paper.json --runs "$runs" \
    --quiet "${args[@]}" "$@" | grep -E '^\| (C_shape|double_U_shape|V_shape) '
done

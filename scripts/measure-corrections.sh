#!/usr/bin/env bash
# Measure each reference-code reading (docs/reference-notes.md "Corrections", listed in
# scripts/corrections.list) alone on the paper's goal-seeking protocol: goal-search --config
# configs/goal_seeking/paper.json with one option set, RUNS runs per scenario (default 30),
# results in results/goal-search/paper+<option>/.
# Usage: scripts/measure-corrections.sh [RUNS] [extra goal-search flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-30}
shift || true
cargo build --release --bin goal-search
grep -v '^#' scripts/corrections.list | while read -r name sets; do
  args=()
  for s in ${sets:-}; do args+=(--set "settings.$s"); done
  echo "== $name: ${sets:-}"
  ./target/release/goal-search --config configs/goal_seeking/paper.json --runs "$runs" \
    --quiet "${args[@]}" "$@" < /dev/null | grep -E '^\| (C_shape|double_U_shape|V_shape) '
done

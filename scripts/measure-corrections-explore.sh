#!/usr/bin/env bash
# Measure each reference-code reading (scripts/corrections.list) alone on the exploration study:
# explore --config configs/exploration/paper.json on the 20 big HouseExpo dev plans
# (configs/exploration/maps/houseexpo-dev/big.txt) with one option set for every method
# (AKS, AR, AR small); results in results/explore/corrections/<option>/.
# Usage: scripts/measure-corrections-explore.sh [extra explore flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin explore
dev=configs/exploration/maps/houseexpo-dev
maps=$(sed "s|^|$dev/|" "$dev/big.txt" | paste -sd, -)
grep -v '^#' scripts/corrections.list | while read -r name sets; do
  args=()
  for s in ${sets:-}; do args+=(--set "methods.*.settings.$s"); done
  echo "== $name: ${sets:-}"
  ./target/release/explore --config configs/exploration/paper.json --maps "$maps" --quiet \
    --out "results/explore/corrections/$name" "${args[@]}" "$@" < /dev/null | grep -E '^\| (Mean explored|Collisions) \|'
done

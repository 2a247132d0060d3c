#!/usr/bin/env bash
# Run the exploration study (explore) as a SLURM job array of N shards plus a dependent merge.
#
# Usage (from the workspace root, on the cluster's login node):
#   scripts/slurm-explore.sh [-n SHARDS] [-c CPUS] [-t TIME] [-o OUT] [-- EXPLORE_ARGS...]
# e.g.
#   scripts/slurm-explore.sh -n 16 -c 4 -t 02:00:00 -o results/explore/houseexpo -- \
#       --maps /data/houseexpo/json --count 784
#
# Every array task k (1..N) runs `explore --shard k/N --out OUT/shard-k-of-N --threads CPUS`
# with the same EXPLORE_ARGS (so every shard has the same configuration; `merge` refuses
# shards that differ or overlap). A resubmitted task resumes its shard's runs.jsonl. When all
# tasks have finished (afterany: partial shards still merge, missing runs are reported), one job
# runs `explore merge OUT/shard-*-of-N --out OUT` and writes OUT/summary.json, table.md and
# figure5.{png,svg}. Extra sbatch options: set SBATCH_EXTRA, e.g. SBATCH_EXTRA="--partition=cpu".
set -euo pipefail

shards=8
cpus=4
time_limit=04:00:00
out=results/explore/slurm
while getopts "n:c:t:o:h" opt; do
  case "$opt" in
    n) shards=$OPTARG ;;
    c) cpus=$OPTARG ;;
    t) time_limit=$OPTARG ;;
    o) out=$OPTARG ;;
    h) sed -n '2,17p' "$0"; exit 0 ;;
    *) sed -n '2,17p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ "${1:-}" == "--" ]] && shift
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then echo "slurm-explore: -n must be a positive integer, got '$shards'" >&2; exit 2; fi
if ! [[ "$cpus" =~ ^[1-9][0-9]*$ ]]; then echo "slurm-explore: -c must be a positive integer, got '$cpus'" >&2; exit 2; fi
command -v sbatch >/dev/null || { echo "slurm-explore: sbatch not found (is this a SLURM login node?)" >&2; exit 2; }

root=$(cd "$(dirname "$0")/.." && pwd)
bin=${EXPLORE_BIN:-$root/target/release/explore}
if [[ ! -x "$bin" ]]; then
  echo "slurm-explore: building $bin" >&2
  (cd "$root" && cargo build --release -p appraise-experiments --bin explore)
fi
mkdir -p "$out/logs"
args=$(printf '%q ' "$@")

array_id=$(sbatch --parsable ${SBATCH_EXTRA:-} \
  --job-name=explore-shard --array="1-$shards" --cpus-per-task="$cpus" --time="$time_limit" \
  --output="$out/logs/shard-%a.out" --error="$out/logs/shard-%a.err" \
  --wrap="cd $(printf '%q' "$root") && $(printf '%q' "$bin") $args --shard \$SLURM_ARRAY_TASK_ID/$shards --threads $cpus --quiet --out $(printf '%q' "$out")/shard-\$SLURM_ARRAY_TASK_ID-of-$shards")

merge_id=$(sbatch --parsable ${SBATCH_EXTRA:-} \
  --job-name=explore-merge --dependency="afterany:$array_id" --cpus-per-task=1 --time=00:30:00 \
  --output="$out/logs/merge.out" --error="$out/logs/merge.err" \
  --wrap="cd $(printf '%q' "$root") && $(printf '%q' "$bin") merge $(printf '%q' "$out")/shard-*-of-$shards --out $(printf '%q' "$out")")

echo "submitted shards: job array $array_id (1-$shards), merge: job $merge_id"
echo "results: $out/summary.json, $out/table.md (after the merge job)"

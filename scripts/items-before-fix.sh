#!/usr/bin/env bash
# Issue 13: show each item test failing on the code before the fix (revision 8157ea3, the main
# branch just before the issue-13 merge 5f323cc), and passing on this checkout.
#
#   scripts/items-before-fix.sh [WORKTREE_DIR]
#
# Builds the old revision's binaries in a git worktree (about 9 minutes on 2 cores), then runs
# this checkout's item tests against them: APPRAISE_BIN_DIR makes the tests start the old
# binaries, APPRAISE_TREE makes them read the old tree's configs and maps (docs/TESTING.md).
# Items 04 and 12 are tests of library functions; their test bodies are copied into the old
# tree (scripts/items-before-fix/reliability_old.rs) and run there. Expect FAILED lines for the
# old code; the script exits 0 when every item failed there.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
old=${1:-"$here/target/before-fix"}
rev=8157ea3
if [ ! -d "$old" ]; then
  git -C "$here" worktree add --detach "$old" "$rev" >/dev/null
fi
export CARGO_TARGET_DIR="$old/target"
(cd "$old" && cargo build --release -p appraise-experiments --bins) || exit 1
cp "$here/scripts/items-before-fix/reliability_old.rs" "$old/crates/experiments/tests/"
log=$(mktemp)
(cd "$old" && cargo test --release -p appraise-experiments --test reliability_old) >>"$log" 2>&1
unset CARGO_TARGET_DIR
(cd "$here" && APPRAISE_BIN_DIR="$old/target/release" APPRAISE_TREE="$old" \
  cargo test -p appraise-experiments --test reliability -- --test-threads 2 --skip item_04 --skip item_12) >>"$log" 2>&1
(cd "$here" && APPRAISE_TREE="$old" cargo test -p appraise-tests --test clone_alone item_00_no_file) >>"$log" 2>&1
grep -E '^test item_.* \.\.\. (ok|FAILED)$' "$log" | sort
passed=$(grep -E '^test item_.* ok$' "$log" | wc -l)
echo "item tests passing on the old code: $passed (log: $log)"
[ "$passed" -eq 0 ]

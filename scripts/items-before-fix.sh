#!/usr/bin/env bash
# Issue 35: show each item test (`issue35::item_NN_...` in crates/experiments/tests/reliability.rs)
# failing on the code before the fixes (revision e135153, where the issue-35 branch started from
# main) and passing on this checkout.
#
#   scripts/items-before-fix.sh [WORKTREE_DIR]
#
# Builds the old revision's binaries in a git worktree (default target/before-fix-35; about 9
# minutes on 2 cores), then runs this checkout's item tests twice: against the old binaries
# (APPRAISE_BIN_DIR) with the old tree's configs and maps (APPRAISE_TREE; docs/TESTING.md), where
# every one must fail, and against this checkout, where every one must pass. Every issue-35 item
# test starts the binaries, so none has to be cut out into the old tree. The tests bound each
# command they start (a hang of the old code is killed and counts as a failure).
# scripts/items-before-fix-issue13.sh does the same for the issue-13 round.
#
# Exits 0 when every item test failed on the old code and passed on this checkout.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
old=${1:-"$here/target/before-fix-35"}
rev=e135153
if [ ! -d "$old" ]; then
  git -C "$here" worktree add --detach "$old" "$rev" >/dev/null
fi
(cd "$old" && CARGO_TARGET_DIR="$old/target" cargo build --release -p appraise-experiments --bins) || exit 1
before=$(mktemp)
after=$(mktemp)
(cd "$here" && APPRAISE_BIN_DIR="$old/target/release" APPRAISE_TREE="$old" \
  cargo test -p appraise-experiments --test reliability -- --test-threads 2 issue35::) >"$before" 2>&1
(cd "$here" && cargo test -p appraise-experiments --test reliability -- --test-threads 2 issue35::) >"$after" 2>&1
pat='^test issue35::item_.* \.\.\. (ok|FAILED)$'
echo "on $rev (before the fixes):"
grep -E "$pat" "$before" | sort
echo "on this checkout:"
grep -E "$pat" "$after" | sort
total=$(grep -cE "$pat" "$after")
old_ok=$(grep -cE '^test issue35::item_.* ok$' "$before")
new_failed=$(grep -cE '^test issue35::item_.* FAILED$' "$after")
echo "item tests: $total; passing on the old code: $old_ok; failing on this checkout: $new_failed (logs: $before $after)"
[ "$total" -eq 20 ] && [ "$old_ok" -eq 0 ] && [ "$new_failed" -eq 0 ]

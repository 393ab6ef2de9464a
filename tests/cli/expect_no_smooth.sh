#!/usr/bin/env bash
# expect_no_smooth.sh WEAVE PROBLEM: `weave solve --no-smooth` finds a plan whose motions keep the
# planner's paths (statistics say "skipped") but are timed; the default run smooths at least one
# motion; `weave validate` accepts both plans.
set -u
weave=$1 problem=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL $problem: $*"; exit 1; }
"$weave" solve "$problem" --seed 1 --no-smooth -o "$dir/raw.json" >"$dir/out_raw" 2>"$dir/err" || fail "--no-smooth: exit $?: $(cat "$dir/err")"
"$weave" solve "$problem" --seed 1 -o "$dir/smooth.json" >"$dir/out_smooth" 2>"$dir/err" || fail "exit $?: $(cat "$dir/err")"
for f in raw smooth; do
  "$weave" validate "$problem" "$dir/$f.json" >/dev/null 2>"$dir/verr" || fail "the $f plan is rejected: $(cat "$dir/verr")"
done
grep -q '"trajectory"' "$dir/raw.json" || fail "the --no-smooth plan has no trajectories"
grep -q '"status": "skipped"' "$dir/raw.json" || fail "the --no-smooth plan does not say skipped"
grep -q '"status": "smoothed"' "$dir/raw.json" && fail "the --no-smooth plan says smoothed"
grep -q '"status": "smoothed"' "$dir/smooth.json" || fail "the default plan smooths nothing"
grep -q "^  smoothing: .*(0 smoothed, .* skipped)" "$dir/out_raw" || fail "stdout of --no-smooth: $(grep smoothing "$dir/out_raw")"
echo "ok $problem"

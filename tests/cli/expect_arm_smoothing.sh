#!/usr/bin/env bash
# expect_arm_smoothing.sh WEAVE PROBLEM: an arm's motions go through Ipopt by default (statistics
# say "smoothed", with a certified clearance above 0 somewhere); `--arm-shortcut` only shortcuts
# them (none says "smoothed"; they say "shortcut", clearance not certified); `--arm-ipopt`, the
# default, gives the default's plan, and with --arm-shortcut it is a usage error (exit 2); `weave
# validate` accepts every plan.
set -u
weave=$1 problem=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL $problem: $*"; exit 1; }
"$weave" solve "$problem" --seed 1 -o "$dir/default.json" >/dev/null 2>"$dir/err" || fail "exit $?: $(cat "$dir/err")"
"$weave" solve "$problem" --seed 1 --arm-ipopt -o "$dir/ipopt.json" >/dev/null 2>"$dir/err" || fail "--arm-ipopt: exit $?: $(cat "$dir/err")"
"$weave" solve "$problem" --seed 1 --arm-shortcut -o "$dir/shortcut.json" >/dev/null 2>"$dir/err" ||
  fail "--arm-shortcut: exit $?: $(cat "$dir/err")"
for f in default ipopt shortcut; do
  "$weave" validate "$problem" "$dir/$f.json" >/dev/null 2>"$dir/verr" || fail "the $f plan is rejected: $(cat "$dir/verr")"
done
grep -q '"status": "smoothed"' "$dir/default.json" || fail "the default plan smooths no arm motion"
grep -q '"min_clearance_m": 0\.0*[1-9]' "$dir/default.json" || fail "the default plan certifies no clearance"
grep -q '"status": "smoothed"' "$dir/shortcut.json" && fail "the --arm-shortcut plan says smoothed"
grep -q '"status": "shortcut"' "$dir/shortcut.json" || fail "the --arm-shortcut plan does not say shortcut"
grep -q 'clearance not certified' "$dir/shortcut.json" || fail "the --arm-shortcut plan does not say the clearance is not certified"
"$weave" solve "$problem" --seed 1 --arm-ipopt --arm-shortcut >/dev/null 2>&1
[ $? -eq 2 ] || fail "--arm-ipopt with --arm-shortcut is not a usage error"
# The same plan (the statistics' times aside).
strip() { grep -v '_s"' "$1"; }
[ "$(strip "$dir/default.json")" = "$(strip "$dir/ipopt.json")" ] || fail "--arm-ipopt gives another plan than the default"
echo "ok $problem"

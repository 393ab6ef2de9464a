#!/usr/bin/env bash
# expect_solve.sh WEAVE PROBLEM CODE: `weave solve PROBLEM -o plan.json --svg scene.svg` exits with
# CODE. On 0: plan.json and scene.svg are written, stdout says "plan found", and `weave validate`
# accepts the plan. Otherwise: no plan.json is written; on 1 stdout gives the reason; on 2
# stderr has exactly one line.
set -u
weave=$1 problem=$2 want=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL $problem: $*"; cat "$dir/out" "$dir/err"; exit 1; }
"$weave" solve "$problem" --seed 1 --time-limit 120 --max-horizon 12 -o "$dir/plan.json" --svg "$dir/scene.svg" >"$dir/out" 2>"$dir/err"
rc=$?
[ "$rc" -eq "$want" ] || fail "exit code $rc, expected $want"
case "$want" in
  0)
    [ -s "$dir/plan.json" ] || fail "no plan.json"
    head -c 4 "$dir/scene.svg" | grep -q "<svg" || fail "no SVG"
    grep -q "^plan found" "$dir/out" || fail "stdout does not say plan found"
    "$weave" validate "$problem" "$dir/plan.json" >"$dir/vout" 2>"$dir/verr" || fail "weave validate rejects the plan: $(cat "$dir/verr")"
    grep -q "^valid" "$dir/vout" || fail "weave validate does not say valid"
    ;;
  1)
    [ ! -e "$dir/plan.json" ] || fail "plan.json written without a plan"
    grep -q "^no plan: " "$dir/out" || fail "no reason on stdout"
    ;;
  *)
    [ ! -e "$dir/plan.json" ] || fail "plan.json written for bad input"
    [ "$(wc -l <"$dir/err")" -eq 1 ] || fail "stderr is not one line"
    ;;
esac
ls "$dir" | grep -q "\.tmp$" && fail "a temporary file was left"
echo "ok $problem: exit $rc"

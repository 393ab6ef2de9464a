#!/usr/bin/env bash
# expect_tampered_plan.sh WEAVE PROBLEM: a solved plan validates; the same plan with one place
# lifted into the air is rejected with exit code 1 naming the action; a plan file that is
# not JSON is bad input (exit code 2).
set -u
weave=$1 problem=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; cat "$dir"/*.err 2>/dev/null; exit 1; }
"$weave" -q solve "$problem" --seed 1 -o "$dir/plan.json" || fail "solve failed"
"$weave" validate "$problem" "$dir/plan.json" >/dev/null || fail "the solved plan does not validate"
# Lift the first place action's object 0.5 m into the air.
awk 'BEGIN{inplace=0; done=0}
     /"type": "place"/ {inplace=1}
     inplace && !done && /"X_WO": \{"xyz": \[/ {
       i = index($0, "\"xyz\": [") + 8; rest = substr($0, i); split(rest, v, ",");
       sub(/\].*/, "", v[3]); tail = substr(rest, index(rest, "]"));
       $0 = substr($0, 1, i - 1) v[1] "," v[2] ", 0.5" tail; done=1 }
     {print}' "$dir/plan.json" >"$dir/bad.json"
cmp -s "$dir/plan.json" "$dir/bad.json" && fail "could not tamper with the plan"
"$weave" validate "$problem" "$dir/bad.json" >"$dir/v.out" 2>"$dir/v.err"
rc=$?
[ "$rc" -eq 1 ] || fail "tampered plan: exit code $rc, expected 1"
grep -q "place" "$dir/v.err" || fail "the message does not name the place action"
echo "not json" >"$dir/garbage.json"
"$weave" validate "$problem" "$dir/garbage.json" >/dev/null 2>"$dir/g.err"
rc=$?
[ "$rc" -eq 2 ] || fail "garbage plan: exit code $rc, expected 2"
echo "ok: tampered plan rejected: $(cat "$dir/v.err")"

#!/usr/bin/env bash
# expect_pddl_solve.sh WEAVE DOMAIN PROBLEM EXIT [SUBSTRING] [EXTRA ARGS...]
# Runs `weave solve --pddl DOMAIN PROBLEM --out PLAN --dump-smt2 SMT` and requires exit code EXIT
# and SUBSTRING (if not empty) on stdout. With a plan (0): the IPC plan file is written, one
# "(action args)" a line and a "; cost" line, and `weave validate --pddl` accepts it; a tampered
# plan (the first step dropped) is rejected. With 0 or 1, the z3 binary answers the SMT-LIB2 dump
# sat (plan) or unsat (no plan).
set -u
weave=$1 domain=$2 problem=$3 want_rc=$4 want=${5:-}
shift 5 2>/dev/null || shift $#
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
plan="$dir/plan.ipc" smt="$dir/formula.smt2"
"$weave" solve --pddl "$domain" "$problem" --out "$plan" --dump-smt2 "$smt" "$@" >"$dir/out" 2>"$dir/err"
rc=$?
fail() { echo "FAIL: $*"; echo "--- stdout:"; cat "$dir/out"; echo "--- stderr:"; cat "$dir/err"; exit 1; }
[ "$rc" -eq "$want_rc" ] || fail "exit code $rc, expected $want_rc"
if [ -n "$want" ]; then grep -qF -- "$want" "$dir/out" || fail "stdout does not contain '$want'"; fi
if [ "$want_rc" -eq 0 ]; then
  [ -s "$plan" ] || fail "no plan file written"
  [ ! -e "$plan.tmp" ] || fail "temporary file left behind"
  grep -vE '^\([a-z0-9_-]+( [a-z0-9_-]+)*\)$|^; cost = [0-9]+ \((unit|general) cost\)$' "$plan" && fail "plan file not in IPC format"
  "$weave" validate --pddl "$domain" "$problem" "$plan" >"$dir/vout" 2>"$dir/verr" || fail "validate rejects the plan: $(cat "$dir/verr")"
  tail -n +2 "$plan" >"$dir/tampered.ipc"
  "$weave" validate --pddl "$domain" "$problem" "$dir/tampered.ipc" >/dev/null 2>&1
  [ $? -eq 1 ] || fail "validate accepts the plan without its first step"
else
  [ ! -e "$plan" ] || fail "a plan file was written without a plan"
fi
if [ "$want_rc" -le 1 ] && command -v z3 >/dev/null 2>&1; then
  [ -s "$smt" ] || fail "no SMT-LIB2 dump written"
  expect=$([ "$want_rc" -eq 0 ] && echo sat || echo unsat)
  got=$(z3 "$smt" | head -1)
  [ "$got" = "$expect" ] || fail "z3 answers '$got' on the dump, expected '$expect'"
fi
echo "ok: exit $rc"

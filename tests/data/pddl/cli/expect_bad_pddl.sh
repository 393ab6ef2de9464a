#!/usr/bin/env bash
# expect_bad_pddl.sh WEAVE DATA_DIR CASE DOMAIN LOCATION SUBSTRING
# Runs `weave solve --pddl D P` where the malformed file CASE (in DATA_DIR/malformed) is the domain
# (DOMAIN "-", problem blocksworld/sussman.pddl) or the problem (of DATA_DIR/DOMAIN). Requires:
# exit code 2, nothing on stdout, exactly one line on stderr starting with "CASE_PATH:LOCATION: "
# (LOCATION 0: "CASE_PATH: ") and containing SUBSTRING.
set -u
weave=$1 data=$2 case=$3 domain=$4 loc=$5 want=$6
path="$data/malformed/$case"
if [ "$domain" = "-" ]; then
  args=(--pddl "$path" "$data/blocksworld/sussman.pddl")
else
  args=(--pddl "$data/$domain" "$path")
fi
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
"$weave" solve "${args[@]}" >"$out" 2>"$err"
rc=$?
fail() { echo "FAIL $case: $*"; echo "--- stderr:"; cat "$err"; echo "--- stdout:"; cat "$out"; exit 1; }
[ "$rc" -eq 2 ] || fail "exit code $rc, expected 2"
[ ! -s "$out" ] || fail "stdout is not empty"
[ "$(wc -l <"$err")" -eq 1 ] || fail "stderr has $(wc -l <"$err") lines, expected 1"
msg=$(cat "$err")
if [ "$loc" = "0" ]; then prefix="$path: "; else prefix="$path:$loc: "; fi
case "$msg" in
  "$prefix"*) ;;
  *) fail "message does not start with '$prefix'" ;;
esac
case "$msg" in
  *"$want"*) ;;
  *) fail "message does not contain '$want'" ;;
esac
echo "ok $case: $msg"

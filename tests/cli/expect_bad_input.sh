#!/usr/bin/env bash
# expect_bad_input.sh WEAVE DIR FILE LOCATION SUBSTRING
# Runs `weave check DIR/FILE` and requires: exit code 2, nothing on stdout, exactly one line on
# stderr that starts with "DIR/FILE:LOCATION: " (LOCATION 0 means "DIR/FILE: ") and contains
# SUBSTRING.
set -u
weave=$1 dir=$2 file=$3 loc=$4 want=$5
path="$dir/$file"
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
"$weave" check "$path" >"$out" 2>"$err"
rc=$?
fail() { echo "FAIL $file: $*"; echo "--- stderr:"; cat "$err"; echo "--- stdout:"; cat "$out"; exit 1; }
[ "$rc" -eq 2 ] || fail "exit code $rc, expected 2"
[ ! -s "$out" ] || fail "stdout is not empty"
[ "$(wc -l <"$err")" -eq 1 ] || fail "stderr has $(wc -l <"$err") lines, expected 1"
msg=$(cat "$err")
if [ "$loc" = "0" ]; then prefix="$path: "; else prefix="$path:$loc"; fi
case "$msg" in
  "$prefix"*) ;;
  *) fail "message does not start with '$prefix'" ;;
esac
case "$msg" in
  *"$want"*) ;;
  *) fail "message does not contain '$want'" ;;
esac
echo "ok $file: $msg"

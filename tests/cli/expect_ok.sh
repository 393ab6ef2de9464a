#!/usr/bin/env bash
# expect_ok.sh WEAVE FILE: `weave check FILE` exits 0, prints a summary ending in "ok", nothing on
# stderr, and `--json` prints JSON with "ok": true.
set -u
weave=$1 path=$2
out=$(mktemp) err=$(mktemp)
trap 'rm -f "$out" "$err"' EXIT
fail() { echo "FAIL $path: $*"; cat "$err" "$out"; exit 1; }
"$weave" check "$path" >"$out" 2>"$err" || fail "exit code $?"
[ ! -s "$err" ] || fail "stderr is not empty"
[ "$(tail -n 1 "$out")" = "ok" ] || fail "summary does not end in ok"
grep -q "^initial collisions: none" "$out" || fail "no initial collisions line"
"$weave" check --json "$path" >"$out" 2>"$err" || fail "--json exit code $?"
grep -q '"ok": true' "$out" || fail "--json has no \"ok\": true"
"$weave" --quiet check "$path" >"$out" 2>"$err" || fail "--quiet exit code $?"
[ ! -s "$out" ] || fail "--quiet printed something"
echo "ok $path"

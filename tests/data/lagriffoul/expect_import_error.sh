#!/usr/bin/env bash
# expect_import_error.sh WEAVE FILE:LINE SUBSTRING SCENE PROBLEM [OPTIONS...]: `weave import` exits
# 2, writes nothing, and its last line on stderr starts with "FILE:LINE:" and contains SUBSTRING.
set -u
weave=$1 loc=$2 want=$3 scene=$4 problem=$5
shift 5
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$weave" import "$scene" "$problem" -o "$dir/out.yaml" "$@" >"$dir/out" 2>"$dir/err"
rc=$?
fail() { echo "FAIL $scene $problem: $*"; cat "$dir/err"; exit 1; }
[ "$rc" -eq 2 ] || fail "exit code $rc, expected 2"
[ ! -e "$dir/out.yaml" ] && [ ! -e "$dir/out.yaml.tmp" ] || fail "a problem file was written"
msg=$(tail -n 1 "$dir/err")
case "$msg" in "$loc:"*) ;; *) fail "message does not start with '$loc:'" ;; esac
case "$msg" in *"$want"*) ;; *) fail "message does not contain '$want'" ;; esac
echo "ok: $msg"

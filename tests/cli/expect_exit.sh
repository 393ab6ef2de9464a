#!/usr/bin/env bash
# expect_exit.sh CODE COMMAND...: runs COMMAND and requires exit code CODE.
set -u
want=$1
shift
"$@" >/dev/null 2>&1
rc=$?
[ "$rc" -eq "$want" ] || { echo "FAIL: '$*' exited $rc, expected $want"; exit 1; }
echo "ok: '$*' exited $rc"

#!/usr/bin/env bash
# expect_import.sh WEAVE SCENE PROBLEM [OPTIONS...]: `weave import` exits 0 and writes a problem
# file (no temporary file left) that `weave check` loads, with the scene's objects and goals.
set -u
weave=$1 scene=$2 problem=$3
shift 3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
out="$dir/imported.yaml"
fail() { echo "FAIL $scene: $*"; cat "$dir"/log 2>/dev/null; exit 1; }
"$weave" import "$scene" "$problem" -o "$out" "$@" >"$dir/log" 2>&1 || fail "import exit code $?"
[ -s "$out" ] || fail "nothing written"
[ ! -e "$out.tmp" ] || fail "temporary file left"
"$weave" check "$out" >"$dir/log" 2>&1 || fail "check of the written file: exit code $?"
[ "$(tail -n 1 "$dir/log")" = "ok" ] || fail "check does not end in ok"
grep -q "^goals (" "$dir/log" || fail "no goals in the summary"
# The same scene given to check directly agrees with the written file.
"$weave" check "$scene" --problem "$problem" "$@" >"$dir/direct" 2>/dev/null || fail "check SCENE.xml: exit code $?"
diff <(sed 1d "$dir/log") <(sed 1d "$dir/direct") >/dev/null || fail "check of the file and of the scene differ"
echo "ok $scene"

#!/usr/bin/env bash
# Quick start: install, build, and run weave on the default example (or on the file given).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" >&2
problem=${1:-$root/examples/tidyup/scenario1_n6.yaml}
exec "$root/build/solver/weave" solve "$problem"

#!/usr/bin/env bash
# Installs the Debian packages weave needs (once), configures (once) and builds incrementally.
# Usage: scripts/build.sh [BUILD_DIR]   (default: build/, Release)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
"$root/scripts/install-deps.sh"
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j "$(nproc)"

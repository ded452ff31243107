#!/usr/bin/env bash
# Quick start, second command: install, build, run the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"
cd "$root/build"
# A test over ten minutes fails (the slowest takes about one): a hang ends
# as a failure naming the test, not as a CI run that never finishes.
ctest --output-on-failure --timeout 600 -j "$(nproc)"

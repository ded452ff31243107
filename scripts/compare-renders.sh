#!/usr/bin/env bash
# Renders everything render-all.sh renders with two builds and compares the
# bytes: the check a behaviour-preserving change must pass.
# Usage: compare-renders.sh BUILD_A BUILD_B [WORK_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${3:-$(mktemp -d)}
"$root/scripts/render-all.sh" "$1" "$work/a"
"$root/scripts/render-all.sh" "$2" "$work/b"
if diff "$work/a/skipped.txt" "$work/b/skipped.txt" >/dev/null && diff "$work/a/SHA256SUMS" "$work/b/SHA256SUMS"; then
  echo "compare-renders: identical: $(wc -l <"$work/a/SHA256SUMS") files"
else
  echo "compare-renders: DIFFERENT (above; renders in $work)"
  exit 1
fi

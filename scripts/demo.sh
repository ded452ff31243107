#!/usr/bin/env bash
# Quick start, first command: install, build, render the embedded default scene.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh"
out=${1:-$root/out/demo}
"$root/build/volumeflies" demo --out "$out"

#!/usr/bin/env bash
# Renders the demo and every sample scene (SVG, PDF, PNG and PLY each) with
# one build, into OUT/<scene>/, and writes OUT/SHA256SUMS: what a redesign
# must leave byte-identical. Usage: render-all.sh BUILD_DIR OUT_DIR
# Samples whose data is missing (../shared/data, the DICOM sample) are
# listed as skipped, so two runs on the same machine compare like for like.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
bin="$build/volumeflies"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$build/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"
: >"$out/skipped.txt"
"$bin" demo --quiet --out "$out/demo" --set 'output.files=["head.svg","head.pdf","head.png","head.ply"]' >/dev/null
for scene in "$root"/samples/*.toml; do
  name=$(basename "$scene" .toml)
  files="[\"$name.svg\",\"$name.pdf\",\"$name.png\",\"$name.ply\"]"
  if ! "$bin" render "$scene" --quiet --seed 1 --out "$out/$name" --set "output.files=$files" >/dev/null 2>"$out/$name.err"; then
    echo "$name: $(head -n 1 "$out/$name.err")" >>"$out/skipped.txt"
  fi
  rm -f "$out/$name.err"
done
(cd "$out" && find . -type f ! -name SHA256SUMS ! -name skipped.txt | sort | xargs sha256sum >SHA256SUMS)
echo "render-all: $(wc -l <"$out/SHA256SUMS") files in $out, $(wc -l <"$out/skipped.txt") scene(s) skipped"

#!/usr/bin/env bash
# Writes label maps (3D Slicer .seg.nrrd) of the real scans in
# ../shared/data with `volumeflies labels` (docs/labels.md):
#
#   OUTDIR/lidc2-bones.seg.nrrd       the chest CT's bone (LIDC2.mha, raw
#                                     values >= 160), the 8 largest
#                                     6-connected components, "bone 1".."bone 8"
#   OUTDIR/aneurism-vessels.seg.nrrd  the vessel tree of aneurism.vti (raw
#                                     values >= 30) as one label, "vessels"
#
# Thresholds, from `volumeflies info` on each scan (both are uint8, 0..255):
# LIDC2's soft tissue peaks at 120..135 and its histogram falls off above it;
# Otsu's upper class boundary is 157.5 (means 104 | 211), so bone is >= 160.
# The aneurism scan is background (0) and bright vessels; Otsu's first class
# boundary is 28.5, so vessels are >= 30, and the largest component is the
# connected tree (small specks of noise and cut-off vessels are dropped).
#
# usage: scripts/make-label-samples.sh [OUTDIR]   (default out/labels)
# The binary is build/volumeflies (scripts/build.sh), or $VOLUMEFLIES.
# Without the shared data folder it says so and exits 0 having done nothing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out/labels}
data=$root/../shared/data
vf=${VOLUMEFLIES:-$root/build/volumeflies}
if [[ ! -d $data ]]; then
  echo "make-label-samples: $data is absent: no scans to label, nothing written (see ../shared/data/README.md)"
  exit 0
fi
[[ -x $vf ]] || { echo "make-label-samples: $vf not found: run scripts/build.sh first" >&2; exit 2; }
"$vf" labels --help >/dev/null 2>&1 ||
  { echo "make-label-samples: $vf has no labels command: rebuild it (scripts/build.sh)" >&2; exit 2; }
mkdir -p "$out"

label() {  # label SCAN OUTPUT ARGS...
  local scan=$data/$1 output=$out/$2
  shift 2
  if [[ ! -f $scan ]]; then
    echo "make-label-samples: $scan is absent: skipping $output"
    return
  fi
  "$vf" labels "$scan" -o "$output" "$@"
}

start=$(date +%s.%N)
label LIDC2.mha lidc2-bones.seg.nrrd --min 160 --components 8 --name bone
label aneurism.vti aneurism-vessels.seg.nrrd --min 30 --components 1 --name vessels
awk -v s="$start" -v e="$(date +%s.%N)" -v o="$out" 'BEGIN { printf "make-label-samples: done in %.1f s -> %s\n", e - s, o }'

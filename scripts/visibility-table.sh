#!/usr/bin/env bash
# Precision and recall of the visibility stage against the Embree truth at 26
# views (azimuth every 45 degrees at elevations -60, 0 and 60, plus both
# poles) on the bonsai, the LIDC2 bone and the aneurism (issue 21 §5), as one
# markdown table. Usage: scripts/visibility-table.sh [BUILD] [-- extra
# check-visibility options, e.g. --near-field 24]. Needs ../shared/data.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
[[ ${1:-} == -- ]] && shift
data=$root/../shared/data
for f in bonsai.vti LIDC2.mha aneurism.vti; do
  [[ -f $data/$f ]] || { echo "visibility-table: $data/$f is missing (see ../shared/data/README.md)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
views=()
for el in -60 0 60; do
  for az in 0 45 90 135 180 225 270 315; do views+=("$az:$el"); done
done
views+=("0:90" "0:-90")
scene() {  # name file iso step roll
  cat > "$tmp/$1.toml" <<TOML
seed = 1
[volume]
file = "$data/$2"
[camera]
zoom = 1.15
roll = $5
[output]
files = ["$1.png"]
[[swarm]]
name = "$1"
filter = true
[[swarm.script]]
type = "InitIsoBruteforce"
iso = $3
step = $4
[[swarm.script]]
type = "DistributeFloaters"
steps = 25
[swarm.visualiser]
type = "Dots"
TOML
}
scene bonsai bonsai.vti 50 0.005 -90
scene lidc2-bone LIDC2.mha 180 0.004 0
scene aneurism aneurism.vti 100 0.004 0
for s in bonsai lidc2-bone aneurism; do
  "$build/volumeflies" check-visibility "$tmp/$s.toml" --json --views "${views[@]}" "$@" > "$tmp/$s.json" 2> "$tmp/$s.log" ||
    { cat "$tmp/$s.log" >&2; exit 1; }
done
python3 - "$tmp" <<'PY'
import json, sys, statistics
tmp = sys.argv[1]
print("| scan | views | P min | P median | R min | R median | views P<0.97 | views R<0.95 | splat s (median) |")
print("|---|---|---|---|---|---|---|---|---|")
rows = {}
for s in ["bonsai", "lidc2-bone", "aneurism"]:
    r = json.load(open(f"{tmp}/{s}.json"))["rows"]
    rows[s] = r
    P = [x["precision"] for x in r]; R = [x["recall"] for x in r]
    badP = [x["view"][2:] for x in r if x["precision"] < 0.97]
    badR = [x["view"][2:] for x in r if x["recall"] < 0.95]
    print(f"| {s} | {len(r)} | {min(P):.3f} | {statistics.median(P):.3f} | {min(R):.3f} | {statistics.median(R):.3f} "
          f"| {' '.join(badP) or '-'} | {' '.join(badR) or '-'} | {statistics.median(x['splat_s'] for x in r):.3f} |")
print()
print("| view | " + " | ".join(f"{s} P / R" for s in rows) + " |")
print("|---|" + "---|" * len(rows))
for i, x in enumerate(rows["bonsai"]):
    print(f"| {x['view'][2:].replace('_el', ':')} | " + " | ".join(
        f"{rows[s][i]['precision']:.3f} / {rows[s][i]['recall']:.3f}" for s in rows) + " |")
PY

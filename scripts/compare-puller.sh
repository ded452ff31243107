#!/usr/bin/env bash
# Side by side with Teem's puller (Debian teem-apps), the reference particle
# system for iso-surfaces: the same volume, iso-value and particle count;
# prints both tools' wall time, particle count and our uniformity figures
# (nn_cv, clumps, holes, lattice; `volumeflies stats`, docs/redistribution.md)
# measured the same way on both point sets.
#
#   scripts/compare-puller.sh BUILD_DIR [CASE...]
#
# CASE: sphere, box, head-skin, bonsai, lidc2-bone, aneurism (default: all).
# Ours: InitIsoBruteforce → DistributeFloaters (25 steps) → ControlPopulation,
# defaults, median of RUNS (3) runs of the whole `volumeflies stats` command
# (load, locate, redistribute, control, measure). Puller, once each (it takes
# minutes): -enr cotan -pcp 0 with our final count and radius σ = 2h (fixed
# count), and -enr qwell:0.64 with its population control, radius h/0.64 so
# its well sits at our target spacing h. On THREADS (2) threads (puller's
# population control on one: it aborts with more). The
# machine may be shared: times are wall clock, say so when quoting them.
set -euo pipefail
build=${1:?usage: compare-puller.sh BUILD_DIR [CASE...]}
shift
cases=("$@")
((${#cases[@]})) || cases=(sphere box head-skin bonsai lidc2-bone aneurism)
runs=${RUNS:-3}
threads=${THREADS:-2}
data=$(cd "$(dirname "$0")/../../shared/data" 2>/dev/null && pwd || true)
vf=$build/volumeflies
bridge=$build/puller_bridge
command -v teem-puller >/dev/null || { echo "teem-puller not found (apt-get install teem-apps)" >&2; exit 2; }
command -v teem-unu >/dev/null || { echo "teem-unu not found (apt-get install teem-apps)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$build/pocl-cache}

now() { date +%s.%N; }
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

printf '%-11s %-22s %8s %9s %7s %7s %7s %7s\n' case tool time_s particles nn_cv clumps holes lattice
for c in "${cases[@]}"; do
  case $c in
    sphere)     vol="phantom = \"sphere\"\nsize = 96"; spec=phantom:sphere:96; iso=127.5; dx=0.01 ;;
    box)        vol="phantom = \"box\"\nsize = 96"; spec=phantom:box:96; iso=127.5; dx=0.01 ;;
    head-skin)  vol="phantom = \"head\"\nsize = 128"; spec=phantom:head:128; iso=40; dx=0.005 ;;
    bonsai)     vol="file = \"$data/bonsai.vti\""; spec=$data/bonsai.vti; iso=50; dx=0.006 ;;
    lidc2-bone) vol="file = \"$data/LIDC2.mha\""; spec=$data/LIDC2.mha; iso=180; dx=0.004 ;;
    aneurism)   vol="file = \"$data/aneurism.vti\""; spec=$data/aneurism.vti; iso=100; dx=0.005 ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
  if [[ $spec != phantom:* && ! -f $spec ]]; then echo "$c: $spec not found, skipped" >&2; continue; fi
  scene=$work/$c.toml
  printf 'seed = 1\n\n[volume]\n%b\n\n[output]\nfiles = ["unused.svg"]\n\n[[swarm]]\nname = "s"\n\n[[swarm.script]]\ntype = "InitIsoBruteforce"\niso = %s\nstep = %s\n\n[[swarm.script]]\ntype = "DistributeFloaters"\nsteps = 25\n\n[[swarm.script]]\ntype = "ControlPopulation"\n\n[swarm.visualiser]\ntype = "Dots"\n' \
    "$vol" "$iso" "$dx" > "$scene"
  times=()
  for ((r = 0; r < runs; ++r)); do
    t0=$(now); "$vf" stats -q --json --threads "$threads" "$scene" > "$work/ours.json"; t1=$(now)
    times+=("$(echo "$t1 - $t0" | bc)")
  done
  t=$(printf '%s\n' "${times[@]}" | median)
  read -r n cv cl ho la < <(python3 -c "import json;r=json.load(open('$work/ours.json'))[-1];print(r['particles'],r['nn_cv'],r['nn_clumps'],r['nn_holes'],r['lattice'])")
  printf '%-11s %-22s %8.2f %9d %7.4f %7.4f %7.4f %7.3f\n' "$c" "volumeflies" "$t" "$n" "$cv" "$cl" "$ho" "$la"
  h=$(python3 -c "import math;print($dx*math.sqrt(4/(3*math.sqrt(3))))")
  "$bridge" nrrd "$spec" "$work/v.nrrd" > /dev/null
  for mode in cotan qwell; do
    if [[ $mode == cotan ]]; then
      nt=$threads
      args=(-enr cotan -pcp 0 -np "$n" -irad "$(python3 -c "print(2*$h)")")
    else
      # Its population control aborts ("corrupted double-linked list") with
      # more than one thread (Debian 12's teem 1.11), so it runs on one.
      nt=1
      args=(-enr qwell:0.64 -np "$n" -irad "$(python3 -c "print($h/0.64)")")
    fi
    t0=$(now)
    teem-puller -nt "$nt" -vol "$work/v.nrrd:scalar:V" -info "isoval-c:V:v:$iso:1" isogvec:V:gv isohess:V:hess \
      "${args[@]}" -o "$work/pos.nrrd" > "$work/puller-$mode.log" 2>&1 || { echo "$c: puller $mode failed, see log" >&2; tail -3 "$work/puller-$mode.log" >&2; continue; }
    t1=$(now)
    teem-unu save -f text -i "$work/pos.nrrd" -o "$work/pos.txt"
    read -r pn pcv pcl pho pla < <("$bridge" measure "$spec" "$work/pos.txt" "$dx" | python3 -c "import json,sys;r=json.load(sys.stdin);print(r['particles'],r['nn_cv'],r['nn_clumps'],r['nn_holes'],r['lattice'])")
    printf '%-11s %-22s %8.2f %9d %7.4f %7.4f %7.4f %7.3f\n' "$c" "teem-puller $mode" "$(echo "$t1 - $t0" | bc)" "$pn" "$pcv" "$pcl" "$pho" "$pla"
  done
done

#!/usr/bin/env bash
# Runs the libFuzzer targets (docs/robustness.md).
#
#   scripts/fuzz.sh [-t SECONDS] [-n RUNS] [-b BUILD] [TARGET...]   fuzz each target in turn
#                                       (until SECONDS, default 60, or RUNS executions)
#   scripts/fuzz.sh --replay [-b BUILD] [TARGET...]                  run each seed and regression input once
#
# Builds BUILD (default build-fuzz or $VF_FUZZ_BUILD; clang, -DVF_FUZZ=ON; for
# --replay also an existing -DVF_SANITIZE=ON build, as CI's build-asan), writes
# the seed corpus into BUILD/fuzz/seeds, keeps the growing corpus in
# BUILD/fuzz/corpus and findings in BUILD/fuzz/artifacts/TARGET/. Fuzzing
# runs one target at a time, niced, one job, with -rss_limit_mb=2048 and
# -timeout=1 (an input taking over a second is a finding). Prints per
# target: executions, seconds, coverage (libFuzzer's cov and ft) and
# findings. --replay (what CI runs) fails if any input crashes.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VF_FUZZ_BUILD:-$root/build-fuzz}
mode=fuzz seconds=60 runs=""
all=(nrrd nhdr mha mhd vti nifti desc vdb dicom scene preview)
targets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -t) seconds="$2"; shift 2 ;;
    -n) runs="$2"; shift 2 ;;
    -b) build=$(realpath -m "$2"); shift 2 ;;
    --replay) mode=replay; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ ${#targets[@]} -eq 0 ]] && targets=("${all[@]}")

# An existing sanitizer build (-DVF_SANITIZE=ON, e.g. build-asan) has the
# targets linked with fuzz/replay_main.cpp: enough for --replay, and no clang.
if [[ ! -f "$build/build.ninja" ]] && ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi
if [[ $mode == fuzz && -f "$build/CMakeCache.txt" ]] && ! grep -q '^VF_FUZZ:BOOL=ON' "$build/CMakeCache.txt"; then
  echo "fuzz.sh: $build is not a libFuzzer build (-DVF_FUZZ=ON); it can only --replay" >&2
  exit 2
fi
if [[ ! -f "$build/build.ninja" ]]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DVF_FUZZ=ON >/dev/null
fi
cmake --build "$build" -j2 --target fuzz_all >/dev/null

bin="$build/fuzz"
seeds="$bin/seeds"
python3 "$root/fuzz/make_seeds.py" "$seeds"
mkdir -p "$seeds/vdb"
"$bin/fuzz_vdb_seeds" "$seeds/vdb"
"$bin/fuzz_dicom_seeds" "$seeds/dicom" >/dev/null

# OpenVDB and TBB keep process-lifetime allocations that LeakSanitizer would
# report at exit of every run; real leaks in our code still show.
export LSAN_OPTIONS="suppressions=$root/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# libFuzzer refuses a single allocation over -rss_limit_mb; the replay
# driver of a sanitizer build has no such limit, and ASan without the
# release build's address-space cap would zero-fill the gigabytes a corrupt
# DICOM length asks for (minutes). ASan's own limit ends that child at once,
# which the parent reports as the one-line error the release build gives.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}max_allocation_size_mb=2048"

status=0
if [[ $mode == replay ]]; then
  for t in "${targets[@]}"; do
    inputs=("$seeds/$t")
    [[ -d "$root/fuzz/regressions/$t" ]] && inputs+=("$root/fuzz/regressions/$t")
    n=$(find "${inputs[@]}" -type f | wc -l)
    log="$bin/replay-$t.log"
    # -runs=0 executes every file given once; a crash ends the run non-zero.
    # From the build folder: a reader child that crashes on a regression
    # input leaves libFuzzer's artifact in the current folder, not the checkout.
    if (cd "$bin" && "$bin/fuzz_$t" -rss_limit_mb=2048 -timeout=10 -runs=0 "${inputs[@]}" >"$log" 2>&1); then
      printf '%-6s %4d inputs  ok\n' "$t" "$n"
    else
      printf '%-6s %4d inputs  FAILED (see %s)\n' "$t" "$n" "$log"
      status=1
    fi
  done
  exit $status
fi

# Each run fuzzes its own copy of the binaries, so a rebuild meanwhile (or a
# second run) does not swap them under libFuzzer's fork-mode jobs.
run="$bin/run-$$"
mkdir -p "$run"
trap 'rm -rf "$run"' EXIT
printf '%-6s %12s %8s %7s %7s %9s\n' target executions seconds cov ft findings
for t in "${targets[@]}"; do
  corpus="$bin/corpus/$t" artifacts="$bin/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  # With both -t and -n a target stops at whichever comes first.
  limit=(-max_total_time="$seconds")
  [[ -n $runs ]] && limit+=(-runs="$runs")
  log="$bin/fuzz-$t.log"
  start=$(date +%s)
  # -fork=1 keeps fuzzing past a finding (each is saved under artifacts).
  # Run from the artifacts folder: the .vdb loader's forked reader inherits
  # libFuzzer's crash handler and saves its own crashes in the current folder.
  cd "$artifacts"
  cp "$bin/fuzz_$t" "$run/"
  nice -n 10 "$run/fuzz_$t" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -rss_limit_mb=2048 -timeout=1 -print_final_stats=1 "${limit[@]}" \
    -artifact_prefix="$artifacts/" "$corpus" "$seeds/$t" >"$log" 2>&1 || true
  cd "$root"
  elapsed=$(( $(date +%s) - start ))
  # Status lines start "#EXECUTIONS" (in fork mode "#EXECUTIONS: cov: ...").
  execs=$(grep -ao '^#[0-9]*' "$log" | tail -1 | tr -d '#')
  cov=$(grep -ao 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  ft=$(grep -ao 'ft: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  found=$(find "$artifacts" -type f | wc -l)
  printf '%-6s %12s %8s %7s %7s %9s\n' "$t" "${execs:-?}" "$elapsed" "${cov:-?}" "${ft:-?}" "$found"
  [[ $found -gt 0 ]] && status=1
done
exit $status

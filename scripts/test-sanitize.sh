#!/usr/bin/env bash
# CI's sanitizer pass (docs/robustness.md), after scripts/test.sh:
#  1. builds the project with -fsanitize=address,undefined
#     -fno-sanitize-recover=all (VF_SANITIZE=ON) in build-asan/ and runs the
#     lean subset of the suite: unit, loader, scene and CLI tests, without
#     the real-scan sweeps and benchmarks (VF_SANITIZE_EXCLUDE);
#  2. replays every fuzz target over its seed corpus and fuzz/regressions/,
#     the targets linked in the same build with fuzz/replay_main.cpp (no
#     clang and no second build of the library).
# Any sanitizer report fails the run, and so does a test over five minutes
# (the slowest takes under 90 s): a hang is a failure, not a CI timeout.
# -O1 -g1: half the compile time of -O2 -g, and still file:line in reports.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VF_ASAN_BUILD:-$root/build-asan}
jobs=${VF_JOBS:-$(nproc)}
# The lean subset: loaders and the malformed corpus, the scene parser and
# registry, the CLI, the run context (two sessions in two threads), and the
# unit tests of the data structures between them.
include=${VF_SANITIZE_INCLUDE:-'^(Nrrd|Nifti|Vdb|MetaImage|Desc|Vti|Volume|Limits|Parallel|ChildReader|BadCorpus|Histogram|DicomRefusal|DicomGeometry|Scene|Registry|Cli|ResourceLimits|Interrupt|Orientation|Output|Ply|Compose|Drawing|MarkList|CellGrid|BlurredVolume|InitIsoBruteforce|SwarmFields|Session|Layout|Anatomy|Label[A-Za-z]*|Components|FarOccluders|Preview|ViewInvariants|ContourTruth|EmptyDrawing|Suggestive|ClipSection|NamedIso|RegionLocation)\.'}
# Within it, the real-scan sweeps, benchmarks and whole renders: minutes
# under ASan, and no loader or parser code the rest lacks.
exclude=${VF_SANITIZE_EXCLUDE:-'Real|Lidc|Bonsai|Aneurism|Pydicom|Timing|Bench|Cli\.(SameSceneAndSeed|Demo|Stats|CheckVisibility)'}

# No Python module here: loading an ASan-built extension into an uninstrumented
# interpreter needs libasan preloaded, and the module adds no parser of its own.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DVF_SANITIZE=ON -DVF_PYTHON=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target vf_tests fuzz_all

export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$build/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"
# PoCL and the OpenCL ICD loader keep allocations for the process lifetime;
# LeakSanitizer would report them at every exit. Leaks in our code still show.
export LSAN_OPTIONS="suppressions=$root/fuzz/lsan.supp:print_suppressions=0"
# No allocation over 2 GiB: the release build caps a reader child's address
# space, which ASan's shadow rules out, so a corrupt length would otherwise
# be zero-filled for minutes; ASan's limit ends that child at once instead.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0:max_allocation_size_mb=2048"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$build"
# A failed test runs once more (--repeat until-pass:2): a fork from a
# threaded process can leave the child stuck on a lock ASan's allocator held
# at the fork (docs/robustness.md), a race of this build alone; a sanitizer
# report on our code fails both runs. Five minutes a test: the slowest here
# takes under 90 s.
ctest --output-on-failure --timeout 300 --repeat until-pass:2 -j "$jobs" -R "$include" -E "$exclude|^Session\.TwoScenes"
# The two-sessions test opens two PoCL devices; PoCL's worker threads live on
# until the process exits, and LeakSanitizer's stop-the-world tracer at exit
# has crashed on them (signal 11 after the test passed). ASan and UBSan still
# check the whole run; only the exit-time leak scan is off for it.
ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" ctest --output-on-failure --timeout 300 --repeat until-pass:2 -R '^Session\.TwoScenes'

"$root/scripts/fuzz.sh" --replay -b "$build"

#!/usr/bin/env bash
# Installs the Debian 12 packages VolumeFlies builds and runs with, skipping
# the ones already present so a prepared machine costs no network access.
set -euo pipefail
# libboost-iostreams-dev: OpenVDB's FindOpenVDB.cmake requires it (VolumeFlies
# itself does not use Boost). python3: the malformed-input corpus and the
# fuzz seeds (docs/robustness.md); CI replays the fuzz targets in the GCC
# sanitizer build, so clang is only for fuzzing itself (scripts/fuzz.sh
# says to install clang and libclang-rt-14-dev).
# fonts-dejavu-core: the annotations' text. librsvg2-bin, poppler-utils,
# chromium: the viewer checks (tests/check-viewers.py; they skip without).
# libcpp-httplib-dev: the preview's server; ffmpeg: turntable videos;
# nodejs, npm: the preview's browser test (puppeteer-core, from npm, below);
# snakemake: the cohort workflow (samples/workflow) and its test.
# pybind11-dev, python3-dev, python3-numpy: the Python module (docs/python.md);
# python3-pytest runs its tests, python3-nibabel its NIfTI interoperability test.
# libhersheyfont-dev, hershey-fonts-data: the plotter file's text (docs/plotter.md).
packages=(cmake ninja-build pkg-config g++ pocl-opencl-icd ocl-icd-opencl-dev
  opencl-headers libembree-dev libopenvdb-dev libboost-iostreams-dev
  libcairo2-dev libcli11-dev libgtest-dev libtomlplusplus-dev zlib1g-dev
  libpugixml-dev nlohmann-json3-dev libgdcm-dev libgdcm-tools python3-pydicom
  python3 fonts-dejavu-core librsvg2-bin poppler-utils chromium
  libcpp-httplib-dev ffmpeg snakemake pybind11-dev python3-dev python3-numpy python3-pytest
  python3-nibabel libhersheyfont-dev hershey-fonts-data)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# A node from elsewhere (nodesource) would conflict with Debian's: only when none.
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)
root=$(cd "$(dirname "$0")/.." && pwd)
browser_test_deps() {
  # puppeteer-core drives the system chromium; no browser is downloaded.
  if [[ ! -d "$root/tests/browser/node_modules/puppeteer-core" ]] && command -v npm >/dev/null; then
    echo "installing the browser test's npm packages (tests/browser)" >&2
    npm ci --prefix "$root/tests/browser" --no-audit --no-fund --loglevel=error >&2 ||
      echo "install-deps: npm ci failed; the browser test will skip" >&2
  fi
}
if ((${#missing[@]} == 0)); then
  browser_test_deps
  exit 0
fi
echo "installing: ${missing[*]}" >&2
if [[ $(id -u) -ne 0 ]]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
browser_test_deps

#!/usr/bin/env bash
# crushlab quick start: set up (Debian packages, Release build) and then
#   run   — run the default crushing series (cases/crush/crush_default.toml)
#   test  — run the whole test suite through ctest
# Idempotent: packages are installed only when missing, the build is incremental.
# Usage: bash scripts/crushlab.sh run|test
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(build-essential cmake pkg-config ccache libeigen3-dev libdeal.ii-dev libhdf5-dev libhwy-dev
          libhdf5-openmpi-dev gmsh libgmsh-dev libgtest-dev libtomlplusplus-dev
          pybind11-dev python3-dev python3-numpy python3-h5py python3-matplotlib python3-pytest)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "crushlab: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

JOBS=${CRUSHLAB_JOBS:-$(nproc)}
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build -j "$JOBS"

case "${1:-run}" in
  run)
    # The main job: the default crushing series. A previous result is kept: each run gets its
    # own folder.
    out="results/crush_default-$(date +%Y%m%d-%H%M%S)"
    ./build/bin/crushlab crush cases/crush/crush_default.toml --output "$out"
    ;;
  test)
    cd build && ctest --output-on-failure -j "$JOBS"
    ;;
  *)
    echo "usage: bash scripts/crushlab.sh run|test" >&2; exit 1 ;;
esac

#!/usr/bin/env bash
# Installs the Debian 12 packages pcl_spinrec needs to build, test and benchmark.
# Idempotent: does nothing when every package is present; uses sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git time
  lld                  # LLVM's linker: scripts/test.sh links its builds with it (faster)
  libpcl-dev libeigen3-dev libflann-dev liblz4-dev libboost-all-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev   # scene preset JSON (simulator) and result.json
  libembree-dev        # ray casting for the TLS scan simulator
  libpugixml-dev       # E57's XML section (the E57 reader)
  clang-format
  clang libclang-rt-14-dev   # libFuzzer + sanitizer runtimes (scripts/fuzz_ci.sh, scripts/tsan.sh)
  libomp-14-dev        # clang's OpenMP runtime with Archer, for ThreadSanitizer (scripts/tsan.sh)
  gnuplot-nox          # PNG charts of the benchmark tables (scripts/bench_plots.sh)
  libopencv-contrib-dev  # OpenCV's point-pair-feature detector: a benchmark peer only (bench/peers)
  libopenmpi-dev openmpi-bin  # pcl_spinrec_campaign over MPI ranks (PCL_SPINREC_WITH_MPI)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present" >&2
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install_deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"

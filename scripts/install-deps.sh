#!/usr/bin/env bash
# Installs every Debian package rangemap needs to build, test and benchmark.
# Idempotent: re-running it on a machine that has everything is a quick no-op.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  libopencv-dev
  liboctomap-dev
  libpcl-dev
  libtbb-dev
  zlib1g-dev libzstd-dev libpng-dev libturbojpeg0-dev libdeflate-dev liblzf-dev
  libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev pybind11-dev python3-numpy python3-pytest  # the Python module and its tests
  python3-open3d  # Open3D conversions, tested when importable
  libopenvdb-dev python3-openvdb  # the voxel map's .vdb, and OpenVDB's Python module that reads it in a test
  libjs-three  # three.js r111, embedded into map-build's .html 3D view
  chromium  # the headless browser the 3D view is tested in
  libmrpt-obs-dev libmrpt-maps-dev  # MRPT 2.5.8, the reference the interop tests hold rangemap to (never linked by the libraries)
  clang-tidy clang-format  # the function-size check and the layout
  slurmctld slurmd slurm-client  # the one-node Slurm cluster map-build's Slurm executor is tested on
  clang libclang-rt-14-dev  # the fuzzer runtime: only a recommendation of clang's, and recommendations are not installed
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

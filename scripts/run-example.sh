#!/usr/bin/env bash
# Sets up and builds rangemap, then runs its sample job on data shipped in data/: projects a real
# TUM RGB-D depth frame to a 3D point cloud and reports what it produced.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RANGEMAP_JOBS:-2}"

scripts/install-deps.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/release -j "$jobs" --target project-depth
build/release/apps/project-depth/project-depth data/tum_rgbd_fr1_rpy_10/depth/1305031229.528784.png

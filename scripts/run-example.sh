#!/usr/bin/env bash
# Sets up and builds rangemap, then runs its main job on data shipped in data/: map-build turns
# 10 real TUM RGB-D frames and their ground-truth poses into an OctoMap (.bt), a point cloud of
# occupied voxels (.pcd) and a top-view preview (.png), in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RANGEMAP_JOBS:-2}"

scripts/install-deps.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=OFF >/dev/null
cmake --build build/release -j "$jobs" --target map-build
mkdir -p out
build/release/apps/map-build/map-build data/tum_rgbd_fr1_rpy_10 \
  -o out/tum_fr1_rpy.bt -o out/tum_fr1_rpy.pcd -o out/tum_fr1_rpy.png -o out/tum_fr1_rpy.html --stats out/tum_fr1_rpy.json

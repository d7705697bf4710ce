#!/usr/bin/env bash
# Builds the benchmarks (Release), runs each beside its baseline in the same binary, and writes
# bench/RESULTS.md with the machine, build type, date, every figure and every ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RANGEMAP_JOBS:-2}"

scripts/install-deps.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DRANGEMAP_WERROR=ON -DCMAKE_UNITY_BUILD=OFF -DRANGEMAP_BUILD_BENCH=ON >/dev/null
cmake --build build/release -j "$jobs" --target bench_projection bench_image_files bench_pcd_files bench_octree bench_voxel_map bench_map_build bench_python bench_live_map bench_map_files bench_remap bench_tiled_build
mkdir -p build/bench-results
# Repetitions in random order across a binary's benchmarks: this VM's speed drifts by tens of
# percent over minutes, and run back to back a candidate's five repetitions and its baseline's
# would meet different states of it. Interleaved, both medians come from the same stretch of time.
interleave=--benchmark_enable_random_interleaving=true
for b in bench_projection bench_image_files bench_pcd_files bench_octree bench_voxel_map bench_map_build bench_python bench_live_map bench_map_files bench_remap; do
  build/release/bench/$b --benchmark_repetitions=5 "$interleave" --benchmark_report_aggregates_only=true \
    --benchmark_out=build/bench-results/$b.json --benchmark_out_format=json
done
# The tiled builds take a minute each: medians of 3.
build/release/bench/bench_tiled_build --benchmark_repetitions=3 "$interleave" --benchmark_report_aggregates_only=true \
  --benchmark_out=build/bench-results/bench_tiled_build.json --benchmark_out_format=json
python3 scripts/bench_report.py build/bench-results bench/RESULTS.md
python3 scripts/readme_results.py --write
echo "wrote bench/RESULTS.md and the README's table"

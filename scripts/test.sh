#!/usr/bin/env bash
# Sets up, builds and runs rangemap's whole test suite, twice: a Release build with warnings as
# errors, then an AddressSanitizer + UndefinedBehaviorSanitizer build; then the concurrent tests
# under ThreadSanitizer, and the libFuzzer targets for a bounded time. Usable on a fresh machine.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${RANGEMAP_JOBS:-2}"

scripts/install-deps.sh

echo "== README's performance table against bench/RESULTS.md [${SECONDS} s] =="
python3 scripts/readme_results.py --check

# Every build below is a unity build (8 sources per compiler run: the heavy headers, gtest,
# pybind11, OpenCV, PCL, are parsed once per batch): on two cores the Release build takes about
# 5 minutes instead of 10. A source that only compiles after its batch's neighbours would pass
# here: scripts/run-example.sh and scripts/bench.sh compile every file on its own (and
# reconfigure build/release so).
unity=(-DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8)

echo "== Release build (-Wall -Wextra -Werror) [${SECONDS} s] =="
# The benchmarks are built (and run) by scripts/bench.sh, not here: they are no test.
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DRANGEMAP_WERROR=ON "${unity[@]}" -DRANGEMAP_BUILD_BENCH=OFF
cmake --build build/release -j "$jobs"
ctest --test-dir build/release -j "$jobs" --output-on-failure

echo "== Slurm: map-build --executor slurm on a one-node cluster of this machine [${SECONDS} s] =="
status=0
tests/apps/slurm_executor.sh build/release/apps/map-build/map-build build/release/apps/synth-city/synth-city || status=$?
if [ "$status" -ne 0 ] && [ "$status" -ne 77 ]; then exit "$status"; fi

echo "== Function size (clang-tidy readability-function-size, 60 lines) [${SECONDS} s] =="
scripts/check-function-size.sh

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build [${SECONDS} s] =="
# -O1 (AddressSanitizer's recommended level) and line tables only (-g1): reports still name
# functions, files and lines, and a heavy test file compiles in 18 s instead of 45 with -O2 -g.
cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRANGEMAP_WERROR=ON "${unity[@]}" \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DRANGEMAP_SANITIZE=ON -DRANGEMAP_BUILD_BENCH=OFF \
      -DRANGEMAP_BUILD_PYTHON=OFF  # an instrumented module would need the sanitizer runtime preloaded into python3
cmake --build build/sanitize -j "$jobs"
# Every test but the 60-frame tree comparison (90 s under ASan), whose code paths the 10-frame
# one runs on the shipped frames, the tiled builds of the shared TUM and KITTI data and of a
# synthetic city, whose code paths the tiled builds of the shipped frames run, and the sweep of
# six tile depths and group counts over the shipped frames (70 s under ASan), whose code paths
# the split, hand-run and --octomap-exact tiled builds run; the Release stage runs them all.
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  ctest --test-dir build/sanitize -j "$jobs" --output-on-failure \
    -E '^(MapBuild\.OctomapExactEqualsThePlainPipelineOnSixtyFrames|MapBuildTiles\.Shared(Kitti|Tum).*|MapBuildTiles\.LocalExecutorGivesTheOneProcessMapOnTheShippedTumFrames|SynthCity\.TiledBuildsOfACityEqualTheOneProcessMap)$'

echo "== ThreadSanitizer: the concurrent tests (maps queried and cast from while they grow, free voxels marked from several threads) [${SECONDS} s] =="
# Only the test programs labelled "concurrent" are built; the maps insert on one thread there and
# the walkers run on std::threads, as oneTBB's own hand-offs between its workers are not
# instrumented.
cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRANGEMAP_WERROR=ON "${unity[@]}" \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DRANGEMAP_SANITIZE_THREAD=ON -DRANGEMAP_BUILD_BENCH=OFF \
      -DRANGEMAP_BUILD_PYTHON=OFF -DRANGEMAP_BUILD_APPS=OFF
cmake --build build/tsan -j "$jobs" --target test_live_map test_cast_scan_concurrent test_thread_bits_concurrent
TSAN_OPTIONS="halt_on_error=1:suppressions=$PWD/tests/tsan.supp" \
  ctest --test-dir build/tsan -L concurrent -j "$jobs" --output-on-failure

echo "== libFuzzer: rawlog and simplemap readers, trajectory parser, image decoder, TUM/KITTI/external files, scan graphs, .bt/.ot/.pcd/.ply/.vdb readers, bounded time [${SECONDS} s] =="
fuzz_seconds="${RANGEMAP_FUZZ_SECONDS:-20}"
cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" "${unity[@]}" -DRANGEMAP_WERROR=ON \
      -DCMAKE_CXX_COMPILER=clang++ \
      -DRANGEMAP_BUILD_FUZZERS=ON -DRANGEMAP_BUILD_TESTS=OFF -DRANGEMAP_BUILD_BENCH=OFF -DRANGEMAP_BUILD_APPS=OFF -DRANGEMAP_BUILD_PYTHON=OFF
cmake --build build/fuzz -j "$jobs" --target fuzz_rawlog fuzz_trajectory fuzz_image fuzz_sequence fuzz_map_files fuzz_vdb
corpus="$(mktemp -d)"
trap 'rm -rf "$corpus"' EXIT
mkdir -p "$corpus/rawlog" "$corpus/trajectory" "$corpus/image" "$corpus/sequence" "$corpus/map_files" "$corpus/vdb"
# Seeds: the MRPT rawlogs the project ships (data/mrpt, decompressed, so mutations reach the
# object layouts), and the project's own trajectory files.
shared=../shared/data
for f in test-3d-obs-ground test-imu-obs-format3 localization_demo kf-slam_demo; do
  zcat "data/mrpt/$f.rawlog" > "$corpus/rawlog/$f"
done
# 2D scans with odometry (the first 20 kB of SENA's), and a simplemap in the pre-0.5.5 framing.
zcat data/mrpt/2006-01ENE-21-SENA_Telecom_Faculty_one_loop_only.rawlog | head -c 20000 > "$corpus/rawlog/sena" || true
zcat data/mrpt/localization_demo.simplemap.gz > "$corpus/rawlog/localization_demo.simplemap"
zcat data/mrpt/test_velodyne_VLP16.rawlog > "$corpus/rawlog/velodyne"
zcat data/mrpt/rot_scan_2d.rawlog > "$corpus/rawlog/rot_scan_2d"
head -40 data/tum_rgbd_fr1_rpy_10/groundtruth.txt > "$corpus/trajectory/tum.txt"
printf '1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1.5 0 1 0 0 0 0 1 -2\n' > "$corpus/trajectory/kitti.txt"
# Small PNGs and JPEGs of each layout (tests/fuzz/seeds) and one real 16-bit depth frame.
cp tests/fuzz/seeds/image/* "$corpus/image/"
cp data/tum_rgbd_fr1_rpy_10/depth/1305031229.528784.png "$corpus/image/depth.png"
# The sequence target's first byte picks the file (0 depth.txt, 2 calib.txt, 3 times.txt,
# 4 a KITTI scan, 5-8 external points and range files, 9 a scan graph): one real file of each.
{ printf '\x00'; head -20 data/tum_rgbd_fr1_rpy_10/depth.txt; } > "$corpus/sequence/depth"
{ printf '\x02'; printf 'P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 -0.27\n'; } > "$corpus/sequence/calib"
{ printf '\x03'; printf '0.000000e+00\n1.036359e-01\n'; } > "$corpus/sequence/times"
if [ -d "$shared/kitti_odometry_00_excerpt" ]; then
  { printf '\x04'; head -c 4096 "$shared/kitti_odometry_00_excerpt/sequences/00/velodyne/000094.bin"; } > "$corpus/sequence/scan"
fi
{ printf '\x06'; printf '1 2 3\n4 5 6\n7 8 9\n'; } > "$corpus/sequence/points_txt"
{ printf '\x09'; cat data/octomap/spherical_scan.graph; } > "$corpus/sequence/scan_graph"
# Small .bt, .ot, colour .ot, .pcd and .ply files (tests/fuzz/seeds/map_files: the selector
# byte, then the file).
cp tests/fuzz/seeds/map_files/* "$corpus/map_files/"
# A small voxel map's .vdb (one TUM frame at 0.2 m, with colour).
cp tests/fuzz/seeds/vdb/* "$corpus/vdb/"
# Inputs that once crashed a target start every run, so a regression shows up in the first second.
for t in rawlog trajectory image sequence map_files vdb; do
  [ -d "tests/fuzz/regressions/$t" ] && cp tests/fuzz/regressions/$t/* "$corpus/$t/" || true
done
for t in rawlog trajectory image sequence map_files vdb; do
  # .vdb inputs stay near the seed's size: each one forks a reader, and the parent's checks of
  # what it returns grow with the file.
  max_len=400000
  [ "$t" = vdb ] && max_len=100000
  build/fuzz/tests/fuzz/fuzz_$t -max_total_time="$fuzz_seconds" -max_len="$max_len" -rss_limit_mb=2048 \
    -timeout=20 -print_final_stats=1 -artifact_prefix="build/fuzz/crash-$t-" "$corpus/$t" 2>&1 | tail -n 12
done
echo "fuzz: no crash in ${fuzz_seconds} s per target"
echo "== all passed in ${SECONDS} s =="

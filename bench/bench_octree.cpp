// OctoMap-compatible insertion: rangemap's OccupancyOctree beside OctoMap's own
// insertPointCloud (lazy_eval = false) on the same real TUM frames, into a fresh tree per frame.
#include "BenchData.h"

#include <SyntheticScenes.h>

#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/RenderDepth.h>
#include <rangemap/maps/VoxelMap.h>

#include <benchmark/benchmark.h>

using namespace rangemap;

namespace {

// Loaded on first use: every benchmark calls it before its timed loop.
const std::vector<Scan>& frames() { return bench::tumScans(); }

void BM_OctoMapInsertPointCloud(benchmark::State& state) {
  bench::runOctoMapOnTumFrames(state, double(state.range(0)) / 100.0, state.range(1) != 0);
}
BENCHMARK(BM_OctoMapInsertPointCloud)->Args({5, 0})->Args({5, 1})->ArgNames({"res_cm", "discretize"})
    ->Unit(benchmark::kMillisecond)->Iterations(10);

void BM_RangemapOccupancyOctree(benchmark::State& state) {
  OccupancyOptions options;
  options.resolution = static_cast<double>(state.range(0)) / 100.0;
  const bool discretize = state.range(1) != 0;
  const int threads = static_cast<int>(state.range(2));
  std::size_t i = 0;
  frames();
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<OccupancyOctree>(OctreeOptions{options, discretize, threads});
    state.ResumeTiming();
    map->insertScan(frames()[i % frames().size()]);
    benchmark::DoNotOptimize(map.get());
    state.PauseTiming();
    map.reset();
    ++i;
    state.ResumeTiming();
  }
}
BENCHMARK(BM_RangemapOccupancyOctree)
    ->Args({5, 0, 1})->Args({5, 0, 2})->Args({5, 1, 1})->Args({5, 1, 2})
    ->ArgNames({"res_cm", "discretize", "threads"})->Unit(benchmark::kMillisecond)->Iterations(10);

// The synthetic room: long rays (~100 voxels at 5 cm), where ray tracing dominates.
void BM_OctoMapRoom(benchmark::State& state) {
  const Scan scan = test::roomCameraScan();
  const octomap::Pointcloud cloud = test::toOctomapCloud(scan);
  const double res = double(state.range(0)) / 100.0;
  for (auto _ : state) {
    octomap::OcTree tree(res);
    tree.insertPointCloud(cloud, test::octomapOrigin(scan), -1, false, false);
    benchmark::DoNotOptimize(tree.size());
  }
}
BENCHMARK(BM_OctoMapRoom)->Arg(5)->Arg(2)->ArgName("res_cm")->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_RangemapOctreeRoom(benchmark::State& state) {
  const Scan scan = test::roomCameraScan();
  OccupancyOptions options;
  options.resolution = double(state.range(0)) / 100.0;
  for (auto _ : state) {
    OccupancyOctree map({options, false, int(state.range(1))});
    map.insertScan(scan);
    benchmark::DoNotOptimize(map.leafCount());
  }
}
BENCHMARK(BM_RangemapOctreeRoom)->Args({5, 2})->Args({2, 2})->ArgNames({"res_cm", "threads"})
    ->Unit(benchmark::kMillisecond)->Iterations(2);

// Memory per known voxel after the 10 shipped frames at 5 cm: OctoMap's memoryUsage() beside
// VoxelMap's, as counters (the time is not the point of this one).
void BM_MemoryPerVoxel(benchmark::State& state) {
  OccupancyOptions options;
  options.resolution = 0.05;
  double octomap_bytes = 0, voxel_bytes = 0, leaves = 0, voxels = 0;
  for (auto _ : state) {
    OccupancyOctree octree({options});
    VoxelMap voxel({options, false});  // the same rays as the octree
    for (const Scan& s : frames()) {
      octree.insertScan(s);
      voxel.insertScan(s);
    }
    octomap_bytes = double(octree.memoryUsage());
    voxel_bytes = double(voxel.memoryUsage());
    leaves = double(octree.leafCount());
    voxels = double(voxel.knownVoxelCount());
  }
  state.counters["octomap_bytes_per_leaf"] = octomap_bytes / leaves;
  state.counters["voxelmap_bytes_per_voxel"] = voxel_bytes / voxels;
  state.counters["octomap_MB"] = octomap_bytes / 1e6;
  state.counters["voxelmap_MB"] = voxel_bytes / 1e6;
}
BENCHMARK(BM_MemoryPerVoxel)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

namespace {

// renderDepth through the octree's cells beside one castRay per pixel, on the map of the 10
// TUM frames at 5 cm, from a camera at frame 5's pose.
const OccupancyOctree& renderOctree() {
  static const std::unique_ptr<OccupancyOctree> map = [] {
    OctreeOptions o;
    o.occupancy.resolution = 0.05;
    auto m = std::make_unique<OccupancyOctree>(o);  // the octrees cannot be moved
    for (const Scan& s : bench::tumScans()) m->insertScan(s);
    return m;
  }();
  return *map;
}

void BM_RenderDepthOctreeByCastRay(benchmark::State& state) {
  const OccupancyOctree& map = renderOctree();
  const TCamera cam = test::tumDepthCamera();
  DepthImage depth;
  for (auto _ : state) {
    bench::depthByCastRay(map, cam, test::tumScanSensorPose(5), depth);
    benchmark::DoNotOptimize(depth.data());
  }
}
BENCHMARK(BM_RenderDepthOctreeByCastRay)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_RenderDepthOctree(benchmark::State& state) {
  const OccupancyOctree& map = renderOctree();
  const TCamera cam = test::tumDepthCamera();
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderDepth(map, cam, test::tumScanSensorPose(5), -1, int(state.range(0))).data());
  }
}
BENCHMARK(BM_RenderDepthOctree)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

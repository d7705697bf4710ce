// OctoMap-compatible insertion: rangemap's OccupancyOctree beside OctoMap's own
// insertPointCloud (lazy_eval = false) on the same real TUM frames, into a fresh tree per frame.
#include "BenchData.h"

#include <rangemap/maps/OccupancyOctree.h>

#include <benchmark/benchmark.h>

using namespace rangemap;

namespace {

const std::vector<Scan>& frames() { return bench::tumScans(); }

void BM_OctoMapInsertPointCloud(benchmark::State& state) {
  const double res = static_cast<double>(state.range(0)) / 100.0;
  const bool discretize = state.range(1) != 0;
  std::vector<octomap::Pointcloud> clouds;
  for (const Scan& s : frames()) clouds.push_back(bench::toOctomapCloud(s));
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto tree = std::make_unique<octomap::OcTree>(res);
    const Scan& s = frames()[i % frames().size()];
    state.ResumeTiming();
    tree->insertPointCloud(clouds[i % clouds.size()], octomap::point3d(s.origin.x(), s.origin.y(), s.origin.z()), -1,
                           false, discretize);
    benchmark::DoNotOptimize(tree.get());
    state.PauseTiming();
    tree.reset();
    ++i;
    state.ResumeTiming();
  }
}
BENCHMARK(BM_OctoMapInsertPointCloud)->Args({5, 0})->Args({5, 1})->ArgNames({"res_cm", "discretize"})
    ->Unit(benchmark::kMillisecond)->Iterations(10);

void BM_RangemapOccupancyOctree(benchmark::State& state) {
  OccupancyOptions options;
  options.resolution = static_cast<double>(state.range(0)) / 100.0;
  const bool discretize = state.range(1) != 0;
  const int threads = static_cast<int>(state.range(2));
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<OccupancyOctree>(options);
    map->setDiscretize(discretize);
    map->setThreads(threads);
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

}  // namespace

BENCHMARK_MAIN();

// Exact re-mapping after a loop closure: the 60 shared TUM fr1/rpy frames at 5 cm (ground-truth
// poses), the last 10 poses corrected as a pose-graph optimisation would (a rotation and a
// translation growing along the trajectory, up to 1° and 5 cm), brought into the map by
// RemappableVoxelMap::updatePoses, beside rebuilding the map from all 60 frames; the same for the
// OctoMap-exact octree (RemappableOctree).
#include <DataPaths.h>

#include <rangemap/integration/InsertObservation.h>
#include <rangemap/integration/RemappableMap.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <benchmark/benchmark.h>

#include <filesystem>

using namespace rangemap;

namespace {

struct Frames {
  std::vector<std::shared_ptr<Observation3DRangeScan>> observations;
  std::vector<Pose3D> poses, corrected;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    const std::string folder = test::sharedData("tum_rgbd_fr1_rpy").string();
    if (!std::filesystem::is_directory(folder)) return out;
    const io::TumRgbdFolder tum(folder);
    const auto truth = tum.groundTruth();
    for (std::size_t i = 0; truth && i < tum.size() && out.observations.size() < 60; ++i) {
      if (const auto pose = truth->at(tum.timestamp(i), 0.1)) out.observations.push_back(tum.load(i)), out.poses.push_back(*pose);
    }
    out.corrected = out.poses;
    const std::size_t n = out.poses.size();
    for (std::size_t k = n >= 10 ? n - 10 : 0, j = 1; k < n; ++k, ++j) {
      const double share = double(j) / 10.0;
      out.corrected[k] = Pose3D(0.05 * share, -0.03 * share, 0.01 * share, 0.0175 * share, 0.005 * share, 0.0) + out.poses[k];
    }
    return out;
  }();
  return f;
}

/// 5 cm; the octree is the OctoMap-exact one (insertPointCloud's tree, discretize=false) on the
/// default 2 threads.
template <class Map>
typename RemappableMap<Map>::Options optionsOf() {
  typename RemappableMap<Map>::Options o;
  o.occupancy.resolution = 0.05;
  return o;
}

template <class Map>
void BM_RebuildAfterLoopClosure(benchmark::State& state) {
  const Frames& f = frames();
  if (f.observations.size() < 60) return state.SkipWithError("the shared TUM fr1/rpy frames are not there");
  for (auto _ : state) {
    Map map(optionsOf<Map>());
    for (std::size_t i = 0; i < f.observations.size(); ++i) insertObservationInto(map, *f.observations[i], &f.corrected[i]);
    benchmark::DoNotOptimize(&map);
  }
}
BENCHMARK(BM_RebuildAfterLoopClosure<VoxelMap>)->Name("BM_RebuildAfterLoopClosure")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RebuildAfterLoopClosure<OccupancyOctree>)->Name("BM_RebuildOctreeAfterLoopClosure")->Unit(benchmark::kMillisecond)->Iterations(3);

template <class Map>
void BM_RemapAfterLoopClosure(benchmark::State& state) {
  const Frames& f = frames();
  if (f.observations.size() < 60) return state.SkipWithError("the shared TUM fr1/rpy frames are not there");
  std::map<ScanId, Pose3D> update;
  for (std::size_t k = f.poses.size() - 10; k < f.poses.size(); ++k) update[ScanId(k)] = f.corrected[k];
  RemapStats stats;
  std::size_t kept_bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<RemappableMap<Map>>(optionsOf<Map>());
    for (std::size_t i = 0; i < f.observations.size(); ++i) map->insert(ScanId(i), *f.observations[i], f.poses[i]);
    kept_bytes = map->keptBytes();
    state.ResumeTiming();
    stats = map->updatePoses(update);
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
  state.counters["scans_replayed"] = double(stats.scans_replayed);
  state.counters["blocks_reset"] = double(stats.blocks_reset);
  state.counters["kept_bytes_per_scan"] = double(kept_bytes) / double(f.observations.size());
}
BENCHMARK(BM_RemapAfterLoopClosure<VoxelMap>)->Name("BM_RemapAfterLoopClosure")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_RemapAfterLoopClosure<OccupancyOctree>)->Name("BM_RemapOctreeAfterLoopClosure")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

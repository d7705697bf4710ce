// map-build in tiles (#14) on a synthetic city: synth-city's 24×24 blocks (1.8 km square), 200
// scans of its 64-beam LiDAR driving 400 m of its streets, at 0.1 m with --max-range 50, to .bt.
// The one-process run beside --executor local with 1 and 2 workers, as whole processes (wall
// clock; peak_MB from wait4: the largest process of the run). From map-build's --stats: the share
// of the plan and of the merge in the whole, and the peak memory of the largest tile job, which
// falls as the tiles get smaller and more groups share the map.
#include "QuietProcess.h"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

using rangemap::bench::runQuietly;

const fs::path kWork = fs::temp_directory_path() / "rangemap-bench-city";

/// The city's sequence, written once per run of this binary (about 5 s).
const std::string& citySequence() {
  static const std::string path = [] {
    fs::remove_all(kWork);
    if (runQuietly(SYNTH_CITY, {(kWork / "city").string(), "--scans", "200", "--blocks", "24", "--speed", "20"}) < 0) return std::string();
    return (kWork / "city" / "sequences" / "00").string();
  }();
  return path;
}

std::vector<std::string> mapArgs(const std::string& out) {
  return {citySequence(), "--resolution", "0.1", "--max-range", "50", "-q", "-o", (kWork / out).string()};
}

void BM_CityOneProcess(benchmark::State& state) {
  if (citySequence().empty()) return state.SkipWithError("synth-city failed");
  double peak = 0;
  for (auto _ : state) {
    peak = runQuietly(MAP_BUILD, mapArgs("one.bt"));
    if (peak < 0) return state.SkipWithError("map-build failed");
  }
  state.counters["peak_MB"] = peak;
}
BENCHMARK(BM_CityOneProcess)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// Args: workers, tile depth, groups.
void BM_CityTiled(benchmark::State& state) {
  if (citySequence().empty()) return state.SkipWithError("synth-city failed");
  std::vector<std::string> args = mapArgs("tiled.bt");
  const std::string stats = (kWork / "stats.json").string();
  args.insert(args.end(), {"--executor", "local", "--workers", std::to_string(state.range(0)), "--tile-depth", std::to_string(state.range(1)),
                           "--groups", std::to_string(state.range(2)), "--stats", stats});
  double peak = 0;
  nlohmann::json s;
  for (auto _ : state) {
    peak = runQuietly(MAP_BUILD, args);
    if (peak < 0) return state.SkipWithError("map-build failed");
    std::ifstream in(stats);
    s = nlohmann::json::parse(in);
  }
  const double total = s["seconds"]["total"].get<double>();
  state.counters["peak_MB"] = peak;
  state.counters["largest_tile_job_MB"] = s["largest_tile_job_peak_rss_bytes"].get<double>() / (1 << 20);  // MiB, as peak_MB
  state.counters["plan_share"] = s["seconds"]["plan"].get<double>() / total;
  state.counters["merge_share"] = s["seconds"]["merge"].get<double>() / total;
  state.counters["tiles"] = s["tiles"].get<double>();
}
BENCHMARK(BM_CityTiled)
    ->Args({1, 7, 2})
    ->Args({2, 7, 2})
    ->Args({2, 9, 8})
    ->ArgNames({"workers", "tile_depth", "groups"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

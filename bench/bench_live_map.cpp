// Maps queried while they grow: the 10 shipped TUM frames inserted at 5 cm into a LiveMap, alone
// and with query threads running, beside the same insertion into the plain map; and the latency
// of each query (take a view, one castRay of up to 4 m, one occupancyAt) while scans go in.
#include "BenchData.h"

#include <rangemap/integration/LiveMap.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

using namespace rangemap;

namespace {

const std::vector<Scan>& frames() { return bench::tumScans(); }

// The writer inserts on one thread: the question is what readers cost it, not how it scales.
VoxelMapOptions voxelOptions() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  o.threads = 1;
  return o;
}

OctreeOptions octreeOptions() {
  OctreeOptions o;
  o.occupancy.resolution = 0.05;
  o.threads = 1;
  return o;
}

template <class Map>
auto optionsOf() {
  if constexpr (std::is_same_v<Map, VoxelMap>) {
    return voxelOptions();
  } else {
    return octreeOptions();
  }
}

template <class Map>
void BM_PlainMapInsert(benchmark::State& state) {
  frames();
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<Map>(optionsOf<Map>());
    state.ResumeTiming();
    for (const Scan& scan : frames()) map->insertScan(scan);
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
}

/// Query threads that run until stopped, each timing its queries.
template <class Map>
class QueryThreads {
 public:
  QueryThreads(const LiveMap<Map>& live, int count) : latencies_us_(std::size_t(count)) {
    for (int r = 0; r < count; ++r) threads_.emplace_back([this, &live, r] { run(live, latencies_us_[std::size_t(r)], r); });
  }
  /// Stops the threads and returns every query's latency in microseconds.
  std::vector<double> stop() {
    done_ = true;
    for (std::thread& t : threads_) t.join();
    std::vector<double> all;
    for (const auto& list : latencies_us_) all.insert(all.end(), list.begin(), list.end());
    return all;
  }

 private:
  void run(const LiveMap<Map>& live, std::vector<double>& latencies, int seed) {
    std::mt19937 random(unsigned(seed) + 1);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const Eigen::Vector3d origin(1.3, 0.6, 1.5);
    while (!done_.load(std::memory_order_relaxed)) {
      const Eigen::Vector3d direction(unit(random), unit(random), unit(random));
      const Eigen::Vector3d point = origin + 2.0 * direction;
      const auto start = std::chrono::steady_clock::now();
      {
        const typename LiveMap<Map>::View view = live.read();
        benchmark::DoNotOptimize(view->castRay(origin, direction, 4.0));
        benchmark::DoNotOptimize(view->occupancyAt(point));
      }
      latencies.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    }
  }

  std::atomic<bool> done_{false};
  std::vector<std::vector<double>> latencies_us_;
  std::vector<std::thread> threads_;
};

double percentile(std::vector<double>& values, double q) {
  if (values.empty()) return 0;
  const auto k = std::size_t(q * double(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}

template <class Map>
void BM_LiveMapInsert(benchmark::State& state) {
  const int readers = int(state.range(0));
  frames();
  std::vector<double> latencies;
  for (auto _ : state) {
    state.PauseTiming();
    auto live = std::make_unique<LiveMap<Map>>(optionsOf<Map>());
    QueryThreads<Map> queries(*live, readers);
    state.ResumeTiming();
    for (const Scan& scan : frames()) live->insertScan(scan);
    state.PauseTiming();
    const std::vector<double> these = queries.stop();
    latencies.insert(latencies.end(), these.begin(), these.end());
    live.reset();
    state.ResumeTiming();
  }
  if (readers > 0) {
    state.counters["query_median_us"] = percentile(latencies, 0.5);
    state.counters["query_p99_us"] = percentile(latencies, 0.99);
    state.counters["queries_per_insertion_run"] = double(latencies.size()) / double(state.iterations());
  }
}

}  // namespace

BENCHMARK(BM_PlainMapInsert<VoxelMap>)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_LiveMapInsert<VoxelMap>)->Arg(0)->Arg(1)->Arg(2)->ArgName("readers")->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_PlainMapInsert<OccupancyOctree>)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_LiveMapInsert<OccupancyOctree>)->Arg(0)->Arg(1)->Arg(2)->ArgName("readers")->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK_MAIN();

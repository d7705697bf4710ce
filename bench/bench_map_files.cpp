// Saving and loading a voxel map of 2.1 million known voxels (the 10 shipped TUM frames at 1 cm):
// OpenVDB's .vdb (lossless: log-odds, hit counts, colour) beside OctoMap's .bt (the maximum-
// likelihood tree only), each written and read by rangemap's own file functions.
#include "BenchData.h"

#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/VdbFile.h>

#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>

using namespace rangemap;

namespace {

const VoxelMap& millionVoxelMap() {
  static const VoxelMap map = [] {
    VoxelMapOptions o;
    o.occupancy.resolution = 0.01;
    VoxelMap m(o);
    for (const Scan& s : bench::tumScans()) m.insertScan(s);
    return m;
  }();
  return map;
}

/// Scratch files in /dev/shm where there is one, so that the disk is not what is measured.
std::string scratch(const std::string& name) {
  const std::string folder = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : std::filesystem::temp_directory_path().string();
  return folder + "/rangemap-bench-" + std::to_string(getpid()) + "-" + name;
}

void counters(benchmark::State& state, const std::string& path) {
  state.counters["known_voxels"] = double(millionVoxelMap().knownVoxelCount());
  state.counters["file_bytes"] = double(std::filesystem::file_size(path));
}

void BM_SaveBt(benchmark::State& state) {
  const VoxelMap& map = millionVoxelMap();
  const std::string path = scratch("map.bt");
  for (auto _ : state) io::writeBt(map, path);
  counters(state, path);
  std::filesystem::remove(path);
}
BENCHMARK(BM_SaveBt)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_SaveVdb(benchmark::State& state) {
  const VoxelMap& map = millionVoxelMap();
  const std::string path = scratch("map.vdb");
  for (auto _ : state) io::writeVdb(map, path);
  counters(state, path);
  std::filesystem::remove(path);
}
BENCHMARK(BM_SaveVdb)->Unit(benchmark::kMillisecond)->Iterations(5);

// .bt into an octree (as OctoMap reads it) and on into a voxel map, which is what continuing a
// voxel map from .bt costs.
void BM_LoadBtIntoVoxelMap(benchmark::State& state) {
  const std::string path = scratch("load.bt");
  io::writeBt(millionVoxelMap(), path);
  for (auto _ : state) benchmark::DoNotOptimize(toVoxelMap(io::readBt(path)).knownVoxelCount());
  counters(state, path);
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadBtIntoVoxelMap)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_LoadBtIntoOctree(benchmark::State& state) {
  const std::string path = scratch("octree.bt");
  io::writeBt(millionVoxelMap(), path);
  for (auto _ : state) benchmark::DoNotOptimize(io::readBt(path).leafCount());
  counters(state, path);
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadBtIntoOctree)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_LoadVdb(benchmark::State& state) {
  const std::string path = scratch("load.vdb");
  io::writeVdb(millionVoxelMap(), path);
  for (auto _ : state) benchmark::DoNotOptimize(io::readVdb(path).knownVoxelCount());
  counters(state, path);
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadVdb)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();

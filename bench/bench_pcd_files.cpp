// .pcd writing: rangemap's writer beside PCL's PCDWriter on the same cloud (a TUM frame's
// points in world coordinates), in process and as fresh processes (the probes), where PCL's
// I/O library loads its ~70 dependent shared libraries first.
#include "BenchData.h"

#include <rangemap/maps/io/PcdFile.h>

#include <benchmark/benchmark.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

using namespace rangemap;

std::string outputPath(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

const MapCloud& frameCloud() {
  static const MapCloud cloud = [] {
    MapCloud c;
    c.points = bench::tumScans().front().points;
    return c;
  }();
  return cloud;
}

void BM_WritePcdBinaryPcl(benchmark::State& state) {
  frameCloud();  // loaded before the timed loop
  const std::string path = outputPath("bench-pcl.pcd");
  // PCL's writer takes its own cloud type: filling one is part of what a caller pays.
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ> copy;
    copy.resize(frameCloud().points.size());
    for (std::size_t i = 0; i < copy.size(); ++i) {
      const Eigen::Vector3f& p = frameCloud().points[i];
      copy[i].x = p.x(), copy[i].y = p.y(), copy[i].z = p.z();
    }
    if (pcl::PCDWriter().writeBinary(path, copy) != 0) return state.SkipWithError("PCL failed");
  }
}
BENCHMARK(BM_WritePcdBinaryPcl)->Unit(benchmark::kMillisecond);

void BM_WritePcdBinaryRangemap(benchmark::State& state) {
  frameCloud();
  const std::string path = outputPath("bench-rangemap.pcd");
  for (auto _ : state) io::writePcd(frameCloud(), path, io::PcdEncoding::binary);
}
BENCHMARK(BM_WritePcdBinaryRangemap)->Unit(benchmark::kMillisecond);

void runProcess(benchmark::State& state, const char* program, const char* output) {
  const std::string cmd = std::string("'") + program + "' '" + outputPath(output) + "' > /dev/null 2>&1";
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) return state.SkipWithError("the probe failed");
  }
}

void BM_ProcessWritingOnePcdPcl(benchmark::State& state) { runProcess(state, WRITE_PCD_BASELINE, "probe-pcl.pcd"); }
BENCHMARK(BM_ProcessWritingOnePcdPcl)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);

void BM_ProcessWritingOnePcdRangemap(benchmark::State& state) { runProcess(state, WRITE_PCD_RANGEMAP, "probe-rangemap.pcd"); }
BENCHMARK(BM_ProcessWritingOnePcdRangemap)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(20);

}  // namespace

BENCHMARK_MAIN();

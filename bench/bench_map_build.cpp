// map-build end to end (wall clock, a fresh process: PNG decoding, projection, insertion and
// the .bt write) on the 60 shared TUM fr1 frames, beside the loop a user would write by hand
// with OpenCV and OctoMap on the same frames and poses.
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

const std::string kTum = std::string(RANGEMAP_SHARED_DATA_DIR) + "/tum_rgbd_fr1_rpy";

std::string outputPath(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

// map-build's default map behind .bt is the VoxelMap (one ray per distinct end voxel, OctoMap's
// discretize=true semantics); --octomap-exact builds OctoMap's own tree (discretize=false).
// Threads: 0 is map-build's default (all, 2 here).
void BM_MapBuildTum60(benchmark::State& state) {
  if (!std::filesystem::is_directory(kTum)) return state.SkipWithError("shared TUM frames not found");
  const bool exact = state.range(0) != 0;
  const std::string cmd = std::string("'") + MAP_BUILD + "' '" + kTum + "' -o '" + outputPath("rangemap-bench.bt") +
                          "' --resolution 0.05 --threads " + std::to_string(state.range(1)) + (exact ? " --octomap-exact" : "") +
                          " > /dev/null 2>&1";
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) return state.SkipWithError("map-build failed");
  }
}
BENCHMARK(BM_MapBuildTum60)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1})->ArgNames({"octomap_exact", "threads"})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The hand-written baseline: cv::imread each depth PNG, back-project with TUM's intrinsics,
// place it with the ground-truth pose (an optical-frame camera pose, as TUM gives it) and call
// OcTree::insertPointCloud (discretize as the argument says, one thread: OctoMap has no other);
// then write the .bt.
void BM_OpenCvOctoMapLoopTum60(benchmark::State& state) {
  if (!std::filesystem::is_directory(kTum)) return state.SkipWithError("shared TUM frames not found");
  const bool discretize = state.range(0) != 0;
  const rangemap::io::TumRgbdFolder folder(kTum);
  const auto trajectory = folder.groundTruth();
  const rangemap::TCamera cam = folder.camera();
  for (auto _ : state) {
    octomap::OcTree tree(0.05);
    for (std::size_t i = 0; i < folder.size(); ++i) {
      const auto pose = trajectory->at(folder.timestamp(i), 0.1);
      if (!pose) continue;
      const cv::Mat raw = cv::imread(folder.folder() + "/" + folder.depthFile(i), cv::IMREAD_ANYDEPTH);
      octomap::Pointcloud cloud;
      for (int r = 0; r < raw.rows; ++r) {
        for (int c = 0; c < raw.cols; ++c) {
          const double d = raw.at<std::uint16_t>(r, c) / 5000.0;
          if (d <= 0) continue;
          const Eigen::Vector3d p = pose->composePoint(Eigen::Vector3d((c - cam.cx) * d / cam.fx, (r - cam.cy) * d / cam.fy, d));
          cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
        }
      }
      const Eigen::Vector3d o = pose->translation();
      tree.insertPointCloud(cloud, octomap::point3d(float(o.x()), float(o.y()), float(o.z())), -1, false, discretize);
    }
    tree.writeBinary(outputPath("octomap-bench.bt"));
  }
}
BENCHMARK(BM_OpenCvOctoMapLoopTum60)->Arg(0)->Arg(1)->ArgName("discretize")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

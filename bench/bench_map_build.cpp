// map-build end to end (wall clock, a fresh process: PNG decoding, projection, insertion and
// the .bt write) on the 60 shared TUM fr1 frames, beside the loop a user would write by hand
// with OpenCV and OctoMap on the same frames and poses; and on the 4 shared KITTI scans, beside
// the same loop over OctoMap with the scans read by rangemap's reader. map-build's peak resident
// memory is a counter (peak_MB, from the kernel's account of the process).
//
// Every repetition starts warm, as hyperfine's --warmup does: map-build is run once untimed
// before its timed run, and each hand-written loop's input files are read once before its own.
// This VM pages out file pages no process maps after about a minute unread (DAMON), so a cold
// start would add the reads of the frames and of map-build's libraries to whichever repetition
// came after a long gap: a constant both thread counts pay, which is not what a row compares.
#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include "QuietProcess.h"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

const std::string kTum = std::string(RANGEMAP_SHARED_DATA_DIR) + "/tum_rgbd_fr1_rpy";

std::string outputPath(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

/// map-build with these arguments as a fresh process; its peak memory in MiB, negative on failure.
double runMapBuild(const std::vector<std::string>& args) { return rangemap::bench::runQuietly(MAP_BUILD, args); }

/// Times map-build with these arguments, each timed run after an untimed one; its peak memory
/// as the counter peak_MB.
void timeWarmMapBuild(benchmark::State& state, const std::vector<std::string>& args) {
  if (runMapBuild(args) < 0) return state.SkipWithError("map-build failed");
  double peak_mb = 0;
  for (auto _ : state) {
    peak_mb = runMapBuild(args);
    if (peak_mb < 0) return state.SkipWithError("map-build failed");
  }
  state.counters["peak_MB"] = peak_mb;
}

/// Reads every file under `folder` once, so that the timed loop after it finds them in the page
/// cache as map-build's timed run finds its inputs after its untimed one.
void readFilesOnce(const std::string& folder) {
  std::vector<char> buffer(1 << 20);
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream file(entry.path(), std::ios::binary);
    while (file.read(buffer.data(), std::streamsize(buffer.size()))) {
    }
  }
}

// map-build's default map behind .bt is the VoxelMap (one ray per distinct end voxel, OctoMap's
// discretize=true semantics); --octomap-exact builds OctoMap's own tree (discretize=false).
// Threads: 0 is map-build's default (all, 2 here).
void BM_MapBuildTum60(benchmark::State& state) {
  if (!std::filesystem::is_directory(kTum)) return state.SkipWithError("shared TUM frames not found");
  std::vector<std::string> args{kTum, "-o", outputPath("rangemap-bench.bt"), "--resolution", state.range(2) ? "0.02" : "0.05",
                                "--threads", std::to_string(state.range(1))};
  if (state.range(0) != 0) args.emplace_back("--octomap-exact");
  timeWarmMapBuild(state, args);
}
// At 5 cm beside the loop below; at 2 cm (fine:1) on its own, for the time and memory it takes.
BENCHMARK(BM_MapBuildTum60)->Args({0, 0, 0})->Args({0, 1, 0})->Args({1, 0, 0})->Args({1, 1, 0})->Args({0, 0, 1})->Args({0, 1, 1})
    ->ArgNames({"octomap_exact", "threads", "fine"})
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
  readFilesOnce(kTum);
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

const std::string kKitti = std::string(RANGEMAP_SHARED_DATA_DIR) + "/kitti_odometry_00_excerpt";

// The 4 KITTI scans with their ground-truth LiDAR poses into map-build's default VoxelMap
// (discretize=true) and a .bt; resolution in mm as the argument.
void BM_MapBuildKitti(benchmark::State& state) {
  if (!std::filesystem::is_directory(kKitti)) return state.SkipWithError("shared KITTI scans not found");
  const std::string resolution = std::to_string(double(state.range(0)) / 1000.0);
  const std::string scans = kKitti + "/sequences/00", poses = kKitti + "/poses/00.txt";
  const std::vector<std::string> args{scans,          "--poses",  poses,         "-o", outputPath("rangemap-kitti.bt"),
                                      "--resolution", resolution, "--max-range", "50"};
  timeWarmMapBuild(state, args);
}
BENCHMARK(BM_MapBuildKitti)->Arg(100)->Arg(50)->ArgName("resolution_mm")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The hand-written baseline at 0.1 m: each scan read (rangemap's KITTI reader), placed at its
// pose and handed to OcTree::insertPointCloud (discretize=true, max range 50 m, one thread);
// then the .bt written.
void BM_OctoMapLoopKitti(benchmark::State& state) {
  if (!std::filesystem::is_directory(kKitti)) return state.SkipWithError("shared KITTI scans not found");
  const rangemap::io::KittiSequence sequence(kKitti + "/sequences/00");
  const rangemap::io::Trajectory poses = sequence.lidarPoses(kKitti + "/poses/00.txt");
  readFilesOnce(kKitti);
  for (auto _ : state) {
    octomap::OcTree tree(0.1);
    for (std::size_t i = 0; i < sequence.size(); ++i) {
      const auto obs = sequence.load(i);
      const auto pose = poses.at(sequence.timestamp(i), 0.01);
      if (!pose) return state.SkipWithError("a scan without a pose");
      octomap::Pointcloud cloud;
      cloud.reserve(obs->points3D_x.size());
      for (std::size_t k = 0; k < obs->points3D_x.size(); ++k) {
        const Eigen::Vector3d p = pose->composePoint(Eigen::Vector3d(obs->points3D_x[k], obs->points3D_y[k], obs->points3D_z[k]));
        cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
      }
      const Eigen::Vector3d o = pose->translation();
      tree.insertPointCloud(cloud, octomap::point3d(float(o.x()), float(o.y()), float(o.z())), 50.0, false, true);
    }
    tree.writeBinary(outputPath("octomap-kitti.bt"));
  }
}
BENCHMARK(BM_OctoMapLoopKitti)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

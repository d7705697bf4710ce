#pragma once

// What several benchmarks share beyond the fixtures of tests/support: the frames built once, and
// OctoMap's own insertion as the baseline.
#include <OctoMapClouds.h>
#include <TumFrames.h>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <memory>
#include <vector>

namespace rangemap::bench {

/// The 10 shipped TUM frames as scans (every pixel, 0.05 rad more turn per frame), built once.
inline const std::vector<Scan>& tumScans() {
  static const std::vector<Scan> scans = test::tumScans();
  return scans;
}

/// The OctoMap baseline: insertPointCloud (lazy_eval = false) of the shipped frames, in turn,
/// each into a fresh tree, timing the insertion only.
inline void runOctoMapOnTumFrames(benchmark::State& state, double resolution, bool discretize) {
  const std::vector<Scan>& frames = tumScans();
  std::vector<octomap::Pointcloud> clouds;
  for (const Scan& s : frames) clouds.push_back(test::toOctomapCloud(s));
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto tree = std::make_unique<octomap::OcTree>(resolution);
    const Scan& s = frames[i % frames.size()];
    state.ResumeTiming();
    tree->insertPointCloud(clouds[i % clouds.size()], test::octomapOrigin(s), -1, false, discretize);
    benchmark::DoNotOptimize(tree.get());
    state.PauseTiming();
    tree.reset();
    ++i;
    state.ResumeTiming();
  }
}

/// The baseline of renderDepth: one castRay per pixel (undistorted camera), the hit voxel's
/// centre depth, 0 where nothing is hit.
template <class Map>
void depthByCastRay(const Map& map, const TCamera& cam, const Pose3D& pose, Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>& depth) {
  depth.resize(cam.nrows, cam.ncols);
  for (int r = 0; r < int(cam.nrows); ++r) {
    for (int c = 0; c < int(cam.ncols); ++c) {
      const Eigen::Vector3d ray(1.0, -(c - cam.cx) / cam.fx, -(r - cam.cy) / cam.fy);
      const auto hit = map.castRay(pose.translation(), pose.rotation() * ray, -1);
      depth(r, c) = hit ? float(pose.inverseComposePoint(*hit).x()) : 0.0f;
    }
  }
}

}  // namespace rangemap::bench

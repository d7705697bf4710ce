#pragma once

#include <rangemap/maps/Scan.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>
#include <octomap/Pointcloud.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace rangemap::bench {

/// The first shipped TUM fr1 depth frame (640×480, ~90 % valid) as an observation with TUM's
/// default depth intrinsics: the real input every projection benchmark uses.
inline Observation3DRangeScan tumDepthObservation() {
  const std::string path =
      std::string(RANGEMAP_DATA_DIR) + "/tum_rgbd_fr1_rpy_10/depth/1305031229.528784.png";
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH);
  if (raw.empty()) throw std::runtime_error("cannot read " + path);
  Observation3DRangeScan obs;
  obs.cameraParams.fx = obs.cameraParams.fy = 525.0;
  obs.cameraParams.cx = 319.5;
  obs.cameraParams.cy = 239.5;
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(raw.rows, raw.cols);
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) obs.rangeImage(r, c) = raw.at<std::uint16_t>(r, c) / 5000.0f;
  }
  return obs;
}

/// The shipped TUM frames' depth file names, in time order.
inline std::vector<std::string> tumDepthFrames() {
  return {"1305031229.528784", "1305031229.564442", "1305031229.596617", "1305031229.628790",
          "1305031229.664358", "1305031229.696843", "1305031229.729077", "1305031229.764869",
          "1305031229.796923", "1305031229.825630"};
}

/// A shipped TUM frame as world-frame end points (TUM's formula, a fixed camera pose turned a
/// little per frame) and its origin: the same input for rangemap and OctoMap.
inline Scan tumScan(int frame) {
  const std::string path = std::string(RANGEMAP_DATA_DIR) + "/tum_rgbd_fr1_rpy_10/depth/" +
                           tumDepthFrames()[static_cast<std::size_t>(frame) % 10] + ".png";
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH);
  if (raw.empty()) throw std::runtime_error("cannot read " + path);
  Scan scan;
  scan.origin = Eigen::Vector3f(1.3f, 0.6f, 1.5f);
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(0.05f * float(frame), Eigen::Vector3f(0.2f, 1.0f, 0.1f).normalized()).toRotationMatrix();
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) {
      const float d = raw.at<std::uint16_t>(r, c) / 5000.0f;
      if (d <= 0) continue;
      scan.points.push_back(scan.origin + R * Eigen::Vector3f((c - 319.5f) * d / 525.0f, (r - 239.5f) * d / 525.0f, d));
    }
  }
  return scan;
}

/// The 10 shipped frames as scans, built once.
inline const std::vector<Scan>& tumScans() {
  static const std::vector<Scan> scans = [] {
    std::vector<Scan> s;
    for (int f = 0; f < 10; ++f) s.push_back(tumScan(f));
    return s;
  }();
  return scans;
}

/// A synthetic 640×480 depth frame from the middle of a 10 m × 8 m × 3 m room, as world points:
/// rays of 2–5 m, about 100 voxels each at 5 cm.
inline Scan roomScan() {
  Scan scan;
  scan.origin = Eigen::Vector3f(0.3f, -0.2f, 1.4f);
  const float fx = 320.0f, cx = 319.5f, cy = 239.5f;
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) {
      // Camera looking along +X: ray (1, (cx − c)/fx, (cy − r)/fx) in the world.
      const Eigen::Vector3f d = Eigen::Vector3f(1.0f, (cx - float(c)) / fx, (cy - float(r)) / fx).normalized();
      float t = 1e9f;
      const float lo[3] = {-5.0f, -4.0f, 0.0f}, hi[3] = {5.0f, 4.0f, 3.0f};
      for (int k = 0; k < 3; ++k) {
        if (d[k] > 1e-6f) t = std::min(t, (hi[k] - scan.origin[k]) / d[k]);
        if (d[k] < -1e-6f) t = std::min(t, (lo[k] - scan.origin[k]) / d[k]);
      }
      scan.points.push_back(scan.origin + t * d);
    }
  }
  return scan;
}

/// A KITTI Velodyne scan from the shared data beside the checkout, in the LiDAR frame; empty
/// when the data is not there.
inline Scan kittiScan() {
  Scan scan;
  const std::string path =
      std::string(RANGEMAP_DATA_DIR) + "/../../shared/data/kitti_odometry_00_excerpt/sequences/00/velodyne/000094.bin";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return scan;
  float v[4];
  while (std::fread(v, sizeof(float), 4, f) == 4) scan.points.emplace_back(v[0], v[1], v[2]);
  std::fclose(f);
  return scan;
}

inline octomap::Pointcloud toOctomapCloud(const Scan& scan) {
  octomap::Pointcloud cloud;
  cloud.reserve(scan.points.size());
  for (const auto& p : scan.points) cloud.push_back(p.x(), p.y(), p.z());
  return cloud;
}

/// The OctoMap baseline: insertPointCloud (lazy_eval = false) of the shipped frames, in turn,
/// each into a fresh tree, timing the insertion only.
inline void runOctoMapOnTumFrames(benchmark::State& state, double resolution, bool discretize) {
  const std::vector<Scan>& frames = tumScans();
  std::vector<octomap::Pointcloud> clouds;
  for (const Scan& s : frames) clouds.push_back(toOctomapCloud(s));
  std::size_t i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto tree = std::make_unique<octomap::OcTree>(resolution);
    const Scan& s = frames[i % frames.size()];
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

}  // namespace rangemap::bench

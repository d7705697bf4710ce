#pragma once

// The ten TUM fr1/rpy depth frames the project ships (data/tum_rgbd_fr1_rpy_10), as images,
// observations and map-frame scans: the real input of tests and benchmarks alike.
#include <DataPaths.h>
#include <rangemap/core/Pose3D.h>
#include <rangemap/maps/Scan.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rangemap::test {

/// TUM's ROS default depth intrinsics (fr1's depth is registered to the colour camera) and the
/// scale of its 16-bit depth PNGs (5000 per metre).
inline constexpr double kTumFocal = 525.0, kTumCx = 319.5, kTumCy = 239.5;
inline constexpr float kTumDepthPerMetre = 5000.0f;

/// The shipped frames' depth time stamps, in time order.
inline const std::vector<std::string>& tumDepthFrameNames() {
  static const std::vector<std::string> names{
      "1305031229.528784", "1305031229.564442", "1305031229.596617", "1305031229.628790", "1305031229.664358",
      "1305031229.696843", "1305031229.729077", "1305031229.764869", "1305031229.796923", "1305031229.825630"};
  return names;
}

inline std::filesystem::path tumDepthPath(int frame) {
  const auto& names = tumDepthFrameNames();
  return projectData("tum_rgbd_fr1_rpy_10/depth/" + names[static_cast<std::size_t>(frame) % names.size()] + ".png");
}

/// The 16-bit depth image of shipped frame `frame` (modulo 10). Throws when it cannot be read.
inline cv::Mat tumDepthImage(int frame) {
  const auto path = tumDepthPath(frame);
  cv::Mat raw = cv::imread(path.string(), cv::IMREAD_ANYDEPTH);
  if (raw.empty() || raw.type() != CV_16UC1) throw std::runtime_error("cannot read a 16-bit depth image from " + path.string());
  return raw;
}

inline TCamera tumDepthCamera() {
  TCamera cam;
  cam.ncols = 640;
  cam.nrows = 480;
  cam.fx = cam.fy = kTumFocal;
  cam.cx = kTumCx;
  cam.cy = kTumCy;
  return cam;
}

/// Shipped frame `frame` as an observation: range image in metres (depth, range_is_depth),
/// TUM's intrinsics, no points projected yet.
inline Observation3DRangeScan tumDepthObservation(int frame = 0) {
  const cv::Mat raw = tumDepthImage(frame);
  Observation3DRangeScan obs;
  obs.cameraParams = tumDepthCamera();
  obs.hasRangeImage = true;
  obs.rangeUnits = 1.0f / kTumDepthPerMetre;  // the PNG's unit: rawlogs keep every value
  obs.rangeImage_setSize(raw.rows, raw.cols);
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) obs.rangeImage(r, c) = raw.at<std::uint16_t>(r, c) / kTumDepthPerMetre;
  }
  return obs;
}

/// How shipped frames become scans: every `stride`-th pixel, seen from a fixed made-up camera
/// pose turned by `turn_per_frame_rad` more each frame (real depth structure without the
/// trajectory, so that tests and benchmarks need no pose file).
struct TumScanSet {
  int frames = 10;
  int stride = 1;
  float turn_per_frame_rad = 0.05f;
};

/// Shipped frame `frame` as map-frame end points from the camera pose of that frame, computed
/// with TUM's own formula p = R·K⁻¹·[u v 1]ᵀ·d.
inline Scan tumScan(int frame, const TumScanSet& set = {}) {
  const cv::Mat raw = tumDepthImage(frame);
  Scan scan;
  scan.origin = Eigen::Vector3f(1.3f, 0.6f, 1.5f);
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(set.turn_per_frame_rad * float(frame), Eigen::Vector3f(0.2f, 1.0f, 0.1f).normalized())
          .toRotationMatrix();
  const float f = static_cast<float>(kTumFocal), cx = static_cast<float>(kTumCx), cy = static_cast<float>(kTumCy);
  for (int r = 0; r < raw.rows; r += set.stride) {
    for (int c = 0; c < raw.cols; c += set.stride) {
      const float d = raw.at<std::uint16_t>(r, c) / kTumDepthPerMetre;
      if (d <= 0) continue;
      scan.points.push_back(scan.origin + R * Eigen::Vector3f((c - cx) * d / f, (r - cy) * d / f, d));
    }
  }
  return scan;
}

/// The sensor frame (+X forward, as observations have it) of tumScan(frame)'s made-up camera:
/// the optical frame at the scan origin, turned as tumScan turns it.
inline Pose3D tumScanSensorPose(int frame, const TumScanSet& set = {}) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(double(set.turn_per_frame_rad * float(frame)), Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  return Pose3D(Eigen::Vector3d(1.3, 0.6, 1.5), R) + opticalFrameInSensorFrame().inverse();
}

/// The first set.frames shipped frames as scans (at most 10).
inline std::vector<Scan> tumScans(const TumScanSet& set = {}) {
  std::vector<Scan> scans;
  for (int frame = 0; frame < set.frames && frame < 10; ++frame) scans.push_back(tumScan(frame, set));
  return scans;
}

}  // namespace rangemap::test

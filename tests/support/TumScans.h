#pragma once

#include <TestData.h>
#include <rangemap/maps/Scan.h>

#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace rangemap::test {

/// The first shipped TUM fr1 depth frames (every `stride`-th pixel) as map-frame scans, each
/// from a fixed made-up camera pose: real depth structure without the trajectory.
inline std::vector<Scan> tumScans(int frames, int stride) {
  const char* names[] = {"1305031229.528784", "1305031229.564442", "1305031229.596617"};
  std::vector<Scan> scans;
  for (int f = 0; f < frames && f < 3; ++f) {
    const cv::Mat raw = cv::imread(projectData(std::string("tum_rgbd_fr1_rpy_10/depth/") + names[f] + ".png").string(),
                                   cv::IMREAD_ANYDEPTH);
    Scan scan;
    const Eigen::AngleAxisf R(0.1f * float(f), Eigen::Vector3f(0.2f, 1.0f, 0.1f).normalized());
    scan.origin = Eigen::Vector3f(1.3f, 0.6f, 1.5f);
    for (int r = 0; r < raw.rows; r += stride) {
      for (int c = 0; c < raw.cols; c += stride) {
        const float d = raw.at<std::uint16_t>(r, c) / 5000.0f;
        if (d <= 0) continue;
        const Eigen::Vector3f optical((c - 319.5f) * d / 525.0f, (r - 239.5f) * d / 525.0f, d);
        scan.points.push_back(scan.origin + R * optical);
      }
    }
    scans.push_back(std::move(scan));
  }
  return scans;
}

}  // namespace rangemap::test

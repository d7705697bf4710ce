#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>

#include <opencv2/imgcodecs.hpp>

#include <stdexcept>
#include <string>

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

}  // namespace rangemap::bench

#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>

#include <optional>

namespace rangemap {

/// Colours of sensor-frame points from an observation's intensity image: the same pixel when
/// the depth and intensity cameras coincide, otherwise the point moved into the intensity
/// camera's optical frame (relativePoseIntensityWRTDepth⁻¹) and projected with
/// cameraParamsIntensity, rounded to the nearest pixel (no distortion, as MRPT). Grey, 16-bit
/// grey, BGR and BGRA images are understood. Holds references: the observation must outlive it.
class IntensityColourSampler {
 public:
  /// Throws std::logic_error without an intensity image, std::invalid_argument when the cameras
  /// do not coincide and cameraParamsIntensity is not set, or for an unsupported pixel type.
  explicit IntensityColourSampler(const Observation3DRangeScan& obs);

  /// The colour of point p measured at pixel (row, col) (the pixel is used only when the cameras
  /// coincide; pass -1 when unknown); nothing when it falls outside the image.
  std::optional<RGB8> operator()(const Eigen::Vector3f& p, int row, int col) const;

 private:
  const cv::Mat& image_;
  const TCamera& camera_;
  bool same_pixel_;
  Pose3D depth_in_intensity_;
};

}  // namespace rangemap

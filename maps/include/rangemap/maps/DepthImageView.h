#pragma once

#include <rangemap/core/Pose3D.h>

#include <cstddef>

namespace rangemap {

/// An organised depth image as projective insertion reads it, in core types only, so that maps
/// need no camera or image library: row-major float metres (a value ≤ 0, NaN or ±inf is no
/// return), the pinhole intrinsics of an undistorted camera (pixels; (0, 0) is the centre of the
/// top-left pixel) and the sensor frame (+X forward, +Y left, +Z up) in the map frame.
/// A view: the pixels belong to the caller and must outlive the insertion.
struct DepthImageView {
  const float* depth_m = nullptr;
  int rows = 0;
  int cols = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  /// True: values are depths along +X (Kinect-like); false: ranges along each pixel's ray.
  bool range_is_depth = true;
  Pose3D T_map_sensor;
  /// The range σ of the range_uncertainty sensor model (metres); 0 without one.
  float sigma_m = 0.0f;

  float at(int row, int col) const { return depth_m[std::size_t(row) * std::size_t(cols) + std::size_t(col)]; }
  std::size_t size() const { return std::size_t(rows) * std::size_t(cols); }
};

}  // namespace rangemap

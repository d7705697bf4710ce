#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace rangemap {

/// Lens distortion models, with MRPT 2.4+'s numbering (serialized as a uint8).
enum class DistortionModel : std::uint8_t { none = 0, plumb_bob = 1, kannala_brandt = 2 };

/// Pinhole camera intrinsics and lens distortion: mrpt::img::TCamera.
/// Pixel (c, r) = column, row; the principal point (cx, cy) is in pixels, with (0,0) the centre of
/// the top-left pixel. `dist` holds k1, k2, p1, p2, k3, k4, k5, k6 (OpenCV's rational order).
/// Defaults are MRPT 2.x's: 640×480 with all-zero intrinsics, i.e. "not set"; check isValid()
/// before projecting.
struct TCamera {
  std::uint32_t ncols = 640;
  std::uint32_t nrows = 480;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 8> dist{};
  DistortionModel distortion = DistortionModel::none;
  /// Informational only (MRPT also reuses it for the calibration camera offset).
  double focalLengthMeters = 0;
  std::string cameraName = "camera1";

  double k1() const { return dist[0]; }
  double k2() const { return dist[1]; }
  double p1() const { return dist[2]; }
  double p2() const { return dist[3]; }
  double k3() const { return dist[4]; }

  /// fx, fy non-zero (a negative one flips that image axis) and fx, fy, cx, cy, dist all finite.
  bool isValid() const;
  /// True when the model is plumb_bob and some coefficient is non-zero.
  bool hasDistortion() const;
  /// The 3×3 matrix K = [fx 0 cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d intrinsicMatrix() const;
  /// Sets fx, fy, cx, cy from K (the skew entry is ignored, as MRPT does).
  void setIntrinsicMatrix(const Eigen::Matrix3d& K);

  friend bool operator==(const TCamera&, const TCamera&) = default;
};

/// Maps a distorted normalised image point (xd, yd) to the undistorted normalised point using
/// the plumb-bob (Brown–Conrady / OpenCV rational) model: five fixed-point iterations, the same
/// scheme as MRPT's unprojection and OpenCV's undistortPoints with default criteria.
Eigen::Vector2d undistortPlumbBob(const TCamera& cam, double xd, double yd);

}  // namespace rangemap

#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/core/Timestamp.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

namespace rangemap {

/// A planar laser scan: N ranges over a fan of `aperture` radians in the sensor's XY plane.
/// Modelled on MRPT's CObservation2DRangeScan, with its field names and semantics
/// (mrpt-reference-2 §10).
///
/// Ray i points at θ_i = −aperture/2 + i·aperture/(N−1) when rightToLeft (the first ray to the
/// right, angles growing counter-clockwise), and at +aperture/2 − i·aperture/(N−1) otherwise.
/// A ray's validity comes from `validRange` only, as in MRPT: a driver marks out-of-range
/// returns invalid, and the projection never compares a range with maxRange. A valid ray whose
/// range is not a finite positive number is still invalid here (MRPT would project it).
///
/// Frames as for Observation3DRangeScan: the sensor frame has +X forward, +Y left, +Z up;
/// a point reaches a map as robotPose ⊕ sensorPose ⊕ p.
class Observation2DRangeScan {
 public:
  float aperture = std::numbers::pi_v<float>;  ///< the fan's full angle, radians
  bool rightToLeft = true;
  float maxRange = 80.0f;  ///< metres
  Pose3D sensorPose;       ///< on the robot, at the start of the sweep
  std::vector<float> scan;               ///< ranges, metres
  std::vector<std::uint8_t> validRange;  ///< one per ray; 0 = no return
  std::vector<std::int32_t> intensity;   ///< empty, or one raw device value per ray
  float stdError = 0.01f;         ///< 1-σ range noise, metres
  float beamAperture = 0.0043633f;  ///< angular width of one beam (0.25°), radians
  double deltaPitch = 0.0;        ///< pitch change over the sweep (metadata, as in MRPT)
  TTimeStamp timestamp = 0;
  std::string sensorLabel;

  std::size_t getScanSize() const { return scan.size(); }
  /// Resizes ranges and validity together (and the intensities, when there are any).
  void resizeScan(std::size_t n);
  bool hasIntensity() const { return !intensity.empty(); }
  /// Whether ray i has a return: flagged valid, with a finite range > 0.
  bool isValidRay(std::size_t i) const;

  /// θ_i in radians (MRPT's getScanAngle).
  double getScanAngle(std::size_t i) const;

  /// The scan as a 3D range scan of sensor-frame points, one per ray in ray order, with every
  /// other field carried over (intensity to points3D_intensity). Ray i ends at
  /// (r cos θ_i, r sin θ_i, 0), computed as MRPT's look-up table does (θ accumulated in double,
  /// cos and sin rounded to float, the product in float). An invalid ray becomes the point
  /// (0,0,0), which every insertion path counts as invalid, so the maps see the points MRPT's
  /// points maps would (with minDistBetweenLaserPoints = 0).
  Observation3DRangeScan toRangeScan3D() const;
};

}  // namespace rangemap

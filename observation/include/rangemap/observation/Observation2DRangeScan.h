#pragma once

#include <rangemap/core/Pose3D.h>
#include <rangemap/core/Timestamp.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace rangemap {

/// What becomes of a planar scan's rays without a return. By default they are dropped, as MRPT's
/// points maps and its COctoMap drop them. As free space they follow MRPT's COccupancyGridMap2D
/// (`considerInvalidRangesAsFreeSpace`): such a ray is free up to half the range of the last
/// valid ray before it in ray order (no return often means glass or a dark surface, not open
/// space), never beyond `max_distance`, and up to `max_distance` before the first valid ray.
struct NoReturnRays {
  bool as_free_space = false;
  /// MRPT's maxDistanceInsertion, metres; ≤ 0: the scan's maxRange. Give the map's max range to
  /// get MRPT's grid.
  float max_distance = 0.0f;
};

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
  /// points maps would (with minDistBetweenLaserPoints = 0). With `no_return.as_free_space`,
  /// each invalid ray also gets a free ray end (Observation3DRangeScan::freeRayEnds) along θ_i.
  Observation3DRangeScan toRangeScan3D(const NoReturnRays& no_return = {}) const;

  /// The length of free space each invalid ray stands for under `no_return` (0 for valid rays and
  /// when no_return is off), in ray order.
  std::vector<float> freeRayLengths(const NoReturnRays& no_return) const;
};

/// Options of convertTo2DScan, as MRPT's T3DPointsTo2DScanParams.
struct Points3DTo2DScanOptions {
  /// The scan's label; empty: the observation's (MRPT 2.5.8 always takes the observation's).
  std::string sensorLabel;
  /// Upper and lower half-angles of the vertical field of view kept, radians (MRPT: 5°). Only
  /// without use_origin_sensor_pose.
  double angle_sup = 5.0 * std::numbers::pi / 180.0, angle_inf = 5.0 * std::numbers::pi / 180.0;
  /// Only with use_origin_sensor_pose: the points kept have robot-frame z in [z_min, z_max].
  double z_min = -std::numeric_limits<double>::max(), z_max = std::numeric_limits<double>::max();
  /// Rays of the virtual scan per image column: > 1, or > 0 with use_origin_sensor_pose (MRPT: 1.2).
  double oversampling_ratio = 1.2;
  /// false: the scan sits at the observation's sensor pose, a ray per column direction. true:
  /// the image's points, in the robot frame, are seen again from the robot's origin (the scan's
  /// sensor pose is the identity), as MRPT's use_origin_sensor_pose does.
  bool use_origin_sensor_pose = false;
};

/// A virtual planar laser scan from a depth image, as 2D SLAM on RGB-D robots uses it (MRPT's
/// CObservation3DRangeScan::convertTo2DScan). Rays are evenly spread over the camera's
/// horizontal field of view; rays with nothing are invalid at 2·maxRange.
///  - By default (left to right), each ray takes the nearest depth along its image column within
///    the vertical field of view, as a range in the sensor's XY plane, and the scan keeps the
///    observation's sensor pose.
///  - With use_origin_sensor_pose (right to left), every projected point within [z_min, z_max]
///    in the robot frame goes to the ray of its bearing from the robot's origin, whose range is
///    the nearest such point's distance in the XY plane; the scan's sensor pose is the identity.
/// The timestamp is kept. `masks` filter the pixels as for projection (only its range masks are
/// used). Tested ray for ray against MRPT 2.5.8. Throws std::logic_error without a range image,
/// std::invalid_argument for an oversampling ratio out of range.
Observation2DRangeScan convertTo2DScan(const Observation3DRangeScan& obs, const Points3DTo2DScanOptions& options = {},
                                       const ProjectionOptions& masks = {});

}  // namespace rangemap

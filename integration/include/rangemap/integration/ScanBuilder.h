#pragma once

#include <rangemap/integration/MetricMap.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <Eigen/Core>

#include <vector>

namespace rangemap {

/// Where the per-point range σ of the uncertainty-aware sensor model comes from.
struct RangeNoiseModel {
  enum class Source {
    std_error,        ///< the observation's stdError, the same for every point
    depth_quadratic,  ///< σ(z) = a + b·z², z the point's depth along the optical axis (+X)
  };
  Source source = Source::std_error;
  double a = 0.0;
  double b = 0.0;
};

/// Throws std::invalid_argument unless the model gives every point a σ that is a finite number
/// >= 0: the observation's stdError (metadata that only the range sensor model reads, so files
/// may hold any value there) or a and b.
void checkRangeNoise(const RangeNoiseModel& noise, float std_error);

/// Counts of what happened to an observation's points on their way into a scan.
struct ScanBuildStats {
  std::size_t points = 0;   ///< valid points put into the scan
  std::size_t invalid = 0;  ///< dropped: points at (0,0,0), NaN or inf, or pixels ≤ 0, NaN or inf
  bool projected = false;   ///< the range image was projected because there were no points
  std::size_t free_rays = 0;  ///< free ray ends put into the scan (Observation3DRangeScan::freeRayEnds)

  ScanBuildStats& operator+=(const ScanBuildStats& o) {
    points += o.points;
    invalid += o.invalid;
    free_rays += o.free_rays;
    projected = projected || o.projected;
    return *this;
  }
};

/// Turns an observation into a map-frame Scan: T = mapOrigin⁻¹ ⊕ robotPose ⊕ sensorPose (in
/// double precision), origin = T's translation, each valid point p → T·p. Without points3D but
/// with a range image, the image is projected on the fly (MRPT would insert nothing); an
/// externally stored observation is loaded first. Colours come from the intensity image when
/// asked for and available, σ from `noise` when asked for. With `exact_points` (and neither
/// colours nor σ) every point is computed in double precision and rounded to float once. The
/// observation's free ray ends go through T into Scan::free_ends (non-finite ones are dropped
/// and counted invalid).
/// Throws std::invalid_argument if the observation has neither points nor a range image.
ScanBuildStats buildScan(const Observation3DRangeScan& obs, const Pose3D& robotPose,
                         const Eigen::Vector3d& mapOrigin, const ScanFields& fields,
                         const RangeNoiseModel& noise, Scan& out);

/// End points already in the world frame and the sensor origin they were seen from, for inputs
/// that compute them with their own arithmetic (OctoMap's scan graphs, transformed in float as
/// graph2tree transforms them): the map then sees these floats, not a re-rounding of them.
struct WorldPoints {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> points;
};

/// A map-frame Scan of world points: each p − mapOrigin in double, rounded to float once (p
/// itself for a map at the world's origin); non-finite points dropped and counted invalid; σ 0
/// when the map wants σ (nothing is known of the sensor), no colours.
ScanBuildStats buildScan(const WorldPoints& world, const Eigen::Vector3d& mapOrigin, const ScanFields& fields, Scan& out);

}  // namespace rangemap

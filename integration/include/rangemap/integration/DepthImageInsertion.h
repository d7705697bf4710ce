#pragma once

#include <rangemap/integration/MetricMap.h>
#include <rangemap/integration/ScanBuilder.h>
#include <rangemap/maps/DepthImageView.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <concepts>
#include <utility>

namespace rangemap {

/// A map that can also take an organised depth image whole (projective insertion) and says
/// whether it wants to: VoxelMap with `insertion = projective`.
template <class M>
concept DepthImageMap = MetricMap<M> && requires(M& map, const DepthImageView& image, InsertStats* stats) {
  { map.insertDepthImage(image, stats) } -> std::convertible_to<bool>;
  { std::as_const(map).wantsDepthImages() } -> std::convertible_to<bool>;
};

/// The observation's range image as a depth view in the map frame: T_map_sensor =
/// mapOrigin⁻¹ ⊕ robotPose ⊕ sensorPose, σ the observation's stdError. Loads an externally stored
/// observation first. Throws std::invalid_argument (saying why) unless the observation has a
/// range image and an undistorted camera that can project it, and, when the map uses σ
/// (`sigma_needed`), σ is one value for the frame (the std_error noise source).
DepthImageView depthImageViewOf(const Observation3DRangeScan& obs, const Pose3D& robotPose, const Eigen::Vector3d& mapOrigin,
                                const RangeNoiseModel& noise, bool sigma_needed);

/// What a projective insertion did, in the scan builder's terms: the valid depths are the
/// points, the other pixels invalid.
ScanBuildStats depthImageStats(const DepthImageView& image, const InsertStats& inserted);

/// Inserts the observation through the map's projective insertion when the map wants depth
/// images; false (nothing done) otherwise.
template <class Map>
bool insertDepthImageIfWanted(Map& map, const Observation3DRangeScan& obs, const Pose3D& robotPose,
                              const RangeNoiseModel& noise, ScanBuildStats& built, InsertStats& inserted, bool& changed) {
  if constexpr (DepthImageMap<Map>) {
    if (!map.wantsDepthImages()) return false;
    const DepthImageView image = depthImageViewOf(obs, robotPose, map.mapOrigin(), noise, scanFieldsOf(map).sigmas);
    changed = map.insertDepthImage(image, &inserted);
    built = depthImageStats(image, inserted);
    return true;
  } else {
    return false;
  }
}

}  // namespace rangemap

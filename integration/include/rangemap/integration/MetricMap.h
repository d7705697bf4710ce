#pragma once

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/Scan.h>

#include <concepts>
#include <optional>
#include <utility>

#include <Eigen/Core>

namespace rangemap {

/// What a map provides to take observations: it inserts a sensor-agnostic Scan (origin and end
/// points in the map frame) and says where its frame sits in the world.
template <class M>
concept MetricMap = requires(M& map, const Scan& scan, InsertStats* stats) {
  { map.insertScan(scan, stats) } -> std::convertible_to<bool>;
  { std::as_const(map).mapOrigin() } -> std::convertible_to<Eigen::Vector3d>;
};

template <class M>
ScanFields scanFieldsOf(const M& map) {
  if constexpr (requires { { map.scanFields() } -> std::convertible_to<ScanFields>; }) {
    return map.scanFields();
  } else {
    return {};
  }
}

/// The grid on which the map would take a scan's distinct ray ends found by its builder
/// (Scan::end_voxels), if it takes them.
template <class M>
std::optional<EndVoxelGrid> endVoxelGridOf(const M& map) {
  if constexpr (requires { { map.endVoxelGrid() } -> std::convertible_to<std::optional<EndVoxelGrid>>; }) {
    return map.endVoxelGrid();
  } else {
    return std::nullopt;
  }
}

}  // namespace rangemap

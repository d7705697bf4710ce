#pragma once

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/Scan.h>

#include <concepts>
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

}  // namespace rangemap

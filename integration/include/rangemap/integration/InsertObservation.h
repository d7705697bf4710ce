#pragma once

#include <rangemap/integration/DepthImageInsertion.h>
#include <rangemap/integration/MetricMap.h>
#include <rangemap/integration/ScanBuilder.h>
#include <rangemap/observation/Observation2DRangeScan.h>
#include <rangemap/observation/Observation3DRangeScan.h>

namespace rangemap {

/// Options of one insertion beyond the map's own.
struct InsertObservationOptions {
  RangeNoiseModel noise;
};

/// What insertObservationInto did with one observation.
struct ObservationInsertStats {
  ScanBuildStats scan;
  InsertStats map;
};

/// Inserts an observation into a map: a point reaches the map as robotPose ⊕ sensorPose ⊕ p
/// (for every map type; MRPT's COctoMap skips sensorPose for the points). robotPose null means
/// the identity. Invalid points are counted, never inserted. A map that wants depth images
/// (DepthImageMap, e.g. VoxelMap with `insertion = projective`) gets the range image whole
/// instead of a scan. Returns whether the map changed. Not thread-safe on the same map.
template <MetricMap Map>
bool insertObservationInto(Map& map, const Observation3DRangeScan& obs, const Pose3D* robotPose = nullptr,
                           const InsertObservationOptions& options = {}, ObservationInsertStats* stats = nullptr) {
  const Pose3D T_world_robot = robotPose ? *robotPose : Pose3D();
  ScanBuildStats built;
  InsertStats inserted;
  bool changed = false;
  if (!insertDepthImageIfWanted(map, obs, T_world_robot, options.noise, built, inserted, changed)) {
    thread_local Scan scan;  // reused: no allocation per frame in steady state
    built = buildScan(obs, T_world_robot, map.mapOrigin(), scanFieldsOf(map), options.noise, scan);
    changed = map.insertScan(scan, &inserted);
  }
  if (stats) {
    stats->scan += built;
    stats->map += inserted;
  }
  return changed;
}

/// Inserts a planar laser scan as its 3D scan (toRangeScan3D): rays without a return are dropped
/// unless `no_return.as_free_space` makes them free rays, as MRPT's occupancy grids take them.
/// The same map as map-build's for a 2D rawlog (`--free-no-return` for as_free_space).
template <MetricMap Map>
bool insertObservationInto(Map& map, const Observation2DRangeScan& scan, const Pose3D* robotPose = nullptr,
                           const InsertObservationOptions& options = {}, ObservationInsertStats* stats = nullptr,
                           const NoReturnRays& no_return = {}) {
  return insertObservationInto(map, scan.toRangeScan3D(no_return), robotPose, options, stats);
}

/// The hook behind Observation3DRangeScan::insertObservationInto (found by argument-dependent
/// lookup when the map type is known).
template <MetricMap Map>
bool insertScanIntoMap(const Observation3DRangeScan& obs, Map& map, const Pose3D* robotPose) {
  return insertObservationInto(map, obs, robotPose);
}

}  // namespace rangemap

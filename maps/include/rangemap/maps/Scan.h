#pragma once

#include <rangemap/core/RGB8.h>
#include <rangemap/maps/ScanEndVoxels.h>

#include <optional>

#include <vector>

#include <Eigen/Core>

namespace rangemap {

/// What every map inserts: a sensor origin and end points in the map frame (metres, relative to
/// the map's double-precision origin), optionally with a colour and a 1-σ range uncertainty per
/// point. Sensor-agnostic: maps know nothing of observation types. Every point must be finite;
/// the integration layer drops and counts invalid ones before building a scan.
struct Scan {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> points;
  /// Empty, or one colour per point.
  std::vector<RGB8> colours;
  /// Empty, or one range σ (metres) per point, for the uncertainty-aware sensor model.
  std::vector<float> sigmas;
  /// Ends of rays that saw no return but cross known free space (a planar laser's invalid rays
  /// under MRPT's grid rule): every voxel the ray crosses is free, none is a hit, and the ray is
  /// cut at max range like any other. Map frame, finite.
  std::vector<Eigen::Vector3f> free_ends;
  /// Not found, or the distinct ray ends on a map's grid, found where the scan was built
  /// (ScanFields::end_voxels).
  ScanEndVoxels end_voxels;

  std::size_t size() const { return points.size(); }
  bool hasColours() const { return !colours.empty(); }
  bool hasSigmas() const { return !sigmas.empty(); }
  void clear() {
    points.clear();
    colours.clear();
    sigmas.clear();
    free_ends.clear();
    end_voxels.clear();
  }
};

/// Which optional per-point fields of a Scan a map uses. A map declares them with a member
/// `ScanFields scanFields() const`; without one it gets neither.
struct ScanFields {
  bool colours = false;
  bool sigmas = false;
  /// End points computed in double precision and rounded to float once, as a careful user of
  /// OctoMap computes the cloud handed to insertPointCloud (TUM's formula in double): maps that
  /// promise OctoMap's own tree ask for it.
  bool exact_points = false;
  /// The grid to find the scan's distinct ray ends on while it is built (Scan::end_voxels). Only
  /// batch insertion asks for them (from a map's `std::optional<EndVoxelGrid> endVoxelGrid()
  /// const`, endVoxelGridOf): it builds scans on other threads while the map inserts; a single
  /// insertion is better served by the map's own parallel search.
  std::optional<EndVoxelGrid> end_voxels = std::nullopt;
};

}  // namespace rangemap

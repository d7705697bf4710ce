#pragma once

#include <rangemap/core/RGB8.h>
#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyMap.h>
#include <rangemap/maps/OctreeOptions.h>
#include <rangemap/maps/Scan.h>

#include <octomap/ColorOcTree.h>

#include <optional>

#include <Eigen/Core>

namespace rangemap {

/// An OctoMap colour octree (octomap::ColorOcTree) filled from coloured scans.
///
/// Occupancy is updated exactly as OccupancyOctree does (OctoMap's insertPointCloud semantics).
/// Colour fusion rule: per scan, each occupied end voxel takes the mean colour c of the scan's
/// points in it, then OctoMap's ColorOcTree::integrateNodeColor: the first colour is set as is;
/// later ones blend as new = old·p + c·(0.99 − p), p the voxel's occupancy probability after the
/// update (the rule MRPT's CColouredOctoMap uses by default). Points without colour count white.
/// A .ot file keeps the colours; .bt cannot hold them.
///
/// Queries follow the OccupancyMap contract (OccupancyMap.h). Thread-safety: const queries may
/// run concurrently with each other, never with an insertion.
class ColourOctree {
 public:
  explicit ColourOctree(const OctreeOptions& options = {}, const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero());

  bool insertScan(const Scan& scan, InsertStats* stats = nullptr);
  ScanFields scanFields() const { return {true, options_.occupancy.sensor_model == SensorModel::range_uncertainty}; }

  const OctreeOptions& options() const { return options_; }
  const OccupancyOptions& occupancyOptions() const { return options_.occupancy; }
  double resolution() const { return options_.occupancy.resolution; }
  const Eigen::Vector3d& mapOrigin() const { return map_origin_; }
  const octomap::ColorOcTree& octree() const { return tree_; }
  /// The tree itself, to change by hand: castRay then bounds its walk by the tree's own extent
  /// (a walk over every leaf) instead of the key box insertions keep.
  octomap::ColorOcTree& octree() {
    known_keys_.reset();
    return tree_;
  }

  std::optional<double> occupancyAt(const Eigen::Vector3d& p) const;
  Occupancy stateAt(const Eigen::Vector3d& p) const;
  std::optional<Eigen::Vector3d> castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                         double max_range_m) const;
  /// Visits only the subtrees that overlap the box (OctoMap's leaf_bbx_iterator).
  void forEachOccupiedInBox(const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) const;
  /// The colour of the voxel at p, if it is known and has one.
  std::optional<RGB8> colourAt(const Eigen::Vector3d& p) const;

 private:
  OctreeOptions options_;
  Eigen::Vector3d map_origin_;
  octomap::ColorOcTree tree_;
  std::optional<KeyBox> known_keys_ = KeyBox{};  // holds every inserted key; nothing once octree() was lent out
};

static_assert(OccupancyMap<ColourOctree>);

}  // namespace rangemap

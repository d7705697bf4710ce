#pragma once

#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyOptions.h>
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
class ColourOctree {
 public:
  explicit ColourOctree(const OccupancyOptions& options = {},
                        const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero());

  bool insertScan(const Scan& scan, InsertStats* stats = nullptr);
  void setDiscretize(bool on) { discretize_ = on; }
  void setThreads(int threads) { threads_ = threads; }
  ScanFields scanFields() const { return {true, false}; }

  const OccupancyOptions& options() const { return options_; }
  const Eigen::Vector3d& mapOrigin() const { return map_origin_; }
  const octomap::ColorOcTree& octree() const { return tree_; }
  octomap::ColorOcTree& octree() { return tree_; }

  std::optional<double> occupancyAt(const Eigen::Vector3d& p) const;
  Occupancy stateAt(const Eigen::Vector3d& p) const;
  /// The colour of the voxel at p, if it is known and has one.
  std::optional<RGB8> colourAt(const Eigen::Vector3d& p) const;

 private:
  OccupancyOptions options_;
  Eigen::Vector3d map_origin_;
  octomap::ColorOcTree tree_;
  bool discretize_ = false;
  int threads_ = 0;
};

}  // namespace rangemap

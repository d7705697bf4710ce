#pragma once

#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OccupancyMap.h>
#include <rangemap/maps/OctreeOptions.h>
#include <rangemap/maps/OctreeScanUpdates.h>
#include <rangemap/maps/Scan.h>

#include <octomap/OcTree.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <unordered_set>

#include <Eigen/Core>

namespace rangemap {

/// An OctoMap occupancy octree (octomap::OcTree) filled from scans.
///
/// Insertion reproduces octomap::OcTree::insertPointCloud(cloud, origin, max_range,
/// lazy_eval = false, discretize) exactly: the same leaves with the same log-odds. Per scan:
/// - an end point within max_range: every voxel its ray crosses from the origin is free, except
///   the end point's voxel, which is occupied;
/// - an end point beyond max_range: the ray is cut at max_range and is free only (the voxel of
///   the cut end is not cleared, as in OctoMap);
/// - each voxel is updated at most once per scan, and occupied wins over free;
/// - with discretize, end points in the same voxel count once and rays go to voxel centres.
/// Rays are traced on `options.threads` threads and de-duplicated in a bit set over the scan's key box;
/// the tree is the same for any thread count. Points outside OctoMap's ±32768-voxel key range
/// are dropped and counted (OctoMap warns per ray).
///
/// Coordinates are in the map frame; `mapOrigin()` is where that frame sits in the world, in
/// double precision, so UTM-sized world coordinates keep their centimetres.
///
/// With the range_uncertainty sensor model (not OctoMap's: the tree is then no longer
/// insertPointCloud's) a scan's free space and hit bands are VoxelMap's, voxel for voxel, and
/// land on the tree's leaves by OctoMap's own log-odds update; scans then carry sigmas.
///
/// Queries follow the OccupancyMap contract (OccupancyMap.h). Thread-safety: const queries may
/// run concurrently with each other, never with an insertion.
class OccupancyOctree {
 public:
  explicit OccupancyOctree(const OctreeOptions& options = {}, const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero());

  /// Inserts one scan; returns whether any voxel was updated.
  bool insertScan(const Scan& scan, InsertStats* stats = nullptr);
  /// Inserts one scan as octomap::OcTree::insertPointCloudRays does (graph2tree's -simple), by
  /// OctoMap itself on one thread: ray after ray, each voxel on a ray updated as free and then its
  /// end as occupied, so a voxel crossed by many rays takes as many updates (the stats count
  /// every update). OctoMap's method has no maximum range, no discretization and no free-only
  /// rays: options with max_range_m >= 0, discretize or the range_uncertainty model and scans
  /// with free_ends are std::invalid_argument. End points outside the key range are dropped and
  /// counted, as insertScan drops them.
  bool insertScanRayByRay(const Scan& scan, InsertStats* stats = nullptr);
  /// What insertScan would do to the tree, recorded instead of applied: every leaf's update,
  /// node of 8×8×8 leaves by node. The tree is not changed. OctoMap's sensor model only (the
  /// range_uncertainty model is std::logic_error): a leaf's update then depends only on the scan.
  OctreeScanUpdates traceScan(const Scan& scan, InsertStats* stats = nullptr) const;
  /// Applies a record of traceScan, in the blocks of `only` alone when given, with OctoMap's
  /// update and pruning; returns whether any leaf was updated. Applying every scan's record in
  /// order gives the tree that inserting them gives, node for node.
  bool applyScanUpdates(const OctreeScanUpdates& updates, const std::unordered_set<std::uint64_t>* only = nullptr);
  /// Makes every leaf of these blocks (OctreeScanUpdates::Block::key) unknown, leaving the tree
  /// as OctoMap would have it had they never been updated: inner nodes at the maximum of their
  /// children, pruned nodes around them expanded.
  void eraseBlocks(const std::unordered_set<std::uint64_t>& keys);
  /// OctoMap's lossy compression: every node's log-odds becomes the clamping bound of its state
  /// (toMaxLikelihood), then subtrees of equal children collapse (prune). graph2tree's
  /// -compressML does this after every scan; later scans then start from the bounds.
  void toMaxLikelihood();

  /// End points in double precision, rounded once (OctoMap's tree from the cloud a careful user
  /// computes); per-point σ for the range-uncertainty model.
  ScanFields scanFields() const {
    const bool uncertain = options_.occupancy.sensor_model == SensorModel::range_uncertainty;
    return {false, uncertain, !uncertain};
  }
  const OctreeOptions& options() const { return options_; }
  const OccupancyOptions& occupancyOptions() const { return options_.occupancy; }
  double resolution() const { return options_.occupancy.resolution; }
  const Eigen::Vector3d& mapOrigin() const { return map_origin_; }
  const octomap::OcTree& octree() const { return tree_; }
  /// The tree itself, to change by hand: castRay then bounds its walk by the tree's own extent
  /// (a walk over every leaf) instead of the key box insertions keep.
  octomap::OcTree& octree() {
    known_keys_.reset();
    return tree_;
  }

  // ---- queries (map-frame coordinates) --------------------------------------------------
  std::optional<double> occupancyAt(const Eigen::Vector3d& p) const;
  Occupancy stateAt(const Eigen::Vector3d& p) const;
  std::optional<Eigen::Vector3d> castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                         double max_range_m) const;
  /// Visits only the subtrees that overlap the box (OctoMap's leaf_bbx_iterator).
  void forEachOccupiedInBox(const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) const;
  std::size_t leafCount() const { return tree_.getNumLeafNodes(); }
  std::size_t memoryUsage() const { return tree_.memoryUsage(); }

 private:
  OctreeOptions options_;
  Eigen::Vector3d map_origin_;
  octomap::OcTree tree_;
  std::optional<KeyBox> known_keys_ = KeyBox{};  // holds every inserted key; nothing once octree() was lent out
};

static_assert(OccupancyMap<OccupancyOctree>);

/// Configures an OctoMap tree's hit/miss probabilities, clamping and occupancy threshold.
template <class Tree>
void applyOccupancyOptions(const OccupancyOptions& options, Tree& tree) {
  options.validate();
  tree.setProbHit(options.prob_hit);
  tree.setProbMiss(options.prob_miss);
  tree.setClampingThresMin(options.clamp_min);
  tree.setClampingThresMax(options.clamp_max);
  tree.setOccupancyThres(options.occupancy_threshold);
}

}  // namespace rangemap

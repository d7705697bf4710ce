#pragma once

#include <rangemap/integration/InsertObservation.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <concepts>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <type_traits>
#include <utility>
#include <unordered_set>
#include <vector>

namespace rangemap {

/// A scan's name in a remappable map (a SLAM system's keyframe or node id).
using ScanId = std::uint64_t;

/// What a re-mapping did.
struct RemapStats {
  std::size_t blocks_reset = 0;    ///< blocks cleared and rebuilt
  std::size_t scans_retraced = 0;  ///< scans traced again (the ones whose pose changed)
  std::size_t scans_replayed = 0;  ///< scans whose recorded updates were applied again (into those blocks only)
  std::size_t scans_kept = 0;      ///< scans the map holds afterwards
};

/// A map that remembers its scans, so that a pose-graph correction (a loop closure) or a removed
/// scan brings it to exactly the map a fresh build with the new poses (or without the scan) would
/// give, bit for bit, clamping included, without rebuilding all of it. Two maps can:
/// - RemappableVoxelMap: a ray-cast VoxelMap (not `insertion = projective`), hit counts, fused
///   colours and range-uncertainty bands included;
/// - RemappableOctree: the OctoMap-exact OccupancyOctree (OctoMap's sensor model, with or without
///   discretize), leaf for leaf and node for node, pruning included.
///
/// Each scan is kept as its observation with the range image and points compressed losslessly
/// (zstd), its robot pose, and the record of its updates (Map::traceScan: each voxel's update,
/// block of 8×8×8 voxels by block). updatePoses traces only the scans whose pose changed; then it
/// clears every block they reach under their old or new poses and applies again, in the original
/// order, the records of the scans that reach those blocks, into those blocks alone: a voxel's
/// state depends only on the time-ordered updates of the scans that reach it, and every other
/// block keeps exactly its updates. remove does the same without tracing. Not thread-safe; hold
/// it in a LiveMap-like lock to query while it changes.
template <class Map>
class RemappableMap {
 public:
  using Options = std::remove_cvref_t<decltype(std::declval<const Map&>().options())>;

  /// Throws std::invalid_argument for a map whose insertion cannot be recorded (a projective
  /// VoxelMap, an octree with the range_uncertainty model). With a `spill_folder` (created when
  /// missing; FileError when it cannot be), each kept scan's compressed observation goes to a
  /// file there (scan-<id>.kept, removed with the scan) and is read back only to trace the scan
  /// again; the update records stay in memory.
  explicit RemappableMap(const Options& options, const Eigen::Vector3d& map_origin = Eigen::Vector3d::Zero(),
                         const InsertObservationOptions& insert = {}, std::filesystem::path spill_folder = {});
  ~RemappableMap();
  RemappableMap(RemappableMap&&) noexcept;
  RemappableMap& operator=(RemappableMap&&) noexcept;

  /// Inserts an observation at a robot pose and keeps it under `id` (a new id, larger than
  /// every id so far: scans replay in id order, which is insertion order).
  bool insert(ScanId id, const Observation3DRangeScan& obs, const Pose3D& robot_pose);
  /// Gives the scans these robot poses (ids not held are an std::out_of_range) and brings the map
  /// to what inserting every kept scan at its pose, in order, gives.
  RemapStats updatePoses(const std::map<ScanId, Pose3D>& robot_poses);
  /// Forgets a scan (std::out_of_range when not held), as if it had never been inserted.
  RemapStats remove(ScanId id);

  const Map& map() const { return *map_; }
  /// A copy-on-write snapshot of the map (VoxelMap::snapshot), to publish to readers, e.g. as
  /// `live.update([&](VoxelMap& m) { m = remappable.snapshot(); })` on a LiveMap<VoxelMap>.
  /// (A member template, so that the octree's explicit instantiation leaves it out.)
  template <class M = Map>
    requires std::same_as<M, VoxelMap>
  M snapshot() {
    return map_->snapshot();
  }
  std::size_t scanCount() const;
  /// The robot pose a kept scan is inserted at now.
  const Pose3D& robotPose(ScanId id) const;
  /// The bytes the kept scans take in memory (compressed observations unless spilled, update
  /// records).
  std::size_t keptBytes() const;

 private:
  struct Kept;
  /// Clears `dirty` and replays into it every scan whose blocks meet it; `changed` scans replay
  /// whatever their blocks.
  RemapStats replay(const std::unordered_set<std::uint64_t>& dirty, const std::unordered_set<ScanId>& changed);
  /// The scan of a kept observation at a robot pose.
  const Scan& scanOf(const Kept& kept, const Pose3D& robot_pose);
  /// The kept scan `id`; std::out_of_range when there is none.
  const Kept& kept(ScanId id) const;
  Kept& kept(ScanId id);

  std::unique_ptr<Map> map_;  // on the heap: an OctoMap tree cannot move
  InsertObservationOptions insert_;
  std::filesystem::path spill_folder_;
  std::map<ScanId, std::unique_ptr<Kept>> scans_;
  Scan scan_;  // scratch: the scan being inserted or replayed
};

extern template class RemappableMap<VoxelMap>;
extern template class RemappableMap<OccupancyOctree>;

using RemappableVoxelMap = RemappableMap<VoxelMap>;
using RemappableOctree = RemappableMap<OccupancyOctree>;

}  // namespace rangemap

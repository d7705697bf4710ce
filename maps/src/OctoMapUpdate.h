#pragma once

#include "RayKernels.h"
#include "ThreadBits.h"
#include "VoxelUpdateSet.h"

#include <rangemap/core/KeyBox.h>
#include <rangemap/maps/InsertStats.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/Scan.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace rangemap::detail {

/// The free and occupied voxels of one scan under OctoMap's insertPointCloud semantics
/// (computeUpdate / computeDiscreteUpdate), each once, occupied winning over free. Made in named
/// steps: the key box of the rays, tracing every ray into bits over it, then (sortedCodes) the
/// updates in the order OctreeBatchUpdate applies them to the tree.
class OctoMapScanUpdate {
 public:
  OctoMapScanUpdate(const OctoMapKeying& keying, const Scan& scan, double max_range, bool discretize,
                    int threads);

  /// Every update as (Morton code of its key) << 1 | occupied, in increasing order: the order
  /// of a depth-first walk of the tree. Blocks of the bit sets are visited in Morton order and
  /// their voxels emitted in Morton order, so no sort of the voxels is needed.
  std::vector<std::uint64_t> sortedCodes(int threads) const;

  const InsertStats& stats() const { return stats_; }
  /// A box holding every key updated (the rays' key box, widened for DDA rounding).
  const KeyBox& keyBox() const { return key_box_; }

 private:
  /// Step 2: every ray traced (OctoMap's DDA, eight at a time where the CPU allows) into voxels_;
  /// with `ends_are_hits` false (free rays) no end is marked occupied.
  template <class Ends>
  void trace(const OctoMapKeying& keying, const Ends& ends, const octomap::point3d& origin, double max_range,
             bool every_ray_uncut, int threads, bool ends_are_hits);
  /// Starts the rays to the n `ends` (point3d or Eigen::Vector3f), marks the hits occupied (all
  /// ends when `hits` is null) and the keys they cross free; returns how many could not be
  /// traced (an end outside the key range).
  template <class Point>
  std::size_t markRays(const OctoMapKeying& keying, const octomap::point3d& origin, const Point* ends, std::size_t n,
                       const char* hits, const FreeVoxelMarks::Local& free,
                       const std::function<void(const octomap::OcTreeKey&)>& outside);

  std::optional<VoxelUpdateSet> voxels_;
  KeyBox key_box_;
  InsertStats stats_;
};

}  // namespace rangemap::detail

#pragma once

#include <rangemap/core/VoxelIndex.h>

#include <limits>

namespace rangemap {

/// An axis-aligned box of voxel indices (or OctoMap keys), both corners included. A default box
/// is empty; adding an index or a box grows it to cover them.
struct KeyBox {
  VoxelIndex lo = VoxelIndex::Constant(std::numeric_limits<int>::max());
  VoxelIndex hi = VoxelIndex::Constant(std::numeric_limits<int>::min());

  static KeyBox around(const VoxelIndex& v) { return {v, v}; }

  bool empty() const { return (lo.array() > hi.array()).any(); }
  bool contains(const VoxelIndex& v) const { return (v.array() >= lo.array()).all() && (v.array() <= hi.array()).all(); }

  void add(const VoxelIndex& v) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  void add(const KeyBox& other) {
    lo = lo.cwiseMin(other.lo);
    hi = hi.cwiseMax(other.hi);
  }

  /// Grown by `voxels` on every side (a non-empty box only).
  KeyBox widened(int voxels) const { return {lo.array() - voxels, hi.array() + voxels}; }
  /// Cut to what also lies in `limits` (possibly empty).
  KeyBox clampedTo(const KeyBox& limits) const { return {lo.cwiseMax(limits.lo), hi.cwiseMin(limits.hi)}; }
  /// Whether the two boxes share a voxel.
  bool overlaps(const KeyBox& other) const { return !clampedTo(other).empty(); }
};

}  // namespace rangemap

#pragma once

#include "BlockBitSet.h"
#include "PackedVoxelIndex.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <optional>
#include <vector>

namespace rangemap::detail {

/// The free and occupied voxels of one scan, each once, filled by many threads at once and read
/// in a fixed order afterwards. Voxels inside the scan's box go into block-major bit sets; the
/// rest (or all, when the box is too large for bits) into per-thread lists that are sorted and
/// de-duplicated. finish() makes occupied win over free.
class VoxelUpdateSet {
 public:
  VoxelUpdateSet(const Eigen::Vector3i& min, const Eigen::Vector3i& max) {
    if (BlockBitSet::fits(min, max)) {
      free_bits_.emplace(min, max);
      occupied_bits_.emplace(min, max);
    }
  }

  /// The free bits, for walkers that mark into them directly (nothing when the box was too
  /// large for bits; then every voxel goes through markFree).
  BlockBitSet* freeBitsCoveringTheBox() { return free_bits_ ? &*free_bits_ : nullptr; }

  /// Thread-safe.
  void markFree(const Eigen::Vector3i& v) { mark(free_bits_, free_lists_, v); }
  void markOccupied(const Eigen::Vector3i& v) { mark(occupied_bits_, occupied_lists_, v); }

  /// Call once, after all marking.
  void finish() {
    free_list_ = sortedUnique(free_lists_);
    occupied_list_ = sortedUnique(occupied_lists_);
    if (free_bits_) free_bits_->subtract(*occupied_bits_);
    std::erase_if(free_list_, [&](std::uint64_t p) {
      const Eigen::Vector3i v = unpack(p);
      return (occupied_bits_ && occupied_bits_->contains(v) && occupied_bits_->test(v)) ||
             std::binary_search(occupied_list_.begin(), occupied_list_.end(), p);
    });
    // A listed occupied voxel lies outside the box whenever there are bits, so the free bits
    // never hold one: subtracting the occupied bits is enough.
  }

  /// The bit sets (nothing when the box was too large for bits) and the voxels listed outside them.
  const BlockBitSet* freeBits() const { return free_bits_ ? &*free_bits_ : nullptr; }
  const BlockBitSet* occupiedBits() const { return occupied_bits_ ? &*occupied_bits_ : nullptr; }
  template <class Visit>
  void forEachListedFree(Visit&& visit) const {
    for (std::uint64_t p : free_list_) visit(unpack(p));
  }
  template <class Visit>
  void forEachListedOccupied(Visit&& visit) const {
    for (std::uint64_t p : occupied_list_) visit(unpack(p));
  }

  std::size_t freeCount() const {
    return (free_bits_ ? free_bits_->count() : 0) + free_list_.size();
  }
  std::size_t occupiedCount() const {
    return (occupied_bits_ ? occupied_bits_->count() : 0) + occupied_list_.size();
  }

 private:
  using Lists = tbb::enumerable_thread_specific<std::vector<std::uint64_t>>;

  static std::uint64_t pack(const Eigen::Vector3i& v) { return packVoxelIndex(v); }
  static Eigen::Vector3i unpack(std::uint64_t p) { return unpackVoxelIndex(p); }

  static void mark(std::optional<BlockBitSet>& bits, Lists& lists, const Eigen::Vector3i& v) {
    if (bits && bits->contains(v)) {
      bits->insert(v);
    } else {
      lists.local().push_back(pack(v));
    }
  }

  static std::vector<std::uint64_t> sortedUnique(Lists& lists) {
    std::vector<std::uint64_t> all;
    for (auto& l : lists) all.insert(all.end(), l.begin(), l.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    return all;
  }

  std::optional<BlockBitSet> free_bits_, occupied_bits_;
  Lists free_lists_, occupied_lists_;
  std::vector<std::uint64_t> free_list_, occupied_list_;
};

}  // namespace rangemap::detail

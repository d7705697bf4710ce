#pragma once

// A dense BlockBitSet's voxels numbered in raster order, for the OctoMap walker's bit numbers.
#include "BlockBitSet.h"

#include <cstdint>
#include <vector>

namespace rangemap::detail {

/// Bits over the voxels of a dense BlockBitSet (the same box, rounded out to whole blocks),
/// numbered x fastest, then y, then z: a step along an axis adds the same amount wherever it
/// goes (1, the row, the layer), where the set's all-blocks numbering adds another amount at
/// every block border, which a walker stepping bit numbers must test for at every step. A
/// thread's walks mark bits here, unite() puts them into the set afterwards. Numbers are 32-bit:
/// a dense set holds at most 2^26 voxels.
class LinearBits {
 public:
  /// Sets of up to this many voxels (128 KB of bits) are worth numbering so. A block of the set
  /// is one cache line of 8×8×8 voxels, a raster row's cache line 512 voxels of one row: in a
  /// larger box a walk across rows leaves the nearest cache more often, and each thread's copy
  /// is more to clear and unite. By hand, against the walk by blocks: a TUM frame at 5 cm (a box
  /// of 0.11-0.17 M voxels) 12% faster, the synthetic room at 5 cm (1.3 M voxels) as fast, at
  /// 2 cm (tens of millions of voxels) 6% slower.
  static constexpr std::size_t kMaxVoxels = std::size_t{1} << 20;

  explicit LinearBits(const BlockBitSet& like)
      : min_(like.voxelMin()),
        dims_((like.voxelMax() - like.voxelMin()).array() + 1),
        words_(std::size_t(dims_.x()) * std::size_t(dims_.y()) * std::size_t(dims_.z()) / 64, 0) {}

  /// What a step along axis a adds to a number (before its direction's sign).
  std::uint32_t stride(int a) const {
    return a == 0 ? 1u : (a == 1 ? std::uint32_t(dims_.x()) : std::uint32_t(dims_.x()) * std::uint32_t(dims_.y()));
  }
  /// The number of voxel v (inside the box).
  std::uint32_t numberOf(const Eigen::Vector3i& v) const {
    const Eigen::Vector3i d = v - min_;
    return std::uint32_t(d.x()) + stride(1) * std::uint32_t(d.y()) + stride(2) * std::uint32_t(d.z());
  }
  /// Bit i is bit i & 63 of word i >> 6.
  std::uint64_t* words() { return words_.data(); }
  const std::uint64_t* words() const { return words_.data(); }

  /// Sets in `set` (the set these bits were made like) the bits set here of its blocks
  /// [begin, end). Thread-safe for disjoint block ranges, when nothing else writes those blocks.
  void unite(BlockBitSet& set, std::size_t begin, std::size_t end) const {
    // A block's word (8×8 voxels of one z, x fastest) is eight bytes here, one per row: the
    // box's width is a whole number of blocks, so a block's eight x are one byte of a row.
    const auto* bytes = reinterpret_cast<const unsigned char*>(words_.data());
    const std::size_t row_bytes = std::size_t(dims_.x()) / 8;
    for (std::size_t b = begin; b < end; ++b) {
      const Eigen::Vector3i first = (set.blockCoordinates(b) - set.blockMin()) * 8;
      for (int z = 0; z < 8; ++z) {
        const unsigned char* row = bytes + row_bytes * (std::size_t(first.y()) + std::size_t(dims_.y()) * std::size_t(first.z() + z)) +
                                   std::size_t(first.x()) / 8;
        std::uint64_t word = 0;
        for (int y = 0; y < 8; ++y) word |= std::uint64_t(row[row_bytes * std::size_t(y)]) << (8 * y);
        if (word) set.orDenseWordExclusive(b * BlockBitSet::kWordsPerBlock + std::size_t(z), word);
      }
    }
  }

 private:
  Eigen::Vector3i min_, dims_;
  std::vector<std::uint64_t> words_;
};

}  // namespace rangemap::detail

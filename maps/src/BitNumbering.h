#pragma once

// How the AVX-512 OctoMap walker (RayKernelsAvx512.cpp) steps walks by bit number instead of by
// key: the numbers, the per-step increments and which walks may be stepped so.
#include "BlockBitSet.h"
#include "LinearBits.h"

#include <rangemap/maps/OctoMapRays.h>

#include <cstdint>

namespace rangemap::detail {

/// The bit numbers of a BlockBitSet's all-blocks layout (BlockBitSet::bitNumber, DenseBitIndex's
/// numbering) along walks that stay inside it, without their keys: a step along an axis adds the
/// axis's unit (1, 8 or 64 bits) within a block and, where it leaves its block, that block's
/// stride less seven units. A lane's number alone then marks, ends (at its end's number) and
/// steps its walk: the keys, their 16-bit wrap, the number's arithmetic and the test that they
/// lie in the set were a third of a step's instructions. Numbers are 32-bit: sets of up to
/// kMaxLaneBlocks blocks.
class BitNumbering {
 public:
  explicit BitNumbering(const BlockBitSet& set) : set_(&set) {
    std::uint32_t block_stride[3];  // bits from a block to the next along each axis
    block_stride[0] = 512u;
    block_stride[1] = 512u * std::uint32_t(set.blockDims()[0]);
    block_stride[2] = block_stride[1] * std::uint32_t(set.blockDims()[1]);  // mod 2^32: used only when there are blocks to step to
    holdsWithin(set);
    for (int a = 0; a < 3; ++a) {
      for (int s = -1; s <= 1; ++s) {
        inner[a][s + 1] = std::int32_t(std::uint32_t(s) * unit(a));
        cross[a][s + 1] = std::int32_t(std::uint32_t(s) * (block_stride[a] - 7 * unit(a)));
        last[a][s + 1] = s > 0 ? std::int32_t(7 * unit(a)) : 0;
      }
    }
  }
  /// The raster-order numbers of `linear`, made like `set`: a step adds inner wherever it goes
  /// (cross and last are not used).
  BitNumbering(const BlockBitSet& set, const LinearBits& linear) : linear_(&linear) {
    holdsWithin(set);
    for (int a = 0; a < 3; ++a) {
      for (int s = -1; s <= 1; ++s) inner[a][s + 1] = cross[a][s + 1] = std::int32_t(std::uint32_t(s) * linear.stride(a));
      last[a][0] = last[a][1] = last[a][2] = -1;
    }
  }

  /// What a step along axis a with step s adds inside a block (inner) and out of it (cross),
  /// and the local bits, masked by the axis's seven units, that show the next step leaves the
  /// block (last): [a][s + 1], looked up once per walk.
  std::int32_t inner[3][3], cross[3][3], last[3][3];

  /// The number of a key the set holds (BlockBitSet::bitNumber, or LinearBits::numberOf).
  std::uint32_t of(const octomap::OcTreeKey& k) const {
    return linear_ ? linear_->numberOf(voxelIndexOfKey(k)) : std::uint32_t(set_->bitNumber(voxelIndexOfKey(k)));
  }

  /// Whether the set holds the key with two voxels to spare on every side. A walk is confined
  /// (every key it can visit lies in the set, with no wrap of the 16-bit keys) when its start
  /// and its end are: an OctoMap walk moves away from its start on each axis and can pass its
  /// end's voxel only through the border after it: its float direction and length and double
  /// distances err by under 1e-6 relative, so a border it crosses wrongly lies within 1e-6 of
  /// the ray's extent (below 65536·√3 voxels, under 0.12 voxel) past the end point; the end's
  /// key, floored from a product in double, may lie one voxel before the end point's.
  bool holds(const octomap::OcTreeKey& k) const {
    return unsigned(int(k[0]) - first_[0]) <= span_[0] && unsigned(int(k[1]) - first_[1]) <= span_[1] &&
           unsigned(int(k[2]) - first_[2]) <= span_[2];
  }

 private:
  static constexpr std::uint32_t unit(int a) { return 1u << (3 * a); }
  void holdsWithin(const BlockBitSet& set) {
    for (int a = 0; a < 3; ++a) {
      first_[a] = 8 * set.blockMin()[a] + 2;
      span_[a] = unsigned(8 * set.blockDims()[a] - 5);
    }
  }

  const BlockBitSet* set_ = nullptr;
  const LinearBits* linear_ = nullptr;
  // A key is held with two voxels to spare where key[a] - first_[a] <= span_[a] (unsigned).
  int first_[3];
  unsigned span_[3];
};

}  // namespace rangemap::detail

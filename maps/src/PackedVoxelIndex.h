#pragma once

#include <rangemap/core/VoxelIndex.h>

#include <cstdint>

namespace rangemap::detail {

// A voxel index in one 64-bit word: 21 bits per axis, offset so that the addressable range
// (±2^20, voxelIndexOf) packs without sign bits and sorts z-major, then y, then x. Bit 63 is
// free for callers' flags.
constexpr std::int64_t kPackOffset = 1 << 20;
constexpr std::int64_t kPackMask = (1 << 21) - 1;

inline std::uint64_t packVoxelIndex(const VoxelIndex& v) {
  return (std::uint64_t(v.z() + kPackOffset) << 42) | (std::uint64_t(v.y() + kPackOffset) << 21) |
         std::uint64_t(v.x() + kPackOffset);
}

inline VoxelIndex unpackVoxelIndex(std::uint64_t key) {
  return {int(std::int64_t(key & kPackMask) - kPackOffset), int(std::int64_t((key >> 21) & kPackMask) - kPackOffset),
          int(std::int64_t((key >> 42) & kPackMask) - kPackOffset)};
}

}  // namespace rangemap::detail

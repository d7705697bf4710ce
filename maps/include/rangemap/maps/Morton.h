#pragma once

#include <octomap/OcTreeKey.h>

#include <array>
#include <cstdint>

namespace rangemap::detail {

// Morton codes of 16-bit OctoMap keys in the tree's own child order: at each level the child is
// x bit | y bit << 1 | z bit << 2, most significant level first, so sorting codes sorts keys in
// depth-first traversal order.

/// Bit i of a 16-bit value to bit 3i.
constexpr std::uint64_t spreadBits3(std::uint64_t v) {
  v = (v | (v << 16)) & 0x0000FF0000FFull;
  v = (v | (v << 8)) & 0x00F00F00F00Full;
  v = (v | (v << 4)) & 0x0C30C30C30C3ull;
  v = (v | (v << 2)) & 0x249249249249ull;
  return v;
}

/// Bit 3i back to bit i.
constexpr std::uint64_t compactBits3(std::uint64_t v) {
  v &= 0x249249249249ull;
  v = (v | (v >> 2)) & 0x0C30C30C30C3ull;
  v = (v | (v >> 4)) & 0x00F00F00F00Full;
  v = (v | (v >> 8)) & 0x0000FF0000FFull;
  v = (v | (v >> 16)) & 0xFFFFull;
  return v;
}

constexpr std::uint64_t mortonOf(unsigned x, unsigned y, unsigned z) {
  return spreadBits3(x) | (spreadBits3(y) << 1) | (spreadBits3(z) << 2);
}

inline std::uint64_t mortonOf(const octomap::OcTreeKey& k) { return mortonOf(k[0], k[1], k[2]); }

inline octomap::OcTreeKey keyOfMorton(std::uint64_t m) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compactBits3(m)), static_cast<octomap::key_type>(compactBits3(m >> 1)),
                            static_cast<octomap::key_type>(compactBits3(m >> 2)));
}

/// Inside an 8×8×8 block: the Morton index of the voxel at raster bit r (x | y << 3 | z << 6).
inline constexpr std::array<std::uint16_t, 512> kRasterToMorton = [] {
  std::array<std::uint16_t, 512> t{};
  for (unsigned r = 0; r < 512; ++r) t[r] = static_cast<std::uint16_t>(mortonOf(r & 7u, (r >> 3) & 7u, r >> 6));
  return t;
}();

/// The inverse: the raster bit of the voxel at each Morton index inside a block.
inline constexpr std::array<std::uint16_t, 512> kMortonToRaster = [] {
  std::array<std::uint16_t, 512> t{};
  for (unsigned r = 0; r < 512; ++r) t[kRasterToMorton[r]] = static_cast<std::uint16_t>(r);
  return t;
}();

}  // namespace rangemap::detail

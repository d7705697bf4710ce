#pragma once

// A VoxelMap block's log-odds as codes into its palette of distinct values (VoxelMap::Block):
// reading and writing one voxel's code, adding values, widening the codes as the palette grows,
// compacting away values no voxel uses, and going over to plain floats.
#include <rangemap/maps/VoxelMap.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace rangemap::detail {

constexpr std::size_t kPaletteSize = VoxelMap::kPaletteSize;
/// One code per voxel of a block, unpacked.
using Codes = std::array<std::uint8_t, VoxelMap::kBlockVoxels>;

/// How many values codes of `code_bits` bits tell apart.
constexpr std::size_t capacityOf(int code_bits) { return std::size_t{1} << code_bits; }

/// The fewest code bits (0, 1, 2, 4, 8) for a palette of `entries`.
inline int codeBitsFor(std::size_t entries) {
  int bits = 0;
  while (capacityOf(bits) < entries) bits = bits == 0 ? 1 : 2 * bits;
  return bits;
}

/// Sets a voxel's code (in a block that has codes, not plain values).
inline void setCode(VoxelMap::Block& block, int offset, unsigned code) {
  if (block.code_bits == 0) return;  // the palette holds one value: every code is 0
  const unsigned bit = unsigned(offset) * block.code_bits;
  const unsigned mask = (1u << block.code_bits) - 1u;
  std::uint8_t& byte = block.codes[bit >> 3];
  byte = std::uint8_t((byte & ~(mask << (bit & 7u))) | (code << (bit & 7u)));
}

/// The block's codes unpacked, one per voxel.
Codes decodedCodes(const VoxelMap::Block& block);

/// The block's codes re-encoded in `code_bits` bits (in the same bytes when the width stays).
void encodeCodes(VoxelMap::Block& block, const Codes& codes, int code_bits);

/// Drops the palette entries no known voxel uses (unknown voxels keep code 0, value 0), with
/// codes wide enough for `extra` more.
void compactPalette(VoxelMap::Block& block, std::size_t extra);

/// The block's log-odds as plain floats from now on (its palette and codes dropped).
void toPlainValues(VoxelMap::Block& block);

/// Room in the block's palette for `extra` new values: compacted when full (which may free
/// less than counted: call again with a recount), its codes widened when that is not enough.
/// False, with the block gone over to plain floats, when it would keep more than half of
/// kPaletteSize values alive (so a block of many values is not compacted at every new one).
bool makeRoom(VoxelMap::Block& block, std::size_t extra);

/// The code of `value` in the block's palette, added when missing (the caller made room).
unsigned paletteCode(VoxelMap::Block& block, float value);

/// The log-odds of a voxel set to `value`.
void setLogOdds(VoxelMap::Block& block, int offset, float value);

}  // namespace rangemap::detail

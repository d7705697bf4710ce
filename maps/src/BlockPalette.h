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

/// The block's codes unpacked, one per voxel.
Codes decodedCodes(const VoxelMap::Block& block);

/// The block's codes re-encoded in `code_bits` bits (in the same bytes when the width stays).
void encodeCodes(VoxelMap::Block& block, const Codes& codes, int code_bits);

/// Drops the palette entries no known voxel uses (unknown voxels keep code 0, value 0), with
/// codes wide enough for `extra` more.
void compactPalette(VoxelMap::Block& block, std::size_t extra);

/// The block's log-odds as plain floats from now on (its palette and codes dropped).
void toPlainValues(VoxelMap::Block& block);

/// The code of `value` in the block's palette, added when missing (the caller made room).
unsigned paletteCode(VoxelMap::Block& block, float value);

/// The log-odds of a voxel set to `value`.
void setLogOdds(VoxelMap::Block& block, int offset, float value);

}  // namespace rangemap::detail

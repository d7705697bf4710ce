#include "BlockPalette.h"

#include "VoxelMapLayout.h"

#include <memory>

namespace rangemap::detail {
namespace {

/// Codes of kBits bits packed into bytes and back: voxel i at bit i·kBits, as Block::code reads.
template <int kBits>
void packCodes(const Codes& codes, std::uint8_t* out) {
  constexpr int kPerByte = 8 / kBits;
  for (int byte = 0; byte < VoxelMap::kBlockVoxels / kPerByte; ++byte) {
    unsigned packed = 0;
    for (int j = 0; j < kPerByte; ++j) packed |= unsigned(codes[std::size_t(byte * kPerByte + j)]) << (j * kBits);
    out[byte] = std::uint8_t(packed);
  }
}
template <int kBits>
void unpackCodes(const std::uint8_t* in, Codes& codes) {
  constexpr int kPerByte = 8 / kBits;
  constexpr unsigned kMask = (1u << kBits) - 1u;
  for (int byte = 0; byte < VoxelMap::kBlockVoxels / kPerByte; ++byte) {
    for (int j = 0; j < kPerByte; ++j) codes[std::size_t(byte * kPerByte + j)] = std::uint8_t((in[byte] >> (j * kBits)) & kMask);
  }
}

/// The fewest code bits (0, 1, 2, 4, 8) for a palette of `entries`.
int codeBitsFor(std::size_t entries) {
  int bits = 0;
  while (capacityOf(bits) < entries) bits = bits == 0 ? 1 : 2 * bits;
  return bits;
}

/// Sets a voxel's code (in a block that has codes, not plain values).
void setCode(VoxelMap::Block& block, int offset, unsigned code) {
  if (block.code_bits == 0) return;  // the palette holds one value: every code is 0
  const unsigned bit = unsigned(offset) * block.code_bits;
  const unsigned mask = (1u << block.code_bits) - 1u;
  std::uint8_t& byte = block.codes[bit >> 3];
  byte = std::uint8_t((byte & ~(mask << (bit & 7u))) | (code << (bit & 7u)));
}

/// Room in the block's palette for `extra` new values: compacted when full (which may free
/// less than counted: call again with a recount), its codes widened when that is not enough.
/// False, with the block gone over to plain floats, when it would keep more than half of
/// kPaletteSize values alive (so a block of many values is not compacted at every new one).
bool makeRoom(VoxelMap::Block& block, std::size_t extra) {
  if (block.values) return false;
  if (block.palette.size() + extra <= capacityOf(block.code_bits)) return true;
  compactPalette(block, extra);
  if (block.palette.size() <= kPaletteSize / 2 && block.palette.size() + extra <= kPaletteSize) return true;
  toPlainValues(block);
  return false;
}

}  // namespace

Codes decodedCodes(const VoxelMap::Block& block) {
  Codes codes{};
  switch (block.code_bits) {
    case 0: break;
    case 1: unpackCodes<1>(block.codes.get(), codes); break;
    case 2: unpackCodes<2>(block.codes.get(), codes); break;
    case 4: unpackCodes<4>(block.codes.get(), codes); break;
    default: unpackCodes<8>(block.codes.get(), codes); break;
  }
  return codes;
}

void encodeCodes(VoxelMap::Block& block, const Codes& codes, int code_bits) {
  if (code_bits != block.code_bits) {
    block.code_bits = std::uint8_t(code_bits);
    block.codes = code_bits == 0 ? nullptr : std::make_unique<std::uint8_t[]>(std::size_t(VoxelMap::kBlockVoxels / 8 * code_bits));
  }
  switch (code_bits) {
    case 0: break;
    case 1: packCodes<1>(codes, block.codes.get()); break;
    case 2: packCodes<2>(codes, block.codes.get()); break;
    case 4: packCodes<4>(codes, block.codes.get()); break;
    default: packCodes<8>(codes, block.codes.get()); break;
  }
}

void compactPalette(VoxelMap::Block& block, std::size_t extra) {
  Codes codes = decodedCodes(block);
  std::array<bool, kPaletteSize> used{};
  used[0] = true;
  forEachBit(block.known.data(), [&](int i) { used[codes[std::size_t(i)]] = true; });
  std::array<std::uint8_t, kPaletteSize> renumbered{};
  std::size_t kept = 0;
  for (std::size_t c = 0; c < block.palette.size(); ++c) {
    if (!used[c]) continue;
    renumbered[c] = std::uint8_t(kept);
    block.palette[kept++] = block.palette[c];
  }
  block.palette.resize(kept);
  for (std::uint8_t& code : codes) code = renumbered[code];
  encodeCodes(block, codes, codeBitsFor(std::min(kept + extra, kPaletteSize)));
}

void toPlainValues(VoxelMap::Block& block) {
  block.values = std::make_unique<std::array<float, VoxelMap::kBlockVoxels>>();
  for (int i = 0; i < VoxelMap::kBlockVoxels; ++i) (*block.values)[std::size_t(i)] = block.palette[block.code(i)];
  block.codes.reset();
  block.code_bits = 0;
  block.palette = {0.0f};
  block.palette.shrink_to_fit();
}

unsigned paletteCode(VoxelMap::Block& block, float value) {
  const auto it = std::find(block.palette.begin(), block.palette.end(), value);
  if (it != block.palette.end()) return unsigned(it - block.palette.begin());
  block.palette.push_back(value);
  return unsigned(block.palette.size() - 1);
}

void setLogOdds(VoxelMap::Block& block, int offset, float value) {
  const bool listed = !block.values && std::find(block.palette.begin(), block.palette.end(), value) != block.palette.end();
  if (listed || makeRoom(block, 1)) {
    setCode(block, offset, paletteCode(block, value));
  } else {
    (*block.values)[std::size_t(offset)] = value;
  }
}

}  // namespace rangemap::detail

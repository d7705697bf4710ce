#include <rangemap/maps/VoxelMap.h>

#include "BlockPalette.h"
#include "BlockPool.h"
#include "PackedVoxelIndex.h"
#include "ThreadArena.h"
#include "VoxelMapLayout.h"
#include "VoxelUpdateSet.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>

// Storage and the occupancy update rule; ray casting is in RayCastInsertion.cpp, queries in
// VoxelMapQueries.cpp, projective insertion in ProjectiveInsertion.cpp.

namespace rangemap {

using detail::capacityOf;
using detail::Codes;
using detail::compactPalette;
using detail::decodedCodes;
using detail::encodeCodes;
using detail::kPaletteSize;
using detail::packVoxelIndex;
using detail::paletteCode;
using detail::setLogOdds;
using detail::toPlainValues;
using detail::unpackVoxelIndex;

VoxelMap::VoxelMap(const VoxelMapOptions& options, const Eigen::Vector3d& map_origin)
    : options_(options),
      map_origin_(map_origin),
      inv_resolution_(1.0 / options.occupancy.resolution),
      pool_(std::make_shared<detail::BlockPool>()) {
  const OccupancyOptions& o = options_.occupancy;
  o.validate();
  hit_ = logOdds(o.prob_hit);
  miss_ = logOdds(o.prob_miss);
  clamp_min_ = logOdds(o.clamp_min);
  clamp_max_ = logOdds(o.clamp_max);
  occupied_log_odds_ = logOdds(o.occupancy_threshold);
}

std::uint64_t VoxelMap::blockKey(const VoxelIndex& index) {
  return packVoxelIndex(VoxelIndex(index.x() >> kBlockBits, index.y() >> kBlockBits, index.z() >> kBlockBits));
}

VoxelMap VoxelMap::snapshot() {
  VoxelMap copy(options_, map_origin_);
  copy.blocks_ = blocks_;
  copy.known_blocks_ = known_blocks_;
  // Every block now has an older epoch than both maps: either copies it before writing it.
  ++epoch_;
  copy.epoch_ = epoch_;
  last_key_ = ~std::uint64_t{0};  // the cached block may now be shared
  last_block_ = nullptr;
  return copy;
}

namespace {

/// A private copy of a block shared with a snapshot.
void copyBlockInto(const VoxelMap::Block& from, VoxelMap::Block& to) {
  to.code_bits = from.code_bits;
  if (from.codes) {
    const std::size_t bytes = std::size_t(VoxelMap::kBlockVoxels / 8 * from.code_bits);
    to.codes = std::make_unique<std::uint8_t[]>(bytes);
    std::copy_n(from.codes.get(), bytes, to.codes.get());
  }
  to.palette = from.palette;
  if (from.values) to.values = std::make_unique<std::array<float, VoxelMap::kBlockVoxels>>(*from.values);
  to.known = from.known;
  if (from.hit_counts) to.hit_counts = std::make_unique<std::array<std::uint16_t, VoxelMap::kBlockVoxels>>(*from.hit_counts);
  if (from.colours) to.colours = std::make_unique<std::array<RGB8, VoxelMap::kBlockVoxels>>(*from.colours);
}

void markKnown(VoxelMap::Block& block, int offset) {
  block.known[std::size_t(offset >> 6)] |= std::uint64_t{1} << (offset & 63);
}

/// A block's hit count or colour at `offset`, their array allocated on first use.
std::uint16_t& hitCountAt(VoxelMap::Block& block, int offset) {
  if (!block.hit_counts) block.hit_counts = std::make_unique<std::array<std::uint16_t, VoxelMap::kBlockVoxels>>();
  return (*block.hit_counts)[std::size_t(offset)];
}
RGB8& colourAt(VoxelMap::Block& block, int offset) {
  if (!block.colours) block.colours = std::make_unique<std::array<RGB8, VoxelMap::kBlockVoxels>>();
  return (*block.colours)[std::size_t(offset)];
}

}  // namespace

std::size_t VoxelMap::Block::heapBytes() const {
  return std::size_t(kBlockVoxels / 8 * code_bits) + palette.capacity() * sizeof(float) + (values ? sizeof(*values) : 0) + (hit_counts ? sizeof(*hit_counts) : 0) +
         (colours ? sizeof(*colours) : 0);
}

bool VoxelMap::Block::anyKnown() const {
  return std::any_of(known.begin(), known.end(), [](std::uint64_t w) { return w != 0; });
}

int VoxelMap::Block::knownCount() const {
  int n = 0;
  for (const std::uint64_t w : known) n += __builtin_popcountll(w);
  return n;
}

VoxelMap::Block& VoxelMap::blockAt(std::uint64_t key) {
  if (!pool_) pool_ = std::make_shared<detail::BlockPool>();  // a map moved from and used again
  BlockSlot& slot = blocks_[key];
  if (!slot.block) {
    slot.block = std::allocate_shared<Block>(detail::PoolAllocator<Block>(pool_));
    slot.epoch = epoch_;
    known_blocks_.add(unpackVoxelIndex(key));
  } else if (slot.epoch != epoch_) {
    auto own = std::allocate_shared<Block>(detail::PoolAllocator<Block>(pool_));
    copyBlockInto(*slot.block, *own);
    slot = {std::move(own), epoch_};
  }
  return *slot;
}

VoxelMap::Block& VoxelMap::touch(const VoxelIndex& index) {
  const std::uint64_t key = blockKey(index);
  if (key != last_key_) {
    last_block_ = &blockAt(key);
    last_key_ = key;
  }
  return *last_block_;
}

void VoxelMap::restoreVoxel(const VoxelIndex& index, float log_odds, std::uint16_t hit_count, const std::optional<RGB8>& colour) {
  Block& block = touch(index);
  const int offset = detail::localOffset(index);
  markKnown(block, offset);
  setLogOdds(block, offset, log_odds);
  if (hit_count > 0 || block.hit_counts) hitCountAt(block, offset) = hit_count;
  if (colour) colourAt(block, offset) = *colour;
}

void VoxelMap::applyFree(Block& block, int offset) const {
  markKnown(block, offset);
  setLogOdds(block, offset, std::max(clamp_min_, block.logOdds(offset) + miss_));
}

void VoxelMap::applyFreeBits(Block& block, const std::uint64_t* words) const {
  // A miss adds at most one value per value held: a palette of up to half of kPaletteSize
  // values cannot overflow in one pass.
  if (!block.values && block.palette.size() > kPaletteSize / 2) compactPalette(block, 0);
  if (!block.values && block.palette.size() > kPaletteSize / 2) toPlainValues(block);
  if (!block.values) return applyFreeBitsInPalette(block, words);
  for (std::size_t w = 0; w < block.known.size(); ++w) {
    std::uint64_t bits = words[w];
    block.known[w] |= bits;
    float* l = block.values->data() + 64 * w;
    if (bits == ~std::uint64_t{0}) {  // common near the sensor: a loop the compiler vectorises
      for (int i = 0; i < 64; ++i) l[i] = std::max(clamp_min_, l[i] + miss_);
      continue;
    }
    for (; bits; bits &= bits - 1) {
      float& v = l[__builtin_ctzll(bits)];
      v = std::max(clamp_min_, v + miss_);
    }
  }
}

namespace {

/// A miss pass over a block's palette codes: each code's successor is looked up once per block
/// and scan.
struct MissPass {
  static constexpr std::uint16_t kNotYet = 0xffff;
  /// A code of kBits bits times this fills 64 bits with it.
  template <int kBits>
  static constexpr std::uint64_t kRepeat = ~std::uint64_t{0} / ((std::uint64_t{1} << kBits) - 1u);
  VoxelMap::Block& block;
  const std::uint64_t* words;
  float miss, clamp_min;
  std::array<std::uint16_t, kPaletteSize> after_miss;

  /// The code a voxel of `code` takes after a miss; kNotYet when that value is new and the
  /// palette is full at `capacity` (the codes must widen first).
  std::uint16_t successor(unsigned code, std::size_t capacity) {
    std::uint16_t& next = after_miss[code];
    if (next != kNotYet) return next;
    const float v = std::max(clamp_min, block.palette[code] + miss);
    const auto it = std::find(block.palette.begin(), block.palette.end(), v);
    if (it == block.palette.end() && block.palette.size() == capacity) return kNotYet;
    next = std::uint16_t(paletteCode(block, v));
    return next;
  }

  /// A whole word of misses over 64 voxels of one code (free space seen in every scan): the
  /// successor is written to all 64 at once. False when the codes differ or the palette is full.
  template <int kBits>
  bool missUniformWord(int w) {
    std::uint8_t* word_codes = block.codes.get() + std::size_t(w) * 8 * kBits;  // 64 codes
    const std::uint64_t first = word_codes[0] & ((1u << kBits) - 1u);
    const std::uint64_t repeated = first * kRepeat<kBits>;
    for (int k = 0; k < kBits; ++k) {
      std::uint64_t eight;
      std::memcpy(&eight, word_codes + 8 * k, 8);
      if (eight != repeated) return false;
    }
    const std::uint16_t next = successor(unsigned(first), capacityOf(kBits));
    if (next == kNotYet) return false;
    const std::uint64_t filled = next * kRepeat<kBits>;
    for (int k = 0; k < kBits; ++k) std::memcpy(word_codes + 8 * k, &filled, 8);
    return true;
  }

  /// Updates the voxels from `from` on with codes of `kBits` bits; returns where a new value
  /// found the palette full (the codes must widen first), or kBlockVoxels when done.
  template <int kBits>
  int run(int from) {
    constexpr unsigned kMask = (1u << kBits) - 1u;
    std::uint8_t* codes = block.codes.get();
    for (int w = from >> 6; w < VoxelMap::kBlockVoxels / 64; ++w) {
      std::uint64_t bits = words[w];
      if (w == from >> 6) bits &= ~std::uint64_t{0} << (from & 63);
      if (bits == ~std::uint64_t{0} && missUniformWord<kBits>(w)) continue;
      for (; bits; bits &= bits - 1) {
        const int i = 64 * w + __builtin_ctzll(bits);
        const unsigned bit = unsigned(i) * kBits;
        std::uint8_t& byte = codes[bit >> 3];
        const unsigned code = unsigned(byte >> (bit & 7u)) & kMask;
        const std::uint16_t next = successor(code, capacityOf(kBits));
        if (next == kNotYet) return i;
        byte = std::uint8_t((byte & ~(kMask << (bit & 7u))) | (unsigned(next) << (bit & 7u)));
      }
    }
    return VoxelMap::kBlockVoxels;
  }
};

}  // namespace

void VoxelMap::applyFreeBitsInPalette(Block& block, const std::uint64_t* words) const {
  // Dead values are compacted away only when the palette is full; otherwise the codes widen
  // as the pass needs (widening keeps the codes' meaning, so the pass goes on where it was).
  if (block.palette.size() == capacityOf(block.code_bits)) compactPalette(block, 1);
  MissPass pass{block, words, miss_, clamp_min_, {}};
  std::fill_n(pass.after_miss.begin(), block.palette.size(), MissPass::kNotYet);
  for (std::size_t w = 0; w < block.known.size(); ++w) block.known[w] |= words[w];
  int from = 0;
  while (from < kBlockVoxels) {
    if (block.code_bits == 0) encodeCodes(block, Codes{}, 1);
    switch (block.code_bits) {
      case 1: from = pass.run<1>(from); break;
      case 2: from = pass.run<2>(from); break;
      case 4: from = pass.run<4>(from); break;
      default: from = pass.run<8>(from); break;
    }
    if (from < kBlockVoxels) encodeCodes(block, decodedCodes(block), 2 * block.code_bits);
  }
}

void VoxelMap::applyHit(Block& block, int offset, float update) const {
  markKnown(block, offset);
  setLogOdds(block, offset, std::clamp(block.logOdds(offset) + update, clamp_min_, clamp_max_));
  if (!(update > 0)) return;
  std::uint16_t& n = hitCountAt(block, offset);
  if (n < 65535) ++n;
}

void VoxelMap::applyUpdates(const detail::VoxelUpdateSet& updates, const std::function<float(const VoxelIndex&)>& hit_update) {
  // The bit sets' blocks are the map's blocks: look each up once (serially: the hash map is not
  // thread-safe), then update them in parallel. A voxel is never both free and occupied here.
  if (const detail::BlockBitSet* free = updates.freeBits()) {
    const detail::BlockBitSet& occupied = *updates.occupiedBits();
    std::vector<std::pair<std::size_t, Block*>> work;
    for (std::size_t b = 0; b < free->blockCount(); ++b) {
      if (free->blockEmpty(b) && occupied.blockEmpty(b)) continue;
        work.emplace_back(b, &blockAt(packVoxelIndex(free->blockCoordinates(b))));
    }
    detail::parallelFor(options_.threads, work.size(), 8, [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t k = range.begin(); k != range.end(); ++k) {
        const std::size_t b = work[k].first;
        Block* block = work[k].second;  // not a structured binding: clang-tidy (clang 14) cannot capture one
        applyFreeBits(*block, free->blockWords(b));
        const VoxelIndex base = free->blockCoordinates(b) * kBlockSize;
        detail::forEachBit(occupied.blockWords(b), [&](int i) {
          applyHit(*block, i, hit_update(base + detail::BlockBitSet::localVoxel(i)));
        });
      }
    });
  }
  updates.forEachListedFree([&](const VoxelIndex& v) { applyFree(touch(v), detail::localOffset(v)); });
  updates.forEachListedOccupied([&](const VoxelIndex& v) { applyHit(touch(v), detail::localOffset(v), hit_update(v)); });
}

void VoxelMap::eraseBlocks(const std::unordered_set<std::uint64_t>& keys) {
  for (const std::uint64_t key : keys) blocks_.erase(key);
  known_blocks_ = KeyBox{};
  for (const auto& [key, slot] : blocks_) known_blocks_.add(unpackVoxelIndex(key));
  last_key_ = ~std::uint64_t{0};
  last_block_ = nullptr;
}

void VoxelMap::fuseColours(const Scan& scan) {
  // Running mean over hits of each scan's mean colour in the voxel.
  std::unordered_map<std::uint64_t, std::pair<VoxelIndex, Eigen::Vector4d>> sums;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    VoxelIndex idx;
    if (!voxelIndexOf(scan.points[i], inv_resolution_, idx)) continue;
    const RGB8 c = scan.colours[i];
    auto& [index, sum] = sums.try_emplace(packVoxelIndex(idx), idx, Eigen::Vector4d::Zero()).first->second;
    sum += Eigen::Vector4d(c.r, c.g, c.b, 1.0);
  }
  for (const auto& [key, entry] : sums) fuseColour(entry.first, entry.second.head<3>() / entry.second.w());
}

void VoxelMap::fuseColour(const VoxelIndex& index, const Eigen::Vector3d& mean) {
  Block& block = touch(index);
  const int offset = detail::localOffset(index);
  if (!isOccupied(block, offset)) return;
  RGB8& colour = colourAt(block, offset);
  const double n = std::max<double>(1, block.hitCount(offset));
  const Eigen::Vector3d old(colour.r, colour.g, colour.b);
  const Eigen::Vector3d fused = (old * (n - 1) + mean) / n;
  colour = RGB8{std::uint8_t(std::lround(fused.x())), std::uint8_t(std::lround(fused.y())), std::uint8_t(std::lround(fused.z()))};
}

}  // namespace rangemap

#include <rangemap/maps/VoxelMap.h>

#include "PackedVoxelIndex.h"
#include "VoxelMapLayout.h"
#include "VoxelUpdateSet.h"

#include <algorithm>
#include <map>
#include <tuple>
#include <unordered_map>

// VoxelMap's recorded insertions: traceScan records what insertScan would apply, and
// applyScanUpdates applies such a record, in every block or in some only.

namespace rangemap {

using detail::packVoxelIndex;
using detail::unpackVoxelIndex;

namespace {

static_assert(std::tuple_size_v<decltype(ScanUpdates::Block::free)> == detail::BlockBitSet::kWordsPerBlock,
              "a recorded block holds the words of a map block");

void setBit(std::array<std::uint64_t, 8>& words, int i) { words[std::size_t(i >> 6)] |= std::uint64_t{1} << (i & 63); }

/// The colour sums of a scan's points by voxel, as fuseColours forms them.
std::vector<ScanUpdates::ColourSum> colourSums(const Scan& scan, double inv_resolution) {
  std::unordered_map<std::uint64_t, ScanUpdates::ColourSum> sums;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    VoxelIndex v;
    if (!voxelIndexOf(scan.points[i], inv_resolution, v)) continue;
    auto& s = sums.try_emplace(packVoxelIndex(v), ScanUpdates::ColourSum{v.x(), v.y(), v.z(), 0, 0, 0, 0}).first->second;
    s.r += scan.colours[i].r, s.g += scan.colours[i].g, s.b += scan.colours[i].b, ++s.points;
  }
  std::vector<ScanUpdates::ColourSum> out;
  out.reserve(sums.size());
  for (const auto& [key, s] : sums) out.push_back(s);
  return out;
}

}  // namespace

ScanUpdates VoxelMap::traceScan(const Scan& scan, InsertStats* stats) {
  ScanUpdates record;
  struct Recording {  // recording_ for this call only, also when it throws
    VoxelMap& map;
    ~Recording() { map.recording_ = nullptr; }
  } recording{*this};
  recording_ = &record;
  insertScan(scan, stats);
  return record;
}

void VoxelMap::recordUpdates(const detail::VoxelUpdateSet& updates, const std::function<float(const VoxelIndex&)>& hit_update,
                             bool plain_hits, const Scan& scan, ScanUpdates& out) const {
  std::map<std::uint64_t, ScanUpdates::Block> blocks;
  if (const detail::BlockBitSet* free = updates.freeBits()) {
    const detail::BlockBitSet& occupied = *updates.occupiedBits();
    for (std::size_t b = 0; b < free->blockCount(); ++b) {
      if (free->blockEmpty(b) && occupied.blockEmpty(b)) continue;
      ScanUpdates::Block& block = blocks[packVoxelIndex(free->blockCoordinates(b))];
      for (int w = 0; w < detail::BlockBitSet::kWordsPerBlock; ++w) block.free[std::size_t(w)] |= free->blockWords(b)[w], block.occupied[std::size_t(w)] |= occupied.blockWords(b)[w];
    }
  }
  updates.forEachListedFree([&](const VoxelIndex& v) { setBit(blocks[blockKey(v)].free, detail::localOffset(v)); });
  updates.forEachListedOccupied([&](const VoxelIndex& v) { setBit(blocks[blockKey(v)].occupied, detail::localOffset(v)); });
  if (options_.colour && scan.hasColours()) {
    out.colours = colourSums(scan, inv_resolution_);
    for (const ScanUpdates::ColourSum& c : out.colours) blocks[blockKey(VoxelIndex(c.x, c.y, c.z))];  // fusion touches them
  }
  out.blocks.reserve(blocks.size());
  for (auto& entry : blocks) {
    ScanUpdates::Block& block = entry.second;  // not a structured binding: clang-tidy (clang 14) cannot capture one
    block.key = entry.first;
    if (!plain_hits) {
      const VoxelIndex base = unpackVoxelIndex(block.key) * kBlockSize;
      detail::forEachBit(block.occupied.data(), [&](int i) { block.hits.push_back(hit_update(base + detail::BlockBitSet::localVoxel(i))); });
    }
    out.blocks.push_back(std::move(block));
  }
  out.free_updates = updates.freeCount();
  out.occupied_updates = updates.occupiedCount();
}

bool VoxelMap::applyScanUpdates(const ScanUpdates& updates, const std::unordered_set<std::uint64_t>* only) {
  auto inScope = [&](std::uint64_t key) { return !only || only->contains(key); };
  bool changed = false;
  for (const ScanUpdates::Block& b : updates.blocks) {
    const bool any = std::any_of(b.free.begin(), b.free.end(), [](std::uint64_t w) { return w != 0; }) ||
                     std::any_of(b.occupied.begin(), b.occupied.end(), [](std::uint64_t w) { return w != 0; });
    if (!any || !inScope(b.key)) continue;  // a block only colours reach is made by the fusion below, as in insertScan
    Block& block = blockAt(b.key);
    applyFreeBits(block, b.free.data());
    std::size_t k = 0;
    detail::forEachBit(b.occupied.data(), [&](int i) { applyHit(block, i, b.hits.empty() ? hit_ : b.hits[k++]); });
    changed = true;
  }
  for (const ScanUpdates::ColourSum& c : updates.colours) {
    const VoxelIndex v(c.x, c.y, c.z);
    if (inScope(blockKey(v))) fuseColour(v, Eigen::Vector3d(c.r, c.g, c.b) / double(c.points));
  }
  return changed;
}

}  // namespace rangemap

// The updates of one scan in the order the tree takes them (OctoMapScanUpdate::sortedCodes).
#include "OctoMapUpdate.h"

#include <rangemap/maps/Morton.h>
#include "ThreadArena.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <utility>

namespace rangemap::detail {

std::vector<std::uint64_t> OctoMapScanUpdate::sortedCodes(int threads) const {
  std::vector<std::uint64_t> codes;
  if (!voxels_) return codes;
  if (const BlockBitSet* free = voxels_->freeBits()) {
    const BlockBitSet& occupied = *voxels_->occupiedBits();
    // Non-empty blocks in Morton order (their voxels' codes share the block's high bits).
    std::vector<std::pair<std::uint64_t, std::size_t>> blocks;
    for (std::size_t b = 0; b < free->blockCount(); ++b) {
      if (free->blockEmpty(b) && occupied.blockEmpty(b)) continue;
      const Eigen::Vector3i c = free->blockCoordinates(b) * 8;
      blocks.emplace_back(mortonOf(unsigned(c.x()), unsigned(c.y()), unsigned(c.z())), b);
    }
    std::sort(blocks.begin(), blocks.end());
    codes.reserve(stats_.free_updates + stats_.occupied_updates);
    for (const auto& [base, b] : blocks) {
      // The block's bits re-indexed in Morton order, then read out in that order.
      std::uint64_t any[8] = {}, hit[8] = {};
      auto remap = [](const std::uint64_t* raster, std::uint64_t* morton) {
        for (int w = 0; w < 8; ++w) {
          for (std::uint64_t bits = raster[w]; bits; bits &= bits - 1) {
            const unsigned m = kRasterToMorton[unsigned(64 * w + __builtin_ctzll(bits))];
            morton[m >> 6] |= std::uint64_t{1} << (m & 63);
          }
        }
      };
      remap(free->blockWords(b), any);
      remap(occupied.blockWords(b), hit);
      for (int w = 0; w < 8; ++w) {
        for (std::uint64_t bits = any[w] | hit[w]; bits; bits &= bits - 1) {
          const unsigned m = unsigned(64 * w + __builtin_ctzll(bits));
          codes.push_back(((base | m) << 1) | ((hit[w] >> (m & 63)) & 1u));
        }
      }
    }
  }
  // Keys outside the box (or all, when the box was too large for bits) are rare: merge by sorting.
  bool listed = false;
  voxels_->forEachListedFree([&](const Eigen::Vector3i& v) {
    codes.push_back(mortonOf(unsigned(v.x()), unsigned(v.y()), unsigned(v.z())) << 1);
    listed = true;
  });
  voxels_->forEachListedOccupied([&](const Eigen::Vector3i& v) {
    codes.push_back((mortonOf(unsigned(v.x()), unsigned(v.y()), unsigned(v.z())) << 1) | 1u);
    listed = true;
  });
  if (listed) {
    inThreadArena(threads, [&] { tbb::parallel_sort(codes.begin(), codes.end()); });
  }
  return codes;
}

}  // namespace rangemap::detail

#include <rangemap/maps/OctreeTile.h>

#include "PackedVoxelIndex.h"

#include <rangemap/maps/Morton.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rangemap {
namespace {

constexpr int kKeyOffset = 1 << (OctreeTile::kTreeDepth - 1);  // OctoMap's key of voxel 0
constexpr int kKeyMax = (1 << OctreeTile::kTreeDepth) - 1;

void checkDepth(int depth) {
  if (depth < 0 || depth > OctreeTile::kMaxDepth) {
    throw std::invalid_argument("tile depth " + std::to_string(depth) + " is outside 0.." + std::to_string(OctreeTile::kMaxDepth));
  }
}

}  // namespace

std::optional<OctreeTile> OctreeTile::containing(const VoxelIndex& voxel, int depth) {
  const Eigen::Vector3i key = voxel.array() + kKeyOffset;
  if ((key.array() < 0).any() || (key.array() > kKeyMax).any()) return std::nullopt;
  const std::uint64_t leaf = detail::mortonOf(unsigned(key.x()), unsigned(key.y()), unsigned(key.z()));
  return OctreeTile{depth, leaf >> (3 * (kTreeDepth - depth))};
}

std::vector<OctreeTile> OctreeTile::overlapping(const KeyBox& voxels, int depth) {
  checkDepth(depth);
  std::vector<OctreeTile> out;
  if (voxels.empty()) return out;
  const KeyBox keys = KeyBox{voxels.lo.array() + kKeyOffset, voxels.hi.array() + kKeyOffset}.clampedTo(
      {VoxelIndex::Zero(), VoxelIndex::Constant(kKeyMax)});
  if (keys.empty()) return out;
  const int shift = kTreeDepth - depth;
  const Eigen::Vector3i lo = keys.lo.array() / (1 << shift), hi = keys.hi.array() / (1 << shift);
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) out.push_back({depth, detail::mortonOf(unsigned(x), unsigned(y), unsigned(z))});
    }
  }
  return out;
}

KeyBox OctreeTile::voxels() const {
  const int span = 1 << (kTreeDepth - depth);
  const std::uint64_t c = firstLeafCode();
  const VoxelIndex first(int(detail::compactBits3(c)), int(detail::compactBits3(c >> 1)), int(detail::compactBits3(c >> 2)));
  return {first.array() - kKeyOffset, first.array() - kKeyOffset + (span - 1)};
}

OctreeTileSet::OctreeTileSet(std::vector<OctreeTile> tiles) : tiles_(std::move(tiles)) {
  std::sort(tiles_.begin(), tiles_.end(), [](const OctreeTile& a, const OctreeTile& b) {
    return a.firstLeafCode() != b.firstLeafCode() ? a.firstLeafCode() < b.firstLeafCode() : a.depth < b.depth;
  });
  for (const OctreeTile& t : tiles_) {
    checkDepth(t.depth);
    if (std::find(depths_.begin(), depths_.end(), t.depth) == depths_.end()) depths_.push_back(t.depth);
  }
}

std::optional<OctreeTile> OctreeTileSet::tileOf(const VoxelIndex& voxel) const {
  for (int depth : depths_) {
    const std::optional<OctreeTile> t = OctreeTile::containing(voxel, depth);
    if (!t) return std::nullopt;
    const auto at = std::lower_bound(tiles_.begin(), tiles_.end(), *t, [](const OctreeTile& a, const OctreeTile& b) {
      return a.firstLeafCode() != b.firstLeafCode() ? a.firstLeafCode() < b.firstLeafCode() : a.depth < b.depth;
    });
    if (at != tiles_.end() && *at == *t) return t;
  }
  return std::nullopt;
}

bool OctreeTileSet::contains(const VoxelIndex& voxel) const { return tileOf(voxel).has_value(); }

void keepOnlyTiles(ScanUpdates& updates, const OctreeTileSet& tiles) {
  constexpr int kBlockSize = 8;
  std::erase_if(updates.blocks, [&](const ScanUpdates::Block& b) {
    return !tiles.contains(detail::unpackVoxelIndex(b.key) * kBlockSize);
  });
  std::erase_if(updates.colours, [&](const ScanUpdates::ColourSum& c) { return !tiles.contains(VoxelIndex(c.x, c.y, c.z)); });
}

void keepOnlyTiles(OctreeScanUpdates& updates, const OctreeTileSet& tiles) {
  constexpr int kBlockLeafBits = 9;  // a recorded block is the node of 8×8×8 leaves
  std::erase_if(updates.blocks, [&](const OctreeScanUpdates::Block& b) {
    const std::uint64_t leaf = b.key << kBlockLeafBits;
    const VoxelIndex first(int(detail::compactBits3(leaf)), int(detail::compactBits3(leaf >> 1)), int(detail::compactBits3(leaf >> 2)));
    return !tiles.contains(first.array() - kKeyOffset);
  });
}

}  // namespace rangemap

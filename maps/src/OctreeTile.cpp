#include <rangemap/maps/OctreeTile.h>

#include "PackedVoxelIndex.h"

#include <rangemap/maps/Morton.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rangemap {
namespace {

constexpr int kKeyOffset = 1 << (OctreeTile::kTreeDepth - 1);  // OctoMap's key of voxel 0
constexpr int kKeyMax = (1 << OctreeTile::kTreeDepth) - 1;

/// Depth-first order; a tile before its descendants.
bool inTreeOrder(const OctreeTile& a, const OctreeTile& b) {
  return a.firstLeafCode() != b.firstLeafCode() ? a.firstLeafCode() < b.firstLeafCode() : a.depth < b.depth;
}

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

KeyBox rayReach(const Eigen::Vector3d& origin, Eigen::Vector3d end, double resolution, double max_range, double band) {
  const double length = (end - origin).norm();
  if (!std::isfinite(length)) return {};
  if (max_range > 0 && length > max_range) end = origin + (end - origin) * (max_range / length);
  if (band > 0 && length > 0) end += (end - origin) * (band / length);
  const int margin = 1 + (band > 0 ? int(std::ceil(band / resolution)) : 0);
  const Eigen::Array3d a = (origin / resolution).array().floor(), b = (end / resolution).array().floor();
  // Clamped well outside OctoMap's keys before the cast: far points must not overflow an int.
  const Eigen::Array3d lo = a.min(b).max(-2.0 * kKeyOffset) - margin, hi = a.max(b).min(2.0 * kKeyOffset) + margin;
  return {lo.cast<int>().matrix(), hi.cast<int>().matrix()};
}

OctreeTileSet::OctreeTileSet(std::vector<OctreeTile> tiles) : tiles_(std::move(tiles)) {
  std::sort(tiles_.begin(), tiles_.end(), inTreeOrder);
  for (const OctreeTile& t : tiles_) {
    checkDepth(t.depth);
    if (std::find(depths_.begin(), depths_.end(), t.depth) == depths_.end()) depths_.push_back(t.depth);
  }
}

std::optional<OctreeTile> OctreeTileSet::tileOf(const VoxelIndex& voxel) const {
  for (int depth : depths_) {
    const std::optional<OctreeTile> t = OctreeTile::containing(voxel, depth);
    if (!t) return std::nullopt;
    const auto at = std::lower_bound(tiles_.begin(), tiles_.end(), *t, inTreeOrder);
    if (at != tiles_.end() && *at == *t) return t;
  }
  return std::nullopt;
}

bool OctreeTileSet::contains(const VoxelIndex& voxel) const { return tileOf(voxel).has_value(); }

bool OctreeTileSet::overlaps(const KeyBox& voxels) const {
  if (voxels.empty()) return false;
  constexpr long kEnumerateAtMost = 64;  // tiles of a box worth looking up one by one
  for (int depth : depths_) {
    const int shift = OctreeTile::kTreeDepth - depth;
    const KeyBox keys = KeyBox{voxels.lo.array() + kKeyOffset, voxels.hi.array() + kKeyOffset}.clampedTo(
        {VoxelIndex::Zero(), VoxelIndex::Constant(kKeyMax)});
    if (keys.empty()) return false;
    const Eigen::Array3i lo = keys.lo.array() / (1 << shift), hi = keys.hi.array() / (1 << shift);
    const Eigen::Array3i n = hi - lo + 1;
    if (long(n.x()) * n.y() * n.z() > kEnumerateAtMost) {
      if (std::any_of(tiles_.begin(), tiles_.end(), [&](const OctreeTile& t) { return t.depth == depth && t.voxels().overlaps(voxels); })) return true;
      continue;
    }
    for (int z = lo.z(); z <= hi.z(); ++z) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const OctreeTile t{depth, detail::mortonOf(unsigned(x), unsigned(y), unsigned(z))};
          if (std::binary_search(tiles_.begin(), tiles_.end(), t, inTreeOrder)) return true;
        }
      }
    }
  }
  return false;
}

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

Scan raysReaching(const Scan& scan, const OctreeTileSet& tiles, double resolution, double max_range, double band_per_sigma) {
  Scan out;
  out.origin = scan.origin;
  const Eigen::Vector3d o = scan.origin.cast<double>();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double band = scan.hasSigmas() ? band_per_sigma * double(scan.sigmas[i]) : 0.0;
    if (!tiles.overlaps(rayReach(o, scan.points[i].cast<double>(), resolution, max_range, band))) continue;
    out.points.push_back(scan.points[i]);
    if (scan.hasColours()) out.colours.push_back(scan.colours[i]);
    if (scan.hasSigmas()) out.sigmas.push_back(scan.sigmas[i]);
  }
  for (const Eigen::Vector3f& end : scan.free_ends) {
    if (tiles.overlaps(rayReach(o, end.cast<double>(), resolution, max_range))) out.free_ends.push_back(end);
  }
  return out;
}

}  // namespace rangemap

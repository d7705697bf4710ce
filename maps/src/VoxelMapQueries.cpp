#include <rangemap/maps/VoxelMap.h>

#include "BlockBitSet.h"
#include "PackedVoxelIndex.h"
#include "VoxelMapLayout.h"

#include <rangemap/maps/VoxelWalk.h>

#include <algorithm>
#include <cmath>

// VoxelMap's queries: the OccupancyMap contract, voxel and block access, sizes.

namespace rangemap {

using detail::unpackVoxelIndex;

std::optional<Voxel> VoxelMap::voxel(const VoxelIndex& index) const {
  const auto it = blocks_.find(blockKey(index));
  if (it == blocks_.end()) return std::nullopt;
  const int offset = detail::localOffset(index);
  if (!it->second->isKnown(offset)) return std::nullopt;
  return it->second->voxel(offset);
}

std::optional<RGB8> VoxelMap::colourOf(const VoxelIndex& index) const {
  const auto it = blocks_.find(blockKey(index));
  if (it == blocks_.end() || !it->second->colours) return std::nullopt;
  const int offset = detail::localOffset(index);
  if (!it->second->isKnown(offset)) return std::nullopt;
  return (*it->second->colours)[std::size_t(offset)];
}

std::optional<VoxelIndex> VoxelMap::indexOf(const Eigen::Vector3d& p) const {
  VoxelIndex idx;
  if (!voxelIndexOf(p, inv_resolution_, idx)) return std::nullopt;
  return idx;
}

Eigen::Vector3d VoxelMap::centreOf(const VoxelIndex& index) const {
  return voxelCentre(index, resolution());
}

std::optional<double> VoxelMap::occupancyAt(const Eigen::Vector3d& p) const {
  const auto idx = indexOf(p);
  const std::optional<Voxel> v = idx ? voxel(*idx) : std::nullopt;
  if (!v) return std::nullopt;
  return probability(v->log_odds);
}

Occupancy VoxelMap::stateAt(const Eigen::Vector3d& p) const {
  const auto idx = indexOf(p);
  const std::optional<Voxel> v = idx ? voxel(*idx) : std::nullopt;
  if (!v) return Occupancy::unknown;
  return isOccupied(*v) ? Occupancy::occupied : Occupancy::free;
}

const VoxelMap::Block* VoxelMap::blockOf(const VoxelIndex& index) const {
  const auto it = blocks_.find(blockKey(index));
  return it == blocks_.end() ? nullptr : it->second.get();
}

KeyBox VoxelMap::knownBox() const {
  if (known_blocks_.empty()) return {};
  return {known_blocks_.lo * kBlockSize, known_blocks_.hi.array() * kBlockSize + (kBlockSize - 1)};
}

std::optional<Eigen::Vector3d> VoxelMap::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                                 double max_range_m) const {
  const auto io = indexOf(origin);
  const KeyBox known = knownBox();
  if (!io || known.empty() || !(direction.squaredNorm() > 0)) return std::nullopt;
  // No occupied voxel lies beyond the known blocks: the walk ends past their farthest corner.
  const double res = resolution();
  const Eigen::Vector3d lo = known.lo.cast<double>() * res, hi = (known.hi.cast<double>().array() + 1) * res;
  const double reach = (origin.cwiseMax(hi) - origin.cwiseMin(lo)).norm() + res;
  const double length = max_range_m > 0 ? std::min(max_range_m + res, reach) : reach;
  const Eigen::Vector3d dir = direction.normalized();
  const Eigen::Vector3d end = origin + dir * length;
  const auto ie = indexOf(end);
  if (!ie) return std::nullopt;
  const double max_squared = max_range_m * max_range_m;
  std::optional<Eigen::Vector3d> hit;
  bool first = true;
  walkVoxels(origin, end, res, *io, *ie, [&](const VoxelIndex& v) {
    const Eigen::Vector3d c = centreOf(v);
    // As OctoMap's castRay: the origin's voxel always counts, later ones while their centre is in range.
    if (!first && max_range_m > 0 && (c - origin).squaredNorm() > max_squared) return false;
    first = false;
    const std::optional<Voxel> vox = voxel(v);
    if (vox && isOccupied(*vox)) {
      hit = c;
      return false;
    }
    return true;
  });
  return hit;
}

void VoxelMap::forEachOccupiedInBox(const Eigen::AlignedBox3d& box, const std::function<void(const OccupiedCell&)>& visit) const {
  if (box.isEmpty() || blocks_.empty()) return;
  const double res = resolution(), h = res / 2;
  auto visitBlock = [&](const VoxelIndex& first, const Block& block) {
    for (int i = 0; i < kBlockVoxels; ++i) {
      if (!isOccupied(block, i)) continue;
      const Eigen::Vector3d c = centreOf(first + detail::BlockBitSet::localVoxel(i));
      if ((c.array() + h < box.min().array()).any() || (c.array() - h > box.max().array()).any()) continue;
      visit({c, res, probability(block.logOdds(i))});
    }
  };
  // The blocks the box overlaps (a voxel touching the box's faces counts): looked up one by one
  // when there are fewer of them than allocated blocks, else every block is tested.
  const Eigen::Array3d scaled_lo = (box.min().array() - h) * inv_resolution_ / kBlockSize;
  const Eigen::Array3d scaled_hi = (box.max().array() + h) * inv_resolution_ / kBlockSize;
  const double limit = double(1 << (20 - kBlockBits));
  const KeyBox blocks{scaled_lo.max(-limit).floor().cast<int>().matrix(), scaled_hi.min(limit).floor().cast<int>().matrix()};
  if (blocks.empty()) return;
  const Eigen::Array3d extent = (blocks.hi - blocks.lo).cast<double>().array() + 1;
  if (extent.prod() < double(blocks_.size())) {
    for (int z = blocks.lo.z(); z <= blocks.hi.z(); ++z) {
      for (int y = blocks.lo.y(); y <= blocks.hi.y(); ++y) {
        for (int x = blocks.lo.x(); x <= blocks.hi.x(); ++x) {
          const auto it = blocks_.find(detail::packVoxelIndex(VoxelIndex(x, y, z)));
          if (it != blocks_.end()) visitBlock(VoxelIndex(x, y, z) * kBlockSize, *it->second);
        }
      }
    }
    return;
  }
  for (const auto& [key, block] : blocks_) {
    const VoxelIndex b = unpackVoxelIndex(key);
    if (blocks.contains(b)) visitBlock(b * kBlockSize, *block);
  }
}

void VoxelMap::forEachKnownVoxel(const std::function<void(const VoxelIndex&, const Voxel&)>& visit) const {
  for (const auto& entry : blocks_) {  // not a structured binding: clang 14 cannot capture one
    const VoxelIndex base = unpackVoxelIndex(entry.first) * kBlockSize;
    const Block& block = *entry.second;
    detail::forEachBit(block.known.data(), [&](int i) { visit(base + detail::BlockBitSet::localVoxel(i), block.voxel(i)); });
  }
}

void VoxelMap::forEachBlock(const std::function<void(const VoxelIndex&, const Block&)>& visit) const {
  for (const auto& [key, block] : blocks_) visit(unpackVoxelIndex(key) * kBlockSize, *block);
}

std::size_t VoxelMap::knownVoxelCount() const {
  std::size_t n = 0;
  for (const auto& [key, block] : blocks_) n += static_cast<std::size_t>(block->knownCount());
  return n;
}

std::size_t VoxelMap::memoryUsage() const {
  // Blocks, their palettes, hit counts and colours, plus the hash map's buckets and nodes (key,
  // pointer, next link).
  std::size_t extras = 0;
  for (const auto& [key, block] : blocks_) extras += block->heapBytes();
  return blocks_.size() * (sizeof(Block) + sizeof(std::uint64_t) + 2 * sizeof(void*)) +
         blocks_.bucket_count() * sizeof(void*) + extras;
}

}  // namespace rangemap

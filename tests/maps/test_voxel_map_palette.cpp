// A voxel map's blocks keep their log-odds as codes into a palette of distinct values, and as
// plain floats once a block holds too many: whichever way a block stores them, every voxel must
// hold what OctoMap's own update rule gives for the same updates.

#include "PackedVoxelIndex.h"

#include <OctoMapClouds.h>
#include <SyntheticScenes.h>
#include <rangemap/maps/VoxelMap.h>

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <random>

using namespace rangemap;

namespace {

constexpr double kResolution = 0.1;
constexpr int kBlocksPerAxis = 2;  // the updates fall into 2×2×2 blocks around the origin

VoxelMapOptions options() {
  VoxelMapOptions o;
  o.occupancy.resolution = kResolution;
  return o;
}

/// OctoMap's tree with the voxel map's probabilities and clamps.
octomap::OcTree referenceTree(const VoxelMap& map) {
  const OccupancyOptions& o = map.occupancyOptions();
  octomap::OcTree tree(kResolution);
  tree.setProbHit(o.prob_hit), tree.setProbMiss(o.prob_miss);
  tree.setClampingThresMin(o.clamp_min), tree.setClampingThresMax(o.clamp_max);
  tree.setOccupancyThres(o.occupancy_threshold);
  return tree;
}

octomap::OcTreeKey keyOf(const VoxelIndex& v) {
  return {octomap::key_type(v.x() + 32768), octomap::key_type(v.y() + 32768), octomap::key_type(v.z() + 32768)};
}

VoxelIndex voxelOf(const ScanUpdates::Block& block, int offset) {
  return detail::unpackVoxelIndex(block.key) * VoxelMap::kBlockSize + VoxelIndex(offset & 7, (offset >> 3) & 7, offset >> 6);
}

/// One scan's worth of random updates: each voxel free with probability `p_free`, else occupied
/// with `p_hit`, the occupied ones' updates drawn by `hit_of`.
template <class HitOf>
ScanUpdates randomUpdates(std::mt19937& rng, double p_free, double p_hit, HitOf&& hit_of) {
  std::bernoulli_distribution free(p_free), hit(p_hit);
  ScanUpdates out;
  for (int z = -1; z < kBlocksPerAxis - 1; ++z) {
    for (int y = -1; y < kBlocksPerAxis - 1; ++y) {
      for (int x = -1; x < kBlocksPerAxis - 1; ++x) {
        ScanUpdates::Block block;
        block.key = detail::packVoxelIndex(VoxelIndex(x, y, z));
        for (int i = 0; i < VoxelMap::kBlockVoxels; ++i) {
          const std::uint64_t bit = std::uint64_t{1} << (i & 63);
          if (free(rng)) {
            block.free[std::size_t(i >> 6)] |= bit;
          } else if (hit(rng)) {
            block.occupied[std::size_t(i >> 6)] |= bit;
            block.hits.push_back(hit_of(rng));
          }
        }
        out.blocks.push_back(std::move(block));
      }
    }
  }
  std::sort(out.blocks.begin(), out.blocks.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  return out;
}

/// The same updates through OctoMap's updateNode, which adds and clamps as its insertion does.
void applyToReference(const ScanUpdates& updates, float miss, octomap::OcTree& tree) {
  for (const ScanUpdates::Block& block : updates.blocks) {
    std::size_t k = 0;
    for (int i = 0; i < VoxelMap::kBlockVoxels; ++i) {
      const std::uint64_t bit = std::uint64_t{1} << (i & 63);
      if (block.free[std::size_t(i >> 6)] & bit) tree.updateNode(keyOf(voxelOf(block, i)), miss);
      if (block.occupied[std::size_t(i >> 6)] & bit) tree.updateNode(keyOf(voxelOf(block, i)), block.hits[k++]);
    }
  }
}

struct BlockModes {
  int palette = 0, plain = 0;
};

/// Checks every voxel against the reference tree; returns how the map's blocks store log-odds.
BlockModes expectSameAsReference(const VoxelMap& map, const octomap::OcTree& tree) {
  BlockModes modes;
  std::size_t known = 0;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) {
    ++(block.values ? modes.plain : modes.palette);
    EXPECT_LE(block.palette.size(), std::size_t(VoxelMap::kPaletteSize));
    for (int i = 0; i < VoxelMap::kBlockVoxels; ++i) {
      const VoxelIndex v = first + VoxelIndex(i & 7, (i >> 3) & 7, i >> 6);
      const octomap::OcTreeNode* node = tree.search(keyOf(v));
      ASSERT_EQ(block.isKnown(i), node != nullptr) << v.transpose();
      if (!node) continue;
      ++known;
      ASSERT_EQ(block.logOdds(i), node->getLogOdds()) << "voxel " << v.transpose();
    }
  });
  EXPECT_EQ(known, map.knownVoxelCount());
  return modes;
}

}  // namespace

// 300 scans of mostly free space, each scan's hits of a value of its own: every scan brings new
// values, which misses soon take down to the clamp, so the palettes fill with values no voxel
// holds any more and are compacted, while each block keeps few live values and its palette.
TEST(VoxelMapPalette, PalettesFullOfDeadValuesAreCompacted) {
  VoxelMap map(options());
  octomap::OcTree tree = referenceTree(map);
  const float miss = float(logOdds(map.occupancyOptions().prob_miss));
  std::mt19937 rng(7);
  for (int scan = 0; scan < 300; ++scan) {
    const float hit = 0.5f + 0.001f * float(scan);
    const ScanUpdates updates = randomUpdates(rng, 0.85, 0.3, [&](std::mt19937&) { return hit; });
    map.applyScanUpdates(updates);
    applyToReference(updates, miss, tree);
  }
  const BlockModes modes = expectSameAsReference(map, tree);
  EXPECT_EQ(modes.palette, kBlocksPerAxis * kBlocksPerAxis * kBlocksPerAxis);
  EXPECT_EQ(modes.plain, 0);
}

// Hits of many values (as range_uncertainty bands give): the blocks outgrow their palettes, go
// over to plain floats on the way, and keep every value exactly.
TEST(VoxelMapPalette, ManyDistinctValuesGoOverToPlainFloatsExactly) {
  VoxelMap map(options());
  octomap::OcTree tree = referenceTree(map);
  const float miss = float(logOdds(map.occupancyOptions().prob_miss));
  std::uniform_real_distribution<float> band(0.05f, 0.85f);
  std::mt19937 rng(11);
  BlockModes early;
  for (int scan = 0; scan < 40; ++scan) {
    const ScanUpdates updates = randomUpdates(rng, 0.4, 0.2, band);
    map.applyScanUpdates(updates);
    applyToReference(updates, miss, tree);
    if (scan == 0) early = expectSameAsReference(map, tree);
  }
  EXPECT_EQ(early.plain, 0) << "one scan's values fit a palette";
  const BlockModes modes = expectSameAsReference(map, tree);
  EXPECT_EQ(modes.plain, kBlocksPerAxis * kBlocksPerAxis * kBlocksPerAxis);
}

// A ray-cast room, scanned from a few places: the map's log-odds are OctoMap's for nearly all the
// voxels both mark (same end voxels; OctoMap's float walk differs on a few grazed free voxels,
// and the differences add up over the scans), and a
// block takes far less memory than 512 floats.
TEST(VoxelMapPalette, RoomScansTakeAThirdOfPlainFloats) {
  VoxelMap map(options());
  octomap::OcTree tree = referenceTree(map);
  for (int k = 0; k < 6; ++k) {
    const Scan scan = test::roomScan({0.3f + 0.2f * float(k), -0.2f, 1.2f}, 4.97f, 3.97f, 2.97f, 200, 70, 0.03f);
    map.insertScan(scan);
    tree.insertPointCloud(test::toOctomapCloud(scan), test::octomapOrigin(scan), -1, false, true);
  }
  std::size_t same = 0, both = 0;
  map.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    const octomap::OcTreeNode* node = tree.search(keyOf(v));
    if (!node) return;
    ++both;
    same += voxel.log_odds == node->getLogOdds();
  });
  EXPECT_GT(both, 10000u);
  EXPECT_GT(double(same) / double(both), 0.95);
  std::size_t bytes = 0, plain_bytes = 0, narrow = 0;
  map.forEachBlock([&](const VoxelIndex&, const VoxelMap::Block& block) {
    EXPECT_FALSE(block.values) << "a room's block holds few distinct values";
    narrow += block.code_bits <= 4;
    bytes += std::size_t(VoxelMap::kBlockVoxels / 8 * block.code_bits) + block.palette.capacity() * sizeof(float);
    plain_bytes += VoxelMap::kBlockVoxels * sizeof(float);
  });
  EXPECT_LT(bytes * 3, plain_bytes);
  EXPECT_GT(narrow * 4, map.blockCount() * 3) << "most blocks hold up to 16 distinct values, in codes of 4 bits or fewer";
}

// A snapshot keeps its values while the map's shared blocks change their palettes.
TEST(VoxelMapPalette, SnapshotsKeepTheirPalettes) {
  VoxelMap map(options());
  std::mt19937 rng(3);
  const float hit = float(logOdds(map.occupancyOptions().prob_hit));
  map.applyScanUpdates(randomUpdates(rng, 0.5, 0.3, [&](std::mt19937&) { return hit; }));
  VoxelMap before = map.snapshot();
  std::map<std::tuple<int, int, int>, float> kept;
  before.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) { kept[{v.x(), v.y(), v.z()}] = voxel.log_odds; });
  std::uniform_real_distribution<float> band(0.05f, 0.85f);
  for (int scan = 0; scan < 20; ++scan) map.applyScanUpdates(randomUpdates(rng, 0.4, 0.2, band));
  std::size_t checked = 0;
  before.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    EXPECT_EQ(voxel.log_odds, kept.at({v.x(), v.y(), v.z()}));
    ++checked;
  });
  EXPECT_EQ(checked, kept.size());
  EXPECT_GT(checked, 1000u);
}

// toVoxelMap: an OctoMap tree (one read from .bt or .ot) as a voxel map that insertion continues.
#include <DataPaths.h>
#include <TumFrames.h>

#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/io/OctreeFiles.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <tuple>

using namespace rangemap;
namespace fs = std::filesystem;

namespace {

using LogOdds = std::map<std::tuple<int, int, int>, float>;

LogOdds logOddsOf(const VoxelMap& map) {
  LogOdds out;
  map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { out[{i.x(), i.y(), i.z()}] = v.log_odds; });
  return out;
}

VoxelMapOptions voxelOptions() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  return o;
}

}  // namespace

TEST(VoxelMapFromOctree, KeepsEveryLogOddsAndInsertionContinuesAsInTheOriginal) {
  const std::vector<Scan> scans = test::tumScans();
  VoxelMap original(voxelOptions());
  for (int k = 0; k < 5; ++k) original.insertScan(scans[std::size_t(k)]);
  VoxelMap restored = toVoxelMap(toOccupancyOctree(original), voxelOptions());
  ASSERT_EQ(logOddsOf(restored), logOddsOf(original)) << "pruned leaves expand back into their voxels";
  restored.forEachKnownVoxel([](const VoxelIndex&, const Voxel& v) { ASSERT_EQ(v.hit_count, 0); });
  for (int k = 5; k < 10; ++k) {
    original.insertScan(scans[std::size_t(k)]);
    restored.insertScan(scans[std::size_t(k)]);
  }
  EXPECT_EQ(logOddsOf(restored), logOddsOf(original)) << "clamping and updates continue exactly";
  EXPECT_GT(original.knownVoxelCount(), 10000u);
}

TEST(VoxelMapFromOctree, KeepsTheTreesOptionsOriginAndColours) {
  OctreeOptions o;
  o.occupancy.resolution = 0.1;
  o.occupancy.prob_hit = 0.8;
  ColourOctree tree(o, Eigen::Vector3d(100.5, -20.25, 3));
  Scan scan = test::tumScan(0, {1, 4, 0.05f});
  for (std::size_t i = 0; i < scan.size(); ++i) scan.colours.push_back(RGB8{200, std::uint8_t(i % 256), 7});
  tree.insertScan(scan);
  VoxelMapOptions coloured;
  coloured.colour = true;
  const VoxelMap map = toVoxelMap(tree, coloured);
  EXPECT_EQ(map.resolution(), 0.1);
  EXPECT_EQ(map.occupancyOptions().prob_hit, 0.8);
  EXPECT_EQ(map.mapOrigin(), Eigen::Vector3d(100.5, -20.25, 3));
  std::size_t checked = 0;
  VoxelIndex coloured_voxel = VoxelIndex::Zero();
  for (auto it = tree.octree().begin_leafs(), end = tree.octree().end_leafs(); it != end; ++it) {
    if (!tree.octree().isNodeOccupied(*it) || it.getDepth() != tree.octree().getTreeDepth()) continue;
    const auto index = map.indexOf(Eigen::Vector3d(it.getX(), it.getY(), it.getZ()));
    ASSERT_TRUE(index);
    const auto colour = map.colourOf(*index);
    ASSERT_TRUE(colour);
    EXPECT_EQ(colour->r, it->getColor().r);
    EXPECT_EQ(colour->g, it->getColor().g);
    coloured_voxel = *index;
    ++checked;
  }
  EXPECT_GT(checked, 100u);
  const VoxelMap plain = toVoxelMap(tree);
  ASSERT_TRUE(plain.voxel(coloured_voxel));
  EXPECT_FALSE(plain.colourOf(coloured_voxel)) << "no colour unless asked";
}

TEST(VoxelMapFromOctree, RefusesTreesThatWouldExpandBeyondTheBound) {
  OccupancyOctree tree(OctreeOptions{});
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y)
      for (int z = 0; z < 2; ++z) tree.octree().setNodeValue(octomap::OcTreeKey(32768 + x, 32768 + y, 32768 + z), 2.0f);
  tree.octree().prune();
  ASSERT_EQ(tree.octree().getNumLeafNodes(), 1u) << "eight equal voxels prune into one leaf";
  EXPECT_EQ(toVoxelMap(tree, {}, 8).knownVoxelCount(), 8u);
  EXPECT_THROW(toVoxelMap(tree, {}, 7), std::length_error);
}

TEST(VoxelMapFromOctree, OctoMapsPublishedMapReadIntoAVoxelMap) {
  const fs::path path = test::sharedData("octomap_maps") / "fr_078_tidyup.bt";
  if (!fs::exists(path)) GTEST_SKIP() << "shared OctoMap map not found at " << path;
  const OccupancyOctree tree = io::readBt(path.string());
  const VoxelMap map = toVoxelMap(tree, voxelOptions());
  const octomap::OcTree& t = tree.octree();
  std::size_t voxels = 0, occupied_leaves = 0;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    const int n = 1 << (t.getTreeDepth() - it.getDepth());
    voxels += std::size_t(n) * std::size_t(n) * std::size_t(n);
    occupied_leaves += t.isNodeOccupied(*it);
    // The leaf's first and last voxels (its corners) carry its log-odds.
    const octomap::OcTreeKey k = it.getIndexKey();
    for (int corner : {0, n - 1}) {
      const VoxelIndex v = VoxelIndex(k[0] + corner, k[1] + corner, k[2] + corner).array() - 32768;
      const std::optional<Voxel> voxel = map.voxel(v);
      ASSERT_TRUE(voxel);
      ASSERT_EQ(voxel->log_odds, it->getLogOdds());
    }
  }
  EXPECT_EQ(map.knownVoxelCount(), voxels);
  EXPECT_EQ(occupied_leaves, 234303u) << "the count SOURCE.md gives";
  EXPECT_EQ(map.stateAt(Eigen::Vector3d(-5, 0, 1)), tree.stateAt(Eigen::Vector3d(-5, 0, 1)));
}

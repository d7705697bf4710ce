// Tiles of OctoMap's tree built on their own and merged give the whole map's .bt and .ot byte for
// byte: the fragments (btFragments, otFragments), their files, and mergeOctreeFragments.
#include <rangemap/files/FileError.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/OctreeTile.h>
#include <rangemap/maps/VoxelCloud.h>
#include <rangemap/maps/VoxelMap.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/OctreeTiles.h>

#include <SyntheticScenes.h>
#include <TestData.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace rangemap {
namespace {

using test::TempDir;

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

/// Long rays in every direction from four places in a 12 m × 9 m × 3 m room, at 10 cm.
std::vector<Scan> roomScans() {
  std::vector<Scan> scans;
  for (const Eigen::Vector3f& o : {Eigen::Vector3f(0.3f, 0.2f, 1.2f), Eigen::Vector3f(-3.1f, 2.4f, 1.5f), Eigen::Vector3f(4.2f, -3.3f, 0.8f),
                                  Eigen::Vector3f(-5.0f, -4.0f, 2.5f)}) {
    scans.push_back(test::roomScan(o, 6.0f, 4.5f, 3.0f, 180, 90));
  }
  return scans;
}

/// The tiles at `depth` that hold any block of the map, dealt into `groups` groups in turn.
std::vector<std::vector<OctreeTile>> tilesInGroups(const VoxelMap& map, int depth, int groups) {
  std::set<OctreeTile> tiles;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block&) { tiles.insert(*OctreeTile::containing(first, depth)); });
  std::vector<std::vector<OctreeTile>> out(static_cast<std::size_t>(groups));
  std::size_t i = 0;
  for (const OctreeTile& t : tiles) out[i++ % out.size()].push_back(t);
  return out;
}

/// Writes every fragment to a file of its own; returns their paths.
std::vector<std::string> saveFragments(const std::vector<io::OctreeFragment>& fragments, const TempDir& dir, const std::string& tag) {
  std::vector<std::string> paths;
  for (const io::OctreeFragment& f : fragments) {
    paths.push_back(dir.str(tag + "-" + std::to_string(f.tile.depth) + "-" + std::to_string(f.tile.code) + ".frag"));
    io::writeOctreeFragment(f, paths.back());
  }
  return paths;
}

VoxelMapOptions voxelOptions() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.1;
  return o;
}

TEST(OctreeTiles, VoxelMapTilesMergeIntoTheWholeMapsBtAndOt) {
  const TempDir dir;
  const std::vector<Scan> scans = roomScans();
  VoxelMap whole(voxelOptions());
  for (const Scan& s : scans) whole.insertScan(s);
  io::writeBt(whole, dir.str("whole.bt"));
  io::writeOt(toOccupancyOctree(whole), dir.str("whole.ot"));
  for (const int depth : {0, 6, 9, 11, 13}) {
    for (const int groups : {1, 3}) {
      std::vector<std::string> bt, ot;
      const auto grouped = tilesInGroups(whole, depth, groups);
      for (std::size_t g = 0; g < grouped.size(); ++g) {
        if (grouped[g].empty()) continue;
        const OctreeTileSet tiles(grouped[g]);
        VoxelMap part(voxelOptions());
        for (const Scan& s : scans) {
          ScanUpdates u = part.traceScan(s);
          keepOnlyTiles(u, tiles);
          part.applyScanUpdates(u);
        }
        const std::string tag = std::to_string(depth) + "-" + std::to_string(groups) + "-" + std::to_string(g);
        for (const std::string& p : saveFragments(io::btFragments(part, tiles), dir, "bt" + tag)) bt.push_back(p);
        for (const std::string& p : saveFragments(io::otFragments(toOccupancyOctree(part), tiles), dir, "ot" + tag)) ot.push_back(p);
      }
      io::mergeOctreeFragments(bt, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), dir.str("merged.bt"));
      io::mergeOctreeFragments(ot, io::OctreeFileFormat::ot, 0.1, Eigen::Vector3d::Zero(), dir.str("merged.ot"));
      EXPECT_EQ(bytesOf(dir.str("merged.bt")), bytesOf(dir.str("whole.bt"))) << "depth " << depth << ", " << groups << " groups";
      EXPECT_EQ(bytesOf(dir.str("merged.ot")), bytesOf(dir.str("whole.ot"))) << "depth " << depth << ", " << groups << " groups";
    }
  }
}

TEST(OctreeTiles, OctomapExactTilesMergeIntoTheWholeTreesBtAndOt) {
  const TempDir dir;
  const std::vector<Scan> scans = roomScans();
  const OctreeOptions options{voxelOptions().occupancy, false, 2};
  OccupancyOctree whole(options);
  for (const Scan& s : scans) whole.insertScan(s);
  io::writeBt(whole, dir.str("whole.bt"));
  io::writeOt(whole, dir.str("whole.ot"));
  VoxelMap blocks(voxelOptions());  // only to find the tiles
  for (const Scan& s : scans) blocks.insertScan(s);
  for (const int depth : {3, 10, 13}) {
    std::vector<std::string> bt, ot;
    const auto grouped = tilesInGroups(blocks, depth, 2);
    for (std::size_t g = 0; g < grouped.size(); ++g) {
      const OctreeTileSet tiles(grouped[g]);
      OccupancyOctree part(options);
      for (const Scan& s : scans) {
        OctreeScanUpdates u = part.traceScan(s);
        keepOnlyTiles(u, tiles);
        part.applyScanUpdates(u);
      }
      const std::string tag = std::to_string(depth) + "-" + std::to_string(g);
      for (const std::string& p : saveFragments(io::btFragments(part, tiles), dir, "bt" + tag)) bt.push_back(p);
      for (const std::string& p : saveFragments(io::otFragments(part, tiles), dir, "ot" + tag)) ot.push_back(p);
    }
    io::mergeOctreeFragments(bt, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), dir.str("merged.bt"));
    io::mergeOctreeFragments(ot, io::OctreeFileFormat::ot, 0.1, Eigen::Vector3d::Zero(), dir.str("merged.ot"));
    EXPECT_EQ(bytesOf(dir.str("merged.bt")), bytesOf(dir.str("whole.bt"))) << "depth " << depth;
    EXPECT_EQ(bytesOf(dir.str("merged.ot")), bytesOf(dir.str("whole.ot"))) << "depth " << depth;
  }
}

TEST(OctreeTiles, UniformTilesArePrunedAcrossTheirBorders) {
  // A 32-voxel cube of one log-odds is one leaf in OctoMap's pruned tree, four levels above the
  // voxels: its 64 tiles of depth 13 are each a leaf, and the merge must collapse them again.
  const TempDir dir;
  VoxelMap map(voxelOptions());
  for (int z = 0; z < 32; ++z) {
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 32; ++x) map.restoreVoxel({x, y, z}, -1.25f);
    }
  }
  map.restoreVoxel({40, 3, 5}, 2.0f);  // and one voxel beside it, in a tile of its own
  io::writeBt(map, dir.str("whole.bt"));
  io::writeOt(toOccupancyOctree(map), dir.str("whole.ot"));
  const auto grouped = tilesInGroups(map, 13, 1);
  ASSERT_EQ(grouped[0].size(), 65u);
  const OctreeTileSet tiles(grouped[0]);
  const auto bt_fragments = io::btFragments(map, tiles);
  EXPECT_EQ(std::count_if(bt_fragments.begin(), bt_fragments.end(), [](const io::OctreeFragment& f) { return f.leaf; }), 64);
  io::mergeOctreeFragments(saveFragments(bt_fragments, dir, "bt"), io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), dir.str("merged.bt"));
  io::mergeOctreeFragments(saveFragments(io::otFragments(toOccupancyOctree(map), tiles), dir, "ot"), io::OctreeFileFormat::ot, 0.1,
                           Eigen::Vector3d::Zero(), dir.str("merged.ot"));
  EXPECT_EQ(bytesOf(dir.str("merged.bt")), bytesOf(dir.str("whole.bt")));
  EXPECT_EQ(bytesOf(dir.str("merged.ot")), bytesOf(dir.str("whole.ot")));
  // And OctoMap reads the merged tree as the pruned one: 1 + ... nodes, the cube a single leaf.
  const OccupancyOctree back = io::readOt(dir.str("merged.ot"));
  EXPECT_EQ(back.octree().size(), toOccupancyOctree(map).octree().size());
}

TEST(OctreeTiles, AnEmptyMapMergesIntoAnEmptyFile) {
  const TempDir dir;
  const VoxelMap empty(voxelOptions());
  io::writeBt(empty, dir.str("whole.bt"));
  const OctreeTileSet tiles({OctreeTile{10, 12345}});
  io::mergeOctreeFragments(saveFragments(io::btFragments(empty, tiles), dir, "bt"), io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(),
                           dir.str("merged.bt"));
  EXPECT_EQ(bytesOf(dir.str("merged.bt")), bytesOf(dir.str("whole.bt")));
}

TEST(OctreeTiles, DamagedOverlappingOrForeignFragmentsAreRefused) {
  const TempDir dir;
  VoxelMap map(voxelOptions());
  for (const Scan& s : roomScans()) map.insertScan(s);
  const auto grouped = tilesInGroups(map, 9, 1);
  const std::vector<std::string> paths = saveFragments(io::btFragments(map, OctreeTileSet(grouped[0])), dir, "bt");
  ASSERT_GE(paths.size(), 2u);
  const std::string out = dir.str("merged.bt");
  // A truncated fragment: FileError naming it, and the output never appears.
  const std::string good = bytesOf(paths[0]);
  std::filesystem::resize_file(paths[0], good.size() - 3);
  try {
    io::mergeOctreeFragments(paths, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), out);
    ADD_FAILURE() << "a truncated fragment was merged";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(paths[0]), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  // A changed byte in the node stream: the checksum catches it while merging.
  std::string flipped = good;
  flipped[flipped.size() - 12] ^= 0x10;
  std::ofstream(paths[0], std::ios::binary | std::ios::trunc) << flipped;
  EXPECT_THROW(io::mergeOctreeFragments(paths, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), out), FileError);
  EXPECT_FALSE(std::filesystem::exists(out));
  std::ofstream(paths[0], std::ios::binary | std::ios::trunc) << good;
  // Another resolution, another format, not a fragment, overlapping tiles.
  EXPECT_THROW(io::mergeOctreeFragments(paths, io::OctreeFileFormat::bt, 0.05, Eigen::Vector3d::Zero(), out), FileError);
  EXPECT_THROW(io::mergeOctreeFragments(paths, io::OctreeFileFormat::ot, 0.1, Eigen::Vector3d::Zero(), out), FileError);
  std::ofstream(dir.str("junk.frag")) << "# Octomap OcTree binary file\n";
  EXPECT_THROW(io::readOctreeFragmentHeader(dir.str("junk.frag")), FileError);
  std::vector<std::string> twice = paths;
  twice.push_back(paths[1]);
  EXPECT_THROW(io::mergeOctreeFragments(twice, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), out), std::invalid_argument);
  const io::OctreeFragment parent = io::readOctreeFragment(paths[1]);
  io::OctreeFragment above = parent;
  above.tile = parent.tile.ancestor(8);
  io::writeOctreeFragment(above, dir.str("above.frag"));
  std::vector<std::string> nested = paths;
  nested.push_back(dir.str("above.frag"));
  EXPECT_THROW(io::mergeOctreeFragments(nested, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), out), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(out));
  // Sound fragments merge.
  io::mergeOctreeFragments(paths, io::OctreeFileFormat::bt, 0.1, Eigen::Vector3d::Zero(), out);
  io::writeBt(map, dir.str("whole.bt"));
  EXPECT_EQ(bytesOf(out), bytesOf(dir.str("whole.bt")));
}

TEST(OctreeTiles, TilesOfVoxelsAndBoxes) {
  const auto t = OctreeTile::containing({0, 0, 0}, 13);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->voxels().lo, VoxelIndex(0, 0, 0));
  EXPECT_EQ(t->voxels().hi, VoxelIndex(7, 7, 7));
  EXPECT_EQ(OctreeTile::containing({-1, 0, 0}, 1)->code, 6u);  // x below the middle, y and z above
  EXPECT_FALSE(OctreeTile::containing({32768, 0, 0}, 5));
  EXPECT_EQ(OctreeTile::overlapping(KeyBox{{-1, -1, -1}, {0, 0, 0}}, 13).size(), 8u);
  EXPECT_EQ(OctreeTile::overlapping(KeyBox{{-40000, 0, 0}, {-32768, 0, 0}}, 13).size(), 1u);  // the part inside the keys
  EXPECT_TRUE(OctreeTile::overlapping(KeyBox{{40000, 0, 0}, {50000, 0, 0}}, 13).empty());
  EXPECT_THROW(OctreeTile::overlapping(KeyBox{{0, 0, 0}, {1, 1, 1}}, 14), std::invalid_argument);
  for (unsigned c = 0; c < 8; ++c) EXPECT_EQ(t->ancestor(10).child(c).ancestor(10), t->ancestor(10));
  const OctreeTileSet set({t->ancestor(10), *OctreeTile::containing({100, 100, 100}, 13)});
  EXPECT_TRUE(set.contains({63, 63, 63}));
  EXPECT_FALSE(set.contains({64, 0, 0}));
  EXPECT_TRUE(set.contains({100, 103, 101}));
  EXPECT_EQ(set.tileOf({1, 2, 3})->depth, 10);
}

}  // namespace
}  // namespace rangemap

// Map sets: a voxel map beyond OctoMap's 16-bit keys as one .bt per super-tile, opened and queried
// with each super-tile read when a query first reaches it.
#include <rangemap/files/FileError.h>
#include <rangemap/maps/VoxelMap.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/OctreeMapSet.h>

#include <SyntheticScenes.h>
#include <TestData.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rangemap {
namespace {

using test::TempDir;
namespace fs = std::filesystem;

/// Rooms 2 km east and 1.7 km south-west of the origin, and one at it, at 5 cm: 40000 and
/// 34000 voxels out, beyond OctoMap's ±32768 keys.
VoxelMap farApartRooms() {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  VoxelMap map(o);
  for (const Eigen::Vector3f& at : {Eigen::Vector3f(0.2f, 0.1f, 0.0f), Eigen::Vector3f(2000.0f, 3.0f, 0.0f), Eigen::Vector3f(-1700.0f, -1700.0f, 0.0f)}) {
    Scan room = test::roomScan(Eigen::Vector3f(0.3f, -0.4f, 1.2f), 4.0f, 3.0f, 2.5f, 120, 60);
    room.origin += at;
    for (Eigen::Vector3f& p : room.points) p += at;
    map.insertScan(room);
  }
  return map;
}

TEST(OctreeMapSet, HoldsWhatOneBtCannotAndAgreesWithTheMapEverywhere) {
  const TempDir dir;
  const VoxelMap map = farApartRooms();
  std::size_t skipped = 0;
  io::writeBt(map, dir.str("one.bt"), &skipped);
  EXPECT_GT(skipped, 0u) << "the far rooms should lie beyond one .bt's keys";
  io::writeOctreeMapSet(map, dir.str("rooms.mapset"));
  const io::OctreeMapSet set = io::OctreeMapSet::open(dir.str("rooms.mapset"));
  EXPECT_GE(set.superTileCount(), 3u);
  EXPECT_EQ(set.loadedCount(), 0u);
  EXPECT_EQ(set.resolution(), 0.05);
  // Every known voxel: the same state; and the voxels around them, known or not.
  std::size_t checked = 0, occupied = 0;
  map.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    if ((v.x() + v.y() + v.z()) % 7 != 0) return;
    const Eigen::Vector3d c = map.centreOf(v);
    ASSERT_EQ(set.stateAt(c), map.isOccupied(voxel) ? Occupancy::occupied : Occupancy::free) << v.transpose();
    ASSERT_EQ(set.stateAt(c + Eigen::Vector3d(0, 0, 3.0)), map.stateAt(c + Eigen::Vector3d(0, 0, 3.0)));
    ++checked, occupied += map.isOccupied(voxel);
  });
  EXPECT_GT(checked, 10000u);
  EXPECT_GT(occupied, 1000u);
  EXPECT_EQ(set.loadedCount(), set.superTileCount());
  EXPECT_EQ(set.stateAt(Eigen::Vector3d(900, 0, 1)), Occupancy::unknown);
  EXPECT_FALSE(set.occupancyAt(Eigen::Vector3d(900, 0, 1)));
  // Each super-tile is an OctoMap file of its own: rangemap's reader places it at its origin.
  const OccupancyOctree east = io::readBt(dir.str("rooms.mapset/tile_1_0_0.bt"));
  EXPECT_NEAR(east.mapOrigin().x(), (32768 + 16384) * 0.05, 1e-9);
}

/// The centre of an occupied voxel of the room 2 km east.
Eigen::Vector3d farOccupiedVoxel(const VoxelMap& map) {
  Eigen::Vector3d found = Eigen::Vector3d::Zero();
  map.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    if (map.centreOf(v).x() > 1990 && map.isOccupied(voxel)) found = map.centreOf(v);
  });
  return found;
}

TEST(OctreeMapSet, SuperTilesAreReadWhenFirstQueried) {
  const TempDir dir;
  const VoxelMap map = farApartRooms();
  io::writeOctreeMapSet(map, dir.str("rooms.mapset"));
  const io::OctreeMapSet set = io::OctreeMapSet::open(dir.str("rooms.mapset"));
  const Eigen::Vector3d wall = farOccupiedVoxel(map);
  ASSERT_GT(wall.x(), 1990);
  EXPECT_EQ(set.stateAt(wall), Occupancy::occupied);
  EXPECT_EQ(set.loadedCount(), 1u);
  EXPECT_EQ(set.stateAt(Eigen::Vector3d(2000.3, 2.6, 1.2)), Occupancy::free);  // beside the sensor
  EXPECT_EQ(set.loadedCount(), 1u);
}

TEST(OctreeMapSet, AMissingOrDamagedSuperTileIsAFileError) {
  const TempDir dir;
  io::writeOctreeMapSet(farApartRooms(), dir.str("a.mapset"));
  fs::copy(dir.str("a.mapset"), dir.str("b.mapset"), fs::copy_options::recursive);
  fs::remove(dir.str("a.mapset/tile_1_0_0.bt"));
  try {
    io::OctreeMapSet::open(dir.str("a.mapset"));
    ADD_FAILURE() << "a set with a missing file opened";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("tile_1_0_0.bt"), std::string::npos) << e.what();
  }
  fs::resize_file(dir.str("b.mapset/tile_1_0_0.bt"), fs::file_size(dir.str("b.mapset/tile_1_0_0.bt")) / 2);
  const io::OctreeMapSet b = io::OctreeMapSet::open(dir.str("b.mapset"));
  EXPECT_THROW(b.stateAt(Eigen::Vector3d(2000.3, 2.6, 1.2)), FileError);
  std::ofstream(dir.str("b.mapset/index.json"), std::ios::trunc) << "{\"format\": \"rangemap octree map set\"}";
  EXPECT_THROW(io::OctreeMapSet::open(dir.str("b.mapset")), FileError);
  EXPECT_THROW(io::OctreeMapSet::open(dir.str("nowhere.mapset")), FileError);
}

TEST(OctreeMapSet, WritingOverAnOldSetReplacesItWhole) {
  const TempDir dir;
  io::writeOctreeMapSet(farApartRooms(), dir.str("m.mapset"));
  VoxelMapOptions o;
  o.occupancy.resolution = 0.05;
  VoxelMap small(o);
  small.insertScan(test::roomScan(Eigen::Vector3f(0.3f, -0.4f, 1.2f), 4.0f, 3.0f, 2.5f, 60, 30));
  io::writeOctreeMapSet(small, dir.str("m.mapset"));
  EXPECT_FALSE(fs::exists(dir.str("m.mapset/tile_1_0_0.bt")));
  const io::OctreeMapSet set = io::OctreeMapSet::open(dir.str("m.mapset"));
  EXPECT_EQ(set.stateAt(Eigen::Vector3d(2000.3, 2.6, 1.2)), Occupancy::unknown);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += e.path().filename().string().starts_with("m.mapset") ? 1 : 0;
  EXPECT_EQ(entries, 1u) << "a temporary or old folder was left beside the set";
}

}  // namespace
}  // namespace rangemap

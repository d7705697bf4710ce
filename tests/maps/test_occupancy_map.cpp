#include <SyntheticScenes.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

using namespace rangemap;

// The OccupancyMap contract (OccupancyMap.h), one meaning for every map: the same queries on a
// known room give the same answers on OccupancyOctree, ColourOctree and VoxelMap.
template <class Map>
class OccupancyMapContract : public ::testing::Test {
 protected:
  static Map knownRoom() {
    OccupancyOptions o;
    o.resolution = 0.1;
    Map map({o});
    // Walls at x = ±4.97, y = ±3.97, floor z = 0.03, ceiling 2.97 (inside voxels, not on borders).
    const Scan scan = test::roomScan({0.0f, 0.0f, 1.5f}, 4.97f, 3.97f, 2.97f, 360, 120, 0.03f);
    map.insertScan(scan);
    map.insertScan(scan);
    return map;
  }
  using Cells = std::set<std::tuple<long, long, long, long>>;  // centre and edge in tenths of mm
  static Cells cellsIn(const Map& map, const Eigen::AlignedBox3d& box) {
    Cells out;
    map.forEachOccupiedInBox(box, [&](const OccupiedCell& c) {
      EXPECT_GE(c.probability, 0.5);
      out.insert({std::lround(c.centre_m.x() * 1e4), std::lround(c.centre_m.y() * 1e4), std::lround(c.centre_m.z() * 1e4),
                  std::lround(c.edge_m * 1e4)});
    });
    return out;
  }
};

using MapTypes = ::testing::Types<OccupancyOctree, ColourOctree, VoxelMap>;
TYPED_TEST_SUITE(OccupancyMapContract, MapTypes);

TYPED_TEST(OccupancyMapContract, StateAndProbabilityOfAKnownRoom) {
  const TypeParam map = this->knownRoom();
  EXPECT_EQ(map.stateAt({0.0, 0.0, 1.5}), Occupancy::free);
  EXPECT_EQ(map.stateAt({10.0, 0.0, 1.5}), Occupancy::unknown);
  EXPECT_EQ(map.stateAt({4.95, 0.05, 1.55}), Occupancy::occupied);
  EXPECT_FALSE(map.occupancyAt({10.0, 0.0, 1.5}).has_value());
  const auto p = map.occupancyAt({4.95, 0.05, 1.55});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(*p, probability(2 * logOdds(0.7)), 1e-5);
  EXPECT_DOUBLE_EQ(map.resolution(), 0.1);
}

// A point outside the keys (or NaN) is unknown, and a ray from one finds nothing; quietly (OctoMap's
// own search and castRay write a line to standard error for each, once per query of a batch).
TYPED_TEST(OccupancyMapContract, PointsBeyondTheKeysAreUnknownWithoutAWord) {
  const TypeParam map = this->knownRoom();
  const double nan = std::nan("");
  testing::internal::CaptureStderr();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(nan, 0, 1.5), Eigen::Vector3d(1e9, 0, 1.5), Eigen::Vector3d(0, -1e9, 1.5)}) {
    EXPECT_EQ(map.stateAt(p), Occupancy::unknown);
    EXPECT_FALSE(map.occupancyAt(p).has_value());
    EXPECT_FALSE(map.castRay(p, Eigen::Vector3d::UnitX(), -1).has_value());
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_TRUE(map.castRay({0.0, 0.05, 1.55}, Eigen::Vector3d::UnitX(), -1).has_value());
}

TYPED_TEST(OccupancyMapContract, CastRayMaxRangeIsInMetresToVoxelCentres) {
  const TypeParam map = this->knownRoom();
  const Eigen::Vector3d origin(0.0, 0.05, 1.55), x(1, 0, 0);
  for (const double unlimited : {-1.0, 0.0}) {
    const auto hit = map.castRay(origin, x, unlimited);
    ASSERT_TRUE(hit.has_value()) << "max range " << unlimited;
    EXPECT_NEAR(hit->x(), 4.95, 1e-6);
    EXPECT_NEAR(hit->y(), 0.05, 1e-6);
  }
  // The wall voxel's centre is 4.95 m away: found within 4.95 m, not within 4.9 m.
  EXPECT_TRUE(map.castRay(origin, x, 4.96).has_value());
  EXPECT_FALSE(map.castRay(origin, x, 4.9).has_value());
  EXPECT_FALSE(map.castRay(origin, x, 3.0).has_value());
  // The direction need not be a unit vector; a zero one finds nothing.
  const auto scaled = map.castRay(origin, 7.0 * x, -1);
  ASSERT_TRUE(scaled.has_value());
  EXPECT_NEAR(scaled->x(), 4.95, 1e-6);
  EXPECT_FALSE(map.castRay(origin, Eigen::Vector3d::Zero(), -1).has_value());
  // Out of the room through a free region into unknown space: nothing, and no endless walk.
  EXPECT_FALSE(map.castRay({20.0, 0.05, 1.55}, x, -1).has_value());
  // Diagonally down to the floor.
  const auto floor = map.castRay(origin, Eigen::Vector3d(1, 0, -1), -1);
  ASSERT_TRUE(floor.has_value());
  EXPECT_NEAR(floor->z(), 0.05, 1e-6);
}

TYPED_TEST(OccupancyMapContract, BoxIterationYieldsTheOccupiedCellsOverlappingTheBox) {
  const TypeParam map = this->knownRoom();
  const auto all = this->cellsIn(map, Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-100), Eigen::Vector3d::Constant(100)));
  ASSERT_GT(all.size(), 1000u);
  for (const Eigen::AlignedBox3d& box :
       // (corners off the voxel borders, where a float key and a double bound could round apart)
       {Eigen::AlignedBox3d(Eigen::Vector3d(-0.97, -0.97, -0.17), Eigen::Vector3d(0.97, 0.97, 0.17)),
        Eigen::AlignedBox3d(Eigen::Vector3d(4.91, -4.03, -0.97), Eigen::Vector3d(6.03, 4.03, 3.97)),
        Eigen::AlignedBox3d(Eigen::Vector3d(0.03, 3.93, 0.33), Eigen::Vector3d(0.03, 3.93, 0.33)),  // a point on a wall
        Eigen::AlignedBox3d(Eigen::Vector3d(-2.97, -2.97, 1.03), Eigen::Vector3d(2.97, 2.97, 1.97))}) {  // free inside
    typename TestFixture::Cells expected;
    for (const auto& cell : all) {
      const Eigen::Vector3d c(double(std::get<0>(cell)) * 1e-4, double(std::get<1>(cell)) * 1e-4, double(std::get<2>(cell)) * 1e-4);
      const double h = double(std::get<3>(cell)) * 1e-4 / 2;
      if ((c.array() + h >= box.min().array()).all() && (c.array() - h <= box.max().array()).all()) expected.insert(cell);
    }
    EXPECT_EQ(this->cellsIn(map, box), expected) << box.min().transpose() << " .. " << box.max().transpose();
  }
  EXPECT_TRUE(this->cellsIn(map, Eigen::AlignedBox3d()).empty());  // an empty box
}

// The octrees bound castRay by the key box their insertions keep; a voxel set by hand through
// octree(), far outside that box, must still be found (the bound falls back to the tree's own).
template <class Map>
class OctreeCastRayBound : public OccupancyMapContract<Map> {};
using OctreeTypes = ::testing::Types<OccupancyOctree, ColourOctree>;
TYPED_TEST_SUITE(OctreeCastRayBound, OctreeTypes);

TYPED_TEST(OctreeCastRayBound, FindsAVoxelSetByHandBeyondTheInsertedBox) {
  TypeParam map = this->knownRoom();
  const Eigen::Vector3d origin(0.0, 0.05, 1.55), x(1, 0, 0), z(0, 0, 1);
  ASSERT_TRUE(map.castRay(origin, x, -1.0).has_value());  // the wall
  // From above the ceiling, nothing inserted lies up there.
  const Eigen::Vector3d above(0.05, 0.05, 3.55);
  EXPECT_FALSE(map.castRay(above, z, -1.0).has_value());
  map.octree().updateNode(octomap::point3d(0.05f, 0.05f, 40.05f), true);
  const auto hit = map.castRay(above, z, -1.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->z(), 40.05, 1e-4);
}

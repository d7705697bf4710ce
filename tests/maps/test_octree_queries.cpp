#include <rangemap/maps/OccupancyOctree.h>

#include <gtest/gtest.h>

using namespace rangemap;

// The known-room queries run on every occupancy map in test_occupancy_map.cpp.

TEST(OctreeQueries, OutOfKeyRangePointsAreDroppedAndCounted) {
  OccupancyOptions o;
  o.resolution = 0.01;  // key range ±327.68 m
  OccupancyOctree map({o});
  Scan scan;
  scan.points = {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(500, 0, 0)};
  InsertStats stats;
  map.insertScan(scan, &stats);
  EXPECT_EQ(stats.out_of_bounds, 1u);
  EXPECT_EQ(stats.occupied_updates, 1u);
}

// Free rays: rays without a return that still clear space (a planar laser's invalid rays under
// MRPT's occupancy-grid rule), from the 2D scan through buildScan into every occupancy map. The
// octree is checked against OctoMap's own update sets and ray keys; MRPT's grid itself is the
// reference for the lengths in tests/mrpt.
#include <rangemap/integration/InsertObservation.h>
#include <rangemap/integration/RemappableMap.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>
#include <rangemap/observation/Observation2DRangeScan.h>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>

using namespace rangemap;

namespace {

/// Six rays over 90°: no return, 4 m, two without, 10 m, none.
Observation2DRangeScan sixRays() {
  Observation2DRangeScan s;
  s.aperture = float(std::numbers::pi / 2);
  s.maxRange = 8.0f;
  s.resizeScan(6);
  s.scan = {0.0f, 4.0f, 0.0f, 0.0f, 10.0f, 0.0f};
  s.validRange = {0, 1, 0, 0, 1, 0};
  return s;
}

std::map<std::uint64_t, float> voxelLogOdds(const VoxelMap& map) {
  std::map<std::uint64_t, float> out;
  map.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    out[(std::uint64_t(std::uint32_t(v.x())) << 42) ^ (std::uint64_t(std::uint32_t(v.y())) << 21) ^ std::uint32_t(v.z())] =
        voxel.log_odds;
  });
  return out;
}

std::map<octomap::OcTreeKey, float, bool (*)(const octomap::OcTreeKey&, const octomap::OcTreeKey&)> leafLogOdds(
    const octomap::OcTree& tree) {
  std::map<octomap::OcTreeKey, float, bool (*)(const octomap::OcTreeKey&, const octomap::OcTreeKey&)> out(
      [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
        return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
      });
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    EXPECT_EQ(it.getDepth(), tree.getTreeDepth()) << "insertion leaves unpruned leaves";
    out[it.getKey()] = it->getLogOdds();
  }
  return out;
}

std::size_t occupiedCount(const auto& map) {
  std::size_t n = 0;
  map.forEachOccupiedInBox(Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-50), Eigen::Vector3d::Constant(50)),
                           [&](const OccupiedCell&) { ++n; });
  return n;
}

Scan scanOf(std::vector<Eigen::Vector3f> points, std::vector<Eigen::Vector3f> free_ends) {
  Scan s;
  s.origin = Eigen::Vector3f(0.02f, -0.01f, 0.03f);
  s.points = std::move(points);
  s.free_ends = std::move(free_ends);
  return s;
}

}  // namespace

TEST(FreeRays, LengthsAreHalfTheLastValidRangeWithinTheLimit) {
  const Observation2DRangeScan s = sixRays();
  EXPECT_EQ(s.freeRayLengths({}), std::vector<float>(6, 0.0f)) << "off by default";
  // Before the first valid ray the limit stands in for the last valid range (MRPT starts there).
  EXPECT_EQ(s.freeRayLengths({true, 0.0f}), (std::vector<float>{4.0f, 0, 2.0f, 2.0f, 0, 5.0f}));
  EXPECT_EQ(s.freeRayLengths({true, 3.0f}), (std::vector<float>{1.5f, 0, 2.0f, 2.0f, 0, 3.0f}));
}

TEST(FreeRays, TheScanOfAPlanarScanCarriesThemAlongTheRayAngles) {
  const Observation2DRangeScan s = sixRays();
  EXPECT_TRUE(s.toRangeScan3D().freeRayEnds.empty());
  const Observation3DRangeScan obs = s.toRangeScan3D({true, 0.0f});
  ASSERT_EQ(obs.freeRayEnds.size(), 4u);
  const std::vector<float> lengths = {4.0f, 2.0f, 2.0f, 5.0f};
  const std::vector<std::size_t> rays = {0, 2, 3, 5};
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const double a = s.getScanAngle(rays[k]);
    EXPECT_NEAR(obs.freeRayEnds[k].x(), lengths[k] * std::cos(a), 1e-5) << "ray " << rays[k];
    EXPECT_NEAR(obs.freeRayEnds[k].y(), lengths[k] * std::sin(a), 1e-5) << "ray " << rays[k];
    EXPECT_EQ(obs.freeRayEnds[k].z(), 0.0f);
  }
  EXPECT_EQ(obs.points3D_x.size(), 6u) << "the points stay one per ray";
}

TEST(FreeRays, BuildScanPosesThemAndDropsNonFiniteOnes) {
  Observation3DRangeScan obs;
  obs.hasPoints3D = true;
  obs.sensorPose = Pose3D(0, 0, 1, 0, 0, 0);
  obs.freeRayEnds = {Eigen::Vector3f(2, 0, 0), Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0)};
  const Pose3D robot(1, 0, 0, std::numbers::pi / 2, 0, 0);
  Scan scan;
  const ScanBuildStats stats = buildScan(obs, robot, Eigen::Vector3d(0, 0, 0.5), {}, {}, scan);
  EXPECT_EQ(stats.free_rays, 1u);
  EXPECT_EQ(stats.invalid, 1u);
  ASSERT_EQ(scan.free_ends.size(), 1u);
  EXPECT_LT((scan.free_ends[0] - Eigen::Vector3f(1, 2, 0.5)).norm(), 1e-5f);
  EXPECT_LT((scan.origin - Eigen::Vector3f(1, 0, 0.5)).norm(), 1e-6f);
}

TEST(FreeRays, ClearSpaceWithoutAHitOnEveryOccupancyMap) {
  const Scan scan = scanOf({}, {Eigen::Vector3f(2.05f, 0.05f, 0.05f), Eigen::Vector3f(0.05f, -1.55f, 0.05f)});
  OccupancyOptions o;
  o.resolution = 0.1;
  auto check = [&](const auto& map, const char* name) {
    EXPECT_EQ(map.stateAt(Eigen::Vector3d(1.0, 0.05, 0.05)), Occupancy::free) << name;
    EXPECT_EQ(map.stateAt(Eigen::Vector3d(0.05, -0.8, 0.05)), Occupancy::free) << name;
    EXPECT_NE(map.stateAt(Eigen::Vector3d(2.05, 0.05, 0.05)), Occupancy::occupied) << name;
    EXPECT_EQ(occupiedCount(map), 0u) << name;
  };
  for (const bool discretize : {true, false}) {
    VoxelMap voxels(VoxelMapOptions{o, discretize});
    InsertStats stats;
    EXPECT_TRUE(voxels.insertScan(scan, &stats));
    EXPECT_EQ(stats.occupied_updates, 0u);
    EXPECT_GT(stats.free_updates, 30u);
    check(voxels, discretize ? "voxel map, discretized" : "voxel map");
  }
  OccupancyOctree octree({o});
  octree.insertScan(scan);
  check(octree, "octree");
  ColourOctree colour({o});
  colour.insertScan(scan);
  check(colour, "colour octree");
  OccupancyOptions uncertain = o;
  uncertain.sensor_model = SensorModel::range_uncertainty;
  OccupancyOctree banded({uncertain});
  Scan with_sigmas = scan;
  banded.insertScan(with_sigmas);
  check(banded, "octree, range-uncertainty model");
}

// Beyond max range a free ray is what the ray to a point there is: cut, free only.
TEST(FreeRays, BeyondMaxRangeTheyAreTheCutRaysOfPoints) {
  const std::vector<Eigen::Vector3f> hits = {{1.5f, 0.3f, 0.1f}, {1.2f, -0.7f, 0.4f}, {-0.9f, 0.8f, -0.2f}};
  const std::vector<Eigen::Vector3f> far = {{6.0f, 1.0f, 0.3f}, {-4.0f, -5.0f, 0.2f}, {0.5f, 7.0f, -1.0f}, {3.0f, -3.1f, 2.0f}};
  std::vector<Eigen::Vector3f> all = hits;
  all.insert(all.end(), far.begin(), far.end());
  const Scan as_points = scanOf(all, {}), as_free = scanOf(hits, far);
  OccupancyOptions o;
  o.resolution = 0.1;
  o.max_range_m = 3.0;
  for (const bool discretize : {true, false}) {
    VoxelMap a(VoxelMapOptions{o, discretize}), b(VoxelMapOptions{o, discretize});
    a.insertScan(as_points);
    b.insertScan(as_free);
    EXPECT_EQ(voxelLogOdds(a), voxelLogOdds(b)) << (discretize ? "discretized" : "exact ends");
    EXPECT_EQ(occupiedCount(b), 3u);
  }
  OccupancyOctree a({o}), b({o});
  a.insertScan(as_points);
  b.insertScan(as_free);
  EXPECT_EQ(leafLogOdds(a.octree()), leafLogOdds(b.octree()));
}

// Within max range, the octree's free rays are OctoMap's own: the keys computeRayKeys gives from
// the origin to each end (the end's own key excluded, as for a cut ray), occupied winning.
TEST(FreeRays, OnTheOctreeTheyAreOctomapsRayKeys) {
  const std::vector<Eigen::Vector3f> hits = {{1.5f, 0.3f, 0.1f}, {1.2f, -0.7f, 0.4f}, {-0.9f, 0.8f, -0.2f}, {0.7f, 0.0f, 0.0f}};
  const std::vector<Eigen::Vector3f> free_ends = {{2.5f, 0.5f, 0.2f}, {-1.7f, -2.1f, 0.3f}, {1.9f, 0.01f, 0.02f}, {0.2f, 2.4f, -0.6f}};
  const Scan scan = scanOf(hits, free_ends);
  OccupancyOptions o;
  o.resolution = 0.1;
  OccupancyOctree ours({o});
  ours.insertScan(scan);

  octomap::OcTree reference(0.1);
  const octomap::point3d origin(scan.origin.x(), scan.origin.y(), scan.origin.z());
  octomap::Pointcloud cloud;
  for (const auto& p : hits) cloud.push_back(p.x(), p.y(), p.z());
  octomap::KeySet free, occupied;
  reference.computeUpdate(cloud, origin, free, occupied, -1);
  octomap::KeyRay ray;
  for (const auto& e : free_ends) {
    ASSERT_TRUE(reference.computeRayKeys(origin, octomap::point3d(e.x(), e.y(), e.z()), ray));
    for (const octomap::OcTreeKey& k : ray) {
      if (!occupied.count(k)) free.insert(k);
    }
  }
  for (const auto& k : free) reference.updateNode(k, false);
  for (const auto& k : occupied) reference.updateNode(k, true);
  EXPECT_GT(free.size(), 60u);
  EXPECT_EQ(leafLogOdds(ours.octree()), leafLogOdds(reference));
}

// A kept scan keeps its free rays: re-mapping under a new pose gives the fresh build's map.
TEST(FreeRays, RemappingReplaysThem) {
  OccupancyOptions o;
  o.resolution = 0.1;
  const Observation3DRangeScan obs = sixRays().toRangeScan3D({true, 0.0f});
  const Pose3D before(0, 0, 0, 0, 0, 0), after(0.3, -0.2, 0, 0.2, 0, 0);
  RemappableVoxelMap remappable(VoxelMapOptions{o});
  remappable.insert(1, obs, before);
  remappable.updatePoses({{1, after}});
  VoxelMap fresh(VoxelMapOptions{o});
  ObservationInsertStats stats;
  insertObservationInto(fresh, obs, &after, {}, &stats);
  EXPECT_EQ(stats.scan.free_rays, 4u);
  EXPECT_EQ(voxelLogOdds(remappable.map()), voxelLogOdds(fresh));
}

// A planar scan goes into any map as its 3D scan; as_free_space adds its no-return rays.
TEST(FreeRays, APlanarScanInsertsAsItsRangeScan3D) {
  OccupancyOptions o;
  o.resolution = 0.1;
  const Observation2DRangeScan s = sixRays();
  const Pose3D robot(0.4, -0.3, 0.2, 0.3, 0, 0);
  for (const bool as_free : {false, true}) {
    const NoReturnRays no_return{as_free, 0.0f};
    VoxelMap direct(VoxelMapOptions{o}), via3d(VoxelMapOptions{o});
    ObservationInsertStats stats;
    EXPECT_TRUE(insertObservationInto(direct, s, &robot, {}, &stats, no_return));
    insertObservationInto(via3d, s.toRangeScan3D(no_return), &robot);
    EXPECT_EQ(voxelLogOdds(direct), voxelLogOdds(via3d));
    EXPECT_EQ(stats.scan.free_rays, as_free ? 4u : 0u);
    EXPECT_EQ(stats.scan.points, 2u);
    EXPECT_EQ(occupiedCount(direct), 2u);
    OccupancyOctree tree({o}), tree3d({o});
    insertObservationInto(tree, s, &robot, {}, nullptr, no_return);
    insertObservationInto(tree3d, s.toRangeScan3D(no_return), &robot);
    EXPECT_EQ(leafLogOdds(tree.octree()), leafLogOdds(tree3d.octree()));
  }
}

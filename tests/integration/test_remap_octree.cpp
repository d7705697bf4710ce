// RemappableOctree: after pose corrections and removals the OctoMap-exact octree equals a fresh
// build with the new poses (or without the removed scans), byte for byte on the written .ot (every
// node's log-odds, pruning included) and .bt, and equals OctoMap's own insertPointCloud.
#include <OctoMapClouds.h>
#include <RemapFrames.h>
#include <TestData.h>

#include <rangemap/integration/RemappableMap.h>
#include <rangemap/maps/io/OctreeFiles.h>

#include <gtest/gtest.h>

#include <random>
#include <set>

using namespace rangemap;

namespace {

// Named apart from test_remap.cpp's helpers, which share a unity-build batch with these.

using test::RemapFrames;

OctreeOptions octreeOptions(double res = 0.05, bool discretize = false) {
  OctreeOptions o;
  o.occupancy.resolution = res;
  o.discretize = discretize;
  return o;
}

std::string octreeFileBytes(const OccupancyOctree& map, bool full) {
  test::TempDir dir;
  const std::string path = dir.str(full ? "map.ot" : "map.bt");
  full ? io::writeOt(map, path) : io::writeBt(map, path);
  return test::readFileBytes(path);
}

/// The tree of inserting every frame not in `skip`, in order, at `poses`.
std::unique_ptr<OccupancyOctree> freshOctree(const OctreeOptions& o, const RemapFrames& f, const std::vector<Pose3D>& poses,
                                            const std::set<std::size_t>& skip = {}) {
  auto map = std::make_unique<OccupancyOctree>(o);
  for (std::size_t i = 0; i < f.observations.size(); ++i) {
    if (!skip.contains(i)) insertObservationInto(*map, *f.observations[i], &poses[i]);
  }
  return map;
}

/// The same tree from OctoMap's own insertPointCloud, fed the points a fresh build traces.
std::unique_ptr<octomap::OcTree> octomapBuild(const OctreeOptions& o, const RemapFrames& f, const std::vector<Pose3D>& poses,
                                              const std::set<std::size_t>& skip = {}) {
  auto tree = std::make_unique<octomap::OcTree>(o.occupancy.resolution);
  applyOccupancyOptions(o.occupancy, *tree);
  const OccupancyOctree fields(o);
  Scan scan;
  for (std::size_t i = 0; i < f.observations.size(); ++i) {
    if (skip.contains(i)) continue;
    buildScan(*f.observations[i], poses[i], Eigen::Vector3d::Zero(), scanFieldsOf(fields), {}, scan);
    tree->insertPointCloud(test::toOctomapCloud(scan), test::octomapOrigin(scan), o.occupancy.max_range_m, false, o.discretize);
  }
  return tree;
}

RemappableOctree remappableOctree(const OctreeOptions& o, const RemapFrames& f) {
  RemappableOctree map(o);
  for (std::size_t i = 0; i < f.observations.size(); ++i) map.insert(ScanId(i), *f.observations[i], f.poses[i]);
  return map;
}

void expectSameTree(const OccupancyOctree& remapped, const OccupancyOctree& fresh, const std::string& what) {
  EXPECT_EQ(remapped.octree().size(), fresh.octree().size()) << what << ": node counts differ";
  EXPECT_EQ(remapped.leafCount(), fresh.leafCount()) << what;
  EXPECT_TRUE(octreeFileBytes(remapped, true) == octreeFileBytes(fresh, true)) << what << ": the .ot differs";
  EXPECT_TRUE(octreeFileBytes(remapped, false) == octreeFileBytes(fresh, false)) << what << ": the .bt differs";
}

/// Node for node, pruning included: OctoMap's `==` compares the trees' structure and values.
void expectOctoMapsTree(const OccupancyOctree& remapped, const octomap::OcTree& octomap_tree, const std::string& what) {
  EXPECT_GT(octomap_tree.size(), 1000u) << what;
  EXPECT_TRUE(remapped.octree() == octomap_tree) << what << ": differs from OctoMap's insertPointCloud";
}

}  // namespace

TEST(RemappableOctree, PoseUpdatesEqualAFreshBuildAndOctoMapsOwn) {
  const RemapFrames f = test::tumRemapFrames(6);
  RemappableOctree map = remappableOctree(octreeOptions(), f);
  expectSameTree(map.map(), *freshOctree(octreeOptions(), f, f.poses), "before any update");
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(11);
  for (int round = 0; round < 3; ++round) {
    std::map<ScanId, Pose3D> update;
    for (int k = 0; k < 2; ++k) {
      const std::size_t i = std::uniform_int_distribution<std::size_t>(0, poses.size() - 1)(random);
      poses[i] = test::loopClosureCorrection(poses[i], random);
      update[ScanId(i)] = poses[i];
    }
    const RemapStats stats = map.updatePoses(update);
    EXPECT_GT(stats.blocks_reset, 0u);
    EXPECT_EQ(stats.scans_kept, 6u);
    expectSameTree(map.map(), *freshOctree(octreeOptions(), f, poses), "after round " + std::to_string(round));
  }
  expectOctoMapsTree(map.map(), *octomapBuild(octreeOptions(), f, poses), "after three rounds");
}

TEST(RemappableOctree, RemovalsEqualABuildWithoutTheScans) {
  const RemapFrames f = test::tumRemapFrames(6);
  RemappableOctree map = remappableOctree(octreeOptions(), f);
  std::set<std::size_t> removed;
  for (std::size_t i : {std::size_t(3), std::size_t(0), std::size_t(5)}) {
    map.remove(ScanId(i));
    removed.insert(i);
    expectSameTree(map.map(), *freshOctree(octreeOptions(), f, f.poses, removed), "without scan " + std::to_string(i));
  }
  expectOctoMapsTree(map.map(), *octomapBuild(octreeOptions(), f, f.poses, removed), "without three scans");
  EXPECT_EQ(map.scanCount(), 3u);
  EXPECT_THROW(map.remove(3), std::out_of_range);
}

TEST(RemappableOctree, RemovingEveryScanLeavesAnEmptyTree) {
  const RemapFrames f = test::tumRemapFrames(2);
  RemappableOctree map = remappableOctree(octreeOptions(), f);
  map.remove(1);
  map.remove(0);
  EXPECT_EQ(map.map().octree().size(), 0u);
  EXPECT_EQ(map.map().stateAt(Eigen::Vector3d(1.3, 0.6, 1.5)), Occupancy::unknown);
  map.insert(2, *f.observations[0], f.poses[0]);
  expectSameTree(map.map(), *freshOctree(octreeOptions(), f, f.poses, {1}), "one scan into the emptied tree");
}

TEST(RemappableOctree, ClampedAndPrunedNodesComeOutAsAFreshBuildsDo) {
  // The same frame eight times saturates its leaves at the clamping bounds, and OctoMap prunes
  // the saturated free space into large nodes; moving one frame must expand, rebuild and prune
  // them again as a build with the moved frame does.
  const RemapFrames f = test::saturatingRemapFrames();
  RemappableOctree map = remappableOctree(octreeOptions(), f);
  std::vector<Pose3D> poses = f.poses;
  poses[3] = test::movedSaturatingPose();
  map.updatePoses({{3, poses[3]}});
  const auto fresh = freshOctree(octreeOptions(), f, poses);
  EXPECT_LT(fresh->leafCount(), fresh->octree().calcNumNodes()) << "the scene should hold pruned nodes";
  expectSameTree(map.map(), *fresh, "a moved frame among saturated leaves");
  map.remove(7);
  expectSameTree(map.map(), *freshOctree(octreeOptions(), f, poses, {7}), "the last of the saturating frames removed");
}

TEST(RemappableOctree, DiscretizedInsertionRemapsExactly) {
  const RemapFrames f = test::tumRemapFrames(5);
  const OctreeOptions o = octreeOptions(0.05, true);
  RemappableOctree map = remappableOctree(o, f);
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(29);
  poses[1] = test::loopClosureCorrection(poses[1], random);
  poses[4] = test::loopClosureCorrection(poses[4], random);
  map.updatePoses({{1, poses[1]}, {4, poses[4]}});
  expectSameTree(map.map(), *freshOctree(o, f, poses), "discretized, after two pose updates");
  map.remove(2);
  expectOctoMapsTree(map.map(), *octomapBuild(o, f, poses, {2}), "discretized, after a removal");
}

TEST(RemappableOctree, OnlyTheScansThatReachTheChangeAreReplayed) {
  RemapFrames f = test::tumRemapFrames(6);
  for (std::size_t i = 3; i < 6; ++i) f.poses[i] = Pose3D(40, 0, 0, 0, 0, 0) + f.poses[i];
  RemappableOctree map = remappableOctree(octreeOptions(), f);
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(5);
  poses[4] = test::loopClosureCorrection(poses[4], random);
  const RemapStats stats = map.updatePoses({{4, poses[4]}});
  EXPECT_GE(stats.scans_replayed, 1u);
  EXPECT_LE(stats.scans_replayed, 3u) << "scans of the other room were replayed";
  EXPECT_EQ(stats.scans_retraced, 1u);
  expectSameTree(map.map(), *freshOctree(octreeOptions(), f, poses), "after correcting one frame of the second room");
}

TEST(RemappableOctree, KeepsATumFrameInWellUnderAMegabyte) {
  const RemappableOctree map = remappableOctree(octreeOptions(), test::tumRemapFrames(3));
  EXPECT_LT(map.keptBytes() / 3, 700'000u);
}

TEST(RemappableOctree, RefusesWhatItCannotReplay) {
  OctreeOptions uncertain = octreeOptions();
  uncertain.occupancy.sensor_model = SensorModel::range_uncertainty;
  EXPECT_THROW(RemappableOctree{uncertain}, std::invalid_argument);
  EXPECT_THROW(OccupancyOctree(uncertain).traceScan(Scan{}), std::logic_error);
  RemappableOctree map(octreeOptions());
  map.insert(5, test::tumDepthObservation(0), Pose3D());
  EXPECT_THROW(map.insert(4, test::tumDepthObservation(1), Pose3D()), std::invalid_argument);
  EXPECT_THROW(map.updatePoses({{7, Pose3D()}}), std::out_of_range);
}

TEST(RemappableOctree, KittiScansRemapExactly) {
  const RemapFrames f = test::kittiRemapFrames();
  if (f.observations.empty()) GTEST_SKIP() << "shared KITTI scans not found";
  OctreeOptions o = octreeOptions(0.2);
  o.occupancy.max_range_m = 40.0;  // cut rays: their ends are free only
  RemappableOctree map = remappableOctree(o, f);
  std::vector<Pose3D> poses = f.poses;
  std::mt19937 random(3);
  poses[1] = test::loopClosureCorrection(poses[1], random);
  map.updatePoses({{1, poses[1]}});
  expectSameTree(map.map(), *freshOctree(o, f, poses), "KITTI after a pose update");
  map.remove(2);
  expectSameTree(map.map(), *freshOctree(o, f, poses, {2}), "KITTI after a removal");
  expectOctoMapsTree(map.map(), *octomapBuild(o, f, poses, {2}), "KITTI after a removal");
}

// The stdError sensor model on the OctoMap trees, end to end (observation → map): with
// range_uncertainty an octree's leaves get, voxel for voxel, the voxel map's log-odds, from the
// observation's stdError and from σ(z) = a + b·z², and the model really changes the map.
#include <TumFrames.h>
#include <rangemap/integration/InsertObservation.h>
#include <rangemap/maps/ColourOctree.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

using namespace rangemap;

namespace {

OccupancyOptions rangeModel() {
  OccupancyOptions o;
  o.resolution = 0.05;
  o.sensor_model = SensorModel::range_uncertainty;
  return o;
}

/// Every known voxel of the voxel map is a leaf of the tree with its log-odds, and the tree has
/// no other leaves (pruned leaves counted by their voxels).
template <class Tree>
void expectSameVoxels(const VoxelMap& voxels, const Tree& tree) {
  std::size_t differing = 0, n = 0;
  voxels.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    ++n;
    const auto* node = tree.search(keyOfVoxelIndex(v + VoxelIndex::Constant(32768)));
    differing += !node || node->getLogOdds() != voxel.log_odds;
  });
  std::size_t tree_voxels = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const std::size_t side = std::size_t{1} << (16 - it.getDepth());
    tree_voxels += side * side * side;
  }
  EXPECT_GT(n, 10000u);
  EXPECT_EQ(differing, 0u) << "of " << n << " voxels";
  EXPECT_EQ(tree_voxels, n);
}

}  // namespace

TEST(OctreeSensorModel, StdErrorBandsOnTheOctreesAreTheVoxelMaps) {
  for (const auto& [name, noise] : {std::pair{"stdError", RangeNoiseModel{}},
                                    std::pair{"a + b z^2", RangeNoiseModel{RangeNoiseModel::Source::depth_quadratic, 0.01, 0.005}}}) {
    SCOPED_TRACE(name);
    VoxelMapOptions vo;
    vo.occupancy = rangeModel();
    vo.discretize = false;
    VoxelMap voxels(vo);
    OctreeOptions oo;
    oo.occupancy = rangeModel();
    OccupancyOctree octree(oo);
    ColourOctree colour(oo);
    InsertObservationOptions options;
    options.noise = noise;
    for (std::size_t f = 0; f < 3; ++f) {
      Observation3DRangeScan obs = test::tumDepthObservation(f);
      obs.stdError = 0.03f;
      const Pose3D robot(0.05 * double(f), 0, 0, 0.05 * double(f), 0, 0);
      insertObservationInto(voxels, obs, &robot, options);
      insertObservationInto(octree, obs, &robot, options);
      insertObservationInto(colour, obs, &robot, options);
    }
    expectSameVoxels(voxels, octree.octree());
    expectSameVoxels(voxels, colour.octree());
  }
}

// The model is not the point-hit one: the same frame gives a different tree.
TEST(OctreeSensorModel, RangeUncertaintyChangesTheTree) {
  const Observation3DRangeScan obs = test::tumDepthObservation(0);
  OctreeOptions hit;
  hit.occupancy.resolution = 0.05;
  OctreeOptions ranged = hit;
  ranged.occupancy = rangeModel();
  OccupancyOctree a(hit), b(ranged);
  insertObservationInto(a, obs);
  insertObservationInto(b, obs);
  std::size_t differing = 0;
  for (auto it = a.octree().begin_leafs(), end = a.octree().end_leafs(); it != end; ++it) {
    const auto* node = b.octree().search(it.getKey(), it.getDepth());
    differing += !node || node->getLogOdds() != it->getLogOdds();
  }
  EXPECT_GT(differing, 1000u);
}

// As σ vanishes the model becomes the point-hit one, also with exact end points (no discretize):
// the voxel holding an end point is the surface whatever σ, though its centre lies farther than
// a band from the measured range. (Such end voxels used to get no update at all: at 5 cm the
// TUM frame's octree kept 1367 of the point-hit model's 1670 occupied voxels with MRPT's default
// stdError of 0.01 m, and none with 1e-9.)
TEST(OctreeSensorModel, AVanishingSigmaGivesThePointHitMap) {
  VoxelMapOptions point;
  point.occupancy.resolution = 0.05;
  point.discretize = false;
  VoxelMapOptions ranged = point;
  ranged.occupancy = rangeModel();
  VoxelMap a(point), b(ranged);
  // The octree takes the voxel map's trace with the model on: its leaves are the point-hit voxel
  // map's.
  OctreeOptions uncertain;
  uncertain.occupancy = rangeModel();
  OccupancyOctree octree(uncertain);
  for (std::size_t f = 0; f < 2; ++f) {
    Observation3DRangeScan obs = test::tumDepthObservation(f);
    obs.stdError = 1e-9f;
    const Pose3D robot(0.3 * double(f), 0, 0, 0.2 * double(f), 0, 0);
    insertObservationInto(a, obs, &robot);
    insertObservationInto(b, obs, &robot);
    insertObservationInto(octree, obs, &robot);
  }
  std::size_t differing = 0, occupied = 0;
  a.forEachKnownVoxel([&](const VoxelIndex& v, const Voxel& voxel) {
    const auto other = b.voxel(v);
    differing += !other || other->log_odds != voxel.log_odds;
    occupied += voxel.log_odds > 0;
  });
  EXPECT_GT(occupied, 2000u);
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(a.knownVoxelCount(), b.knownVoxelCount());
  expectSameVoxels(a, octree.octree());
}

// The model reads σ from the observation's stdError (metadata, any value in a file) or a and b:
// NaN, an infinity or a negative σ is refused, in ray casting and in projective insertion, and a
// hand-made scan's sigmas are checked too. The point-hit model ignores stdError. A huge finite σ
// is a band as wide as the map: it stays within the keys.
TEST(OctreeSensorModel, SigmasThatAreNotFiniteNumbersAtLeastZeroAreRefused) {
  VoxelMapOptions ranged;
  ranged.occupancy = rangeModel();
  VoxelMapOptions projective = ranged;
  projective.insertion = VoxelInsertion::projective;
  OctreeOptions tree;
  tree.occupancy = rangeModel();
  Observation3DRangeScan obs = test::tumDepthObservation(0);
  for (const float bad : {std::nanf(""), HUGE_VALF, -0.01f}) {
    obs.stdError = bad;
    VoxelMap cast(ranged), projected(projective);
    OccupancyOctree octree(tree);
    EXPECT_THROW(insertObservationInto(cast, obs), std::invalid_argument) << bad;
    EXPECT_THROW(insertObservationInto(projected, obs), std::invalid_argument) << bad;
    EXPECT_THROW(insertObservationInto(octree, obs), std::invalid_argument) << bad;
    VoxelMap point({OccupancyOptions{}});
    ObservationInsertStats inserted;
    insertObservationInto(point, obs, nullptr, {}, &inserted);
    EXPECT_GT(inserted.map.occupied_updates, 0u) << bad;
  }
  obs.stdError = 0.01f;
  for (const double bad : {std::nan(""), -1.0}) {
    VoxelMap cast(ranged);
    InsertObservationOptions options;
    options.noise = {RangeNoiseModel::Source::depth_quadratic, 0.01, bad};
    EXPECT_THROW(insertObservationInto(cast, obs, nullptr, options), std::invalid_argument) << bad;
  }
  Scan scan;
  scan.origin = Eigen::Vector3f::Zero();
  scan.points = {Eigen::Vector3f(2, 0, 0), Eigen::Vector3f(3, 1, 0)};
  scan.sigmas = {0.01f, std::nanf("")};
  VoxelMap by_hand(ranged);
  EXPECT_THROW(by_hand.insertScan(scan), std::invalid_argument);
  scan.sigmas = {0.01f, 1e30f};
  InsertStats stats;
  by_hand.insertScan(scan, &stats);
  EXPECT_GT(stats.occupied_updates, 0u);
}

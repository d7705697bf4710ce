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

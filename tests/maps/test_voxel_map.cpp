#include <OctoMapClouds.h>
#include <SyntheticScenes.h>
#include <rangemap/maps/OccupancyOctree.h>
#include <rangemap/maps/VoxelMap.h>

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <random>
#include <set>

using namespace rangemap;

namespace {

OccupancyOptions opts(double res, double max_range = -1) {
  OccupancyOptions o;
  o.resolution = res;
  o.max_range_m = max_range;
  return o;
}

VoxelMapOptions voxelOpts(double res, double max_range = -1) { return {opts(res, max_range)}; }

/// A row-major depth image (metres) and the view projective insertion takes of it.
struct DepthImage {
  int rows, cols;
  std::vector<float> depth;
  DepthImage(int r, int c, float value) : rows(r), cols(c), depth(std::size_t(r * c), value) {}
  float& operator()(int r, int c) { return depth[std::size_t(r * cols + c)]; }
  DepthImageView view(double fx, double fy, double cx, double cy, bool range_is_depth, const Pose3D& T) const {
    DepthImageView v;
    v.depth_m = depth.data();
    v.rows = rows, v.cols = cols;
    v.fx = fx, v.fy = fy, v.cx = cx, v.cy = cy;
    v.range_is_depth = range_is_depth;
    v.T_map_sensor = T;
    return v;
  }
};

std::map<std::tuple<int, int, int>, std::pair<float, std::uint16_t>> contents(const VoxelMap& m) {
  std::map<std::tuple<int, int, int>, std::pair<float, std::uint16_t>> out;
  m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) { out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count}; });
  return out;
}

std::set<std::tuple<int, int, int>> occupiedOf(const VoxelMap& m) {
  std::set<std::tuple<int, int, int>> out;
  m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    if (m.isOccupied(v)) out.insert({i.x(), i.y(), i.z()});
  });
  return out;
}

std::set<std::tuple<int, int, int>> stateSetOf(const octomap::OcTree& t, bool occupied) {
  std::set<std::tuple<int, int, int>> out;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    if (t.isNodeOccupied(*it) != occupied) continue;
    const int n = 1 << (16 - it.getDepth());  // a pruned leaf covers n³ voxels
    const octomap::OcTreeKey k = it.getIndexKey();
    for (int dz = 0; dz < n; ++dz)
      for (int dy = 0; dy < n; ++dy)
        for (int dx = 0; dx < n; ++dx) out.insert({k[0] - 32768 + dx, k[1] - 32768 + dy, k[2] - 32768 + dz});
  }
  return out;
}

}  // namespace

// With discretised end points VoxelMap marks the same occupied voxels as OctoMap's
// insertPointCloud(discretize = true); its own exact integer walk may differ from OctoMap's
// float DDA on a few free voxels where a ray grazes a voxel corner.
TEST(VoxelMap, MatchesOctoMapDiscretizeSemantics) {
  const Scan scan = test::roomScan({0.31f, -0.23f, 1.27f}, 4.97f, 3.97f, 2.97f, 200, 70, 0.03f);
  VoxelMap ours(voxelOpts(0.1));
  ours.insertScan(scan);
  octomap::OcTree ref(0.1);
  ref.insertPointCloud(test::toOctomapCloud(scan), test::octomapOrigin(scan), -1, false, true);
  EXPECT_EQ(occupiedOf(ours), stateSetOf(ref, true));
  std::set<std::tuple<int, int, int>> ours_free;
  ours.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
    if (!ours.isOccupied(v)) ours_free.insert({i.x(), i.y(), i.z()});
  });
  const auto ref_free = stateSetOf(ref, false);
  std::size_t common = 0;
  for (const auto& v : ours_free) common += ref_free.count(v);
  EXPECT_GT(double(common) / double(std::max(ours_free.size(), ref_free.size())), 0.99);
}

TEST(VoxelMap, SameMapForAnyThreadCount) {
  const Scan scan = test::roomScan({0.3f, -0.2f, 1.2f}, 5.0f, 4.0f, 3.0f, 180, 60);
  for (bool discretize : {true, false}) {
    VoxelMap one({opts(0.05), discretize, false, 1}), two({opts(0.05), discretize, false, 2});
    one.insertScan(scan), two.insertScan(scan);
    EXPECT_EQ(contents(one), contents(two));
  }
}

// A scan whose box spans hundreds of millions of voxels (LiDAR-like: a few returns 150 m away)
// keeps its updates in blocks allocated on demand rather than in one dense bit box. The room's
// voxels on the side the far rays never reach must come out as with the room alone (a small,
// dense box), for one thread and for two.
TEST(VoxelMap, HugeScanBoxesGiveTheSameUpdates) {
  const Scan room = test::roomScan({0.3f, -0.2f, 1.2f}, 5.0f, 4.0f, 3.0f, 180, 60);
  Scan wide = room;
  for (int i = 0; i < 50; ++i) wide.points.emplace_back(0.3f - 250.0f, -0.2f + 0.5f * float(i - 25), 1.2f + 0.2f * float(i % 7));
  // The voxels with x beyond the sensor's, which the far rays (towards −x) never cross.
  auto beyond_origin = [](const VoxelMap& m) {
    std::map<std::tuple<int, int, int>, std::pair<float, std::uint16_t>> out;
    m.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
      if (i.x() > int(0.4 / 0.05)) out[{i.x(), i.y(), i.z()}] = {v.log_odds, v.hit_count};
    });
    return out;
  };
  for (const bool discretize : {true, false}) {
    for (const int threads : {1, 2}) {
      VoxelMap small({opts(0.05), discretize, false, threads}), huge({opts(0.05), discretize, false, threads});
      small.insertScan(room);
      huge.insertScan(wide);
      const auto a = beyond_origin(small), b = beyond_origin(huge);
      ASSERT_GT(a.size(), 5000u);
      EXPECT_TRUE(a == b) << "discretize " << discretize << ", threads " << threads;
    }
  }
}

// A block keeps hit counts only once one of its voxels took a hit: the free space of a room's
// rays, most of its blocks, pays 2 KiB of log-odds and 64 bytes of known bits per block and no more.
TEST(VoxelMap, OnlyBlocksWithHitsCarryHitCounts) {
  VoxelMap map(voxelOpts(0.05));
  map.insertScan(test::roomScan({0.0f, 0.0f, 1.5f}, 4.97f, 3.97f, 2.97f, 360, 120, 0.03f));
  std::size_t with_hits = 0, without = 0;
  map.forEachBlock([&](const VoxelIndex&, const VoxelMap::Block& block) {
    int hits = 0, known = 0;
    for (int i = 0; i < VoxelMap::kBlockVoxels; ++i) {
      hits += block.hitCount(i) > 0;
      known += block.isKnown(i);
      if (!block.isKnown(i)) {
        EXPECT_EQ(block.logOdds(i), 0.0f) << "an unknown voxel holds no log-odds";
      }
    }
    EXPECT_EQ(known, block.knownCount());
    EXPECT_EQ(block.hit_counts != nullptr, hits > 0) << "hit counts allocated for a block without hits, or missing";
    ++(hits > 0 ? with_hits : without);
  });
  EXPECT_GT(with_hits, 100u);
  EXPECT_GT(without, with_hits) << "the room's free space spans more blocks than its walls";
  const std::size_t blocks = map.blockCount() * (sizeof(VoxelMap::Block) + sizeof(std::uint64_t) + 2 * sizeof(void*));
  EXPECT_GE(map.memoryUsage(), blocks + with_hits * sizeof(std::array<std::uint16_t, VoxelMap::kBlockVoxels>))
      << "memoryUsage leaves out the hit counts";
  EXPECT_LE(sizeof(VoxelMap::Block), 2 * 1024 + 64 + 2 * sizeof(void*));
}

TEST(VoxelMap, QueriesOnAKnownRoom) {
  VoxelMap map(voxelOpts(0.1));
  const Scan scan = test::roomScan({0.0f, 0.0f, 1.5f}, 4.97f, 3.97f, 2.97f, 360, 120, 0.03f);
  map.insertScan(scan);
  EXPECT_EQ(map.stateAt({0.0, 0.0, 1.5}), Occupancy::free);
  EXPECT_EQ(map.stateAt({10.0, 0.0, 1.5}), Occupancy::unknown);
  EXPECT_EQ(map.stateAt({4.95, 0.05, 1.55}), Occupancy::occupied);
  const auto hit = map.castRay({0.0, 0.05, 1.55}, {1, 0, 0}, -1);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->x(), 4.95, 1e-9);
  EXPECT_FALSE(map.castRay({0.0, 0.05, 1.55}, {1, 0, 0}, 3.0).has_value());
  std::size_t n = 0;
  map.forEachOccupiedInBox(Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -0.2), Eigen::Vector3d(1, 1, 0.2)), [&](const OccupiedCell& cell) {
    EXPECT_NEAR(cell.centre_m.z(), 0.05, 1e-9);
    EXPECT_GT(cell.probability, 0.5);
    ++n;
  });
  EXPECT_GT(n, 50u);
  EXPECT_GT(map.knownVoxelCount(), 10000u);
  EXPECT_GE(map.memoryUsage(), map.blockCount() * sizeof(VoxelMap::Block));
}

TEST(VoxelMap, ColourIsTheRunningMeanOfHits) {
  VoxelMap map({opts(0.1), true, true});
  Scan scan;
  scan.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
  scan.points = {Eigen::Vector3f(1.02f, 0.05f, 0.05f), Eigen::Vector3f(1.08f, 0.05f, 0.05f)};
  scan.colours = {RGB8{100, 0, 0}, RGB8{200, 0, 0}};
  map.insertScan(scan);  // mean of the scan: 150
  scan.colours = {RGB8{50, 0, 0}, RGB8{50, 0, 0}};
  map.insertScan(scan);  // running mean over 2 hits: (150 + 50) / 2
  const std::optional<Voxel> v = map.voxel({10, 0, 0});
  ASSERT_TRUE(v);
  EXPECT_EQ(v->hit_count, 2);
  EXPECT_EQ(map.colourOf({10, 0, 0}), (RGB8{100, 0, 0}));
}

// A flat wall at depth 2.03 m seen by an 80×60 camera: the projective insertion marks the wall
// voxels occupied, the space in front free, and leaves what is behind unknown; it agrees with
// ray casting the same image on almost every occupied voxel.
TEST(VoxelMap, ProjectiveInsertionOfAFlatWall) {
  DepthImage depth(60, 80, 2.03f);
  depth(0, 0) = 0;
  const Pose3D T(0.01, 0.02, 0.03, 0, 0, 0);
  VoxelMap projective(voxelOpts(0.05));
  InsertStats stats;
  projective.insertDepthImage(depth.view(60, 60, 39.5, 29.5, true, T), &stats);
  EXPECT_EQ(stats.points, 80u * 60u - 1);
  EXPECT_EQ(projective.stateAt({2.04, 0.02, 0.03}), Occupancy::occupied);
  EXPECT_EQ(projective.stateAt({1.0, 0.02, 0.03}), Occupancy::free);
  EXPECT_EQ(projective.stateAt({2.3, 0.02, 0.03}), Occupancy::unknown);
  EXPECT_EQ(projective.stateAt({-0.5, 0.02, 0.03}), Occupancy::unknown);  // behind the camera

  Scan scan;
  scan.origin = T.translation().cast<float>();
  for (int r = 0; r < 60; ++r)
    for (int c = 0; c < 80; ++c)
      if (depth(r, c) > 0)
        scan.points.push_back(T.composePoint(Eigen::Vector3d(depth(r, c), (39.5 - c) * depth(r, c) / 60, (29.5 - r) * depth(r, c) / 60)).cast<float>());
  VoxelMap raycast(voxelOpts(0.05));
  raycast.insertScan(scan);
  const auto a = occupiedOf(projective), b = occupiedOf(raycast);
  std::size_t common = 0;
  for (const auto& v : b) common += a.count(v);
  EXPECT_GT(double(common) / double(b.size()), 0.9);
}

// Projective insertion against its definition, voxel by voxel: every voxel centre of a box
// around the camera is projected onto the pixel whose square holds it and compared with the
// depth there (free in front of D − margin, occupied within ±margin, otherwise untouched). A
// tilted camera, a depth image with steps, holes, NaN and a max range that cuts some pixels.
TEST(VoxelMap, ProjectiveInsertionEqualsItsDefinition) {
  struct {
    double fx = 50, fy = 52, cx = 31.2, cy = 24.7;
  } cam;
  DepthImage depth(48, 64, 0.0f);
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 64; ++c) depth(r, c) = 0.8f + 0.03f * float(c) + (r > 30 ? 0.4f : 0.0f);
  depth(5, 5) = 0;
  depth(6, 6) = std::numeric_limits<float>::quiet_NaN();
  depth(7, 7) = std::numeric_limits<float>::infinity();
  depth(8, 8) = -1.0f;
  const Pose3D T(0.31, -0.22, 1.07, 0.4, -0.3, 0.2);
  for (const bool range_is_depth : {true, false}) {
    OccupancyOptions o = opts(0.1, 2.4);
    VoxelMap map({o, true, false, 2});
    InsertStats stats;
    map.insertDepthImage(depth.view(cam.fx, cam.fy, cam.cx, cam.cy, range_is_depth, T), &stats);
    EXPECT_EQ(stats.points, 64u * 48u - 4);  // the hole, NaN, infinity and −1 are not depths
    const double margin = 0.5 * std::sqrt(3.0) * 0.1;
    const Pose3D inv = T.inverse();
    std::size_t known = 0;
    for (int x = -30; x <= 36; ++x) {
      for (int y = -30; y <= 30; ++y) {
        for (int z = -20; z <= 40; ++z) {
          const Eigen::Vector3d centre = (Eigen::Vector3d(x, y, z).array() + 0.5) * 0.1;
          const Eigen::Vector3d p = inv.composePoint(centre);
          Occupancy expected = Occupancy::unknown;
          const double u = cam.cx - cam.fx * p.y() / p.x(), v = cam.cy - cam.fy * p.z() / p.x();
          const double c = std::floor(u + 0.5), r = std::floor(v + 0.5);
          if (p.x() > 0 && c >= 0 && r >= 0 && c < 64 && r < 48) {
            const float D = depth(int(r), int(c));
            const double zv = range_is_depth ? p.x() : p.norm();
            if (D > 0 && std::isfinite(D) && zv <= o.max_range_m) {
              if (zv < D - margin) {
                expected = Occupancy::free;
              } else if (zv <= D + margin && D <= o.max_range_m) {
                expected = Occupancy::occupied;
              }
            }
          }
          known += expected != Occupancy::unknown;
          ASSERT_EQ(map.stateAt(centre), expected) << "voxel " << x << " " << y << " " << z << " depth mode " << range_is_depth;
        }
      }
    }
    EXPECT_GT(known, 2000u);
    EXPECT_EQ(known, map.knownVoxelCount());
  }
}

// A noisy wall (σ = 3 cm at 5 cm voxels) scanned 20 times: the uncertainty-aware model, which
// spreads weighted hits over the range band and stops free space short of it, keeps more of its
// occupied voxels within one voxel of the true plane than the point-hit model does.
TEST(VoxelMap, RangeUncertaintyModelKeepsTheWallThinnerUnderNoise) {
  const float sigma = 0.03f, wall = 2.0f;
  auto occupied_near_plane = [&](SensorModel model) {
    OccupancyOptions o = opts(0.05);
    o.sensor_model = model;
    VoxelMap map({o, false});
    std::mt19937 rng(42);
    std::normal_distribution<float> noise(0.0f, sigma);
    for (int s = 0; s < 20; ++s) {
      Scan scan;
      scan.origin = Eigen::Vector3f(0.012f, 0.013f, 0.011f);
      for (float y = -1.0f; y <= 1.0f; y += 0.02f) {
        for (float z = -1.0f; z <= 1.0f; z += 0.02f) {
          const Eigen::Vector3f dir = (Eigen::Vector3f(wall, y, z) - scan.origin).normalized();
          const float range = (Eigen::Vector3f(wall, y, z) - scan.origin).norm() + noise(rng);
          scan.points.push_back(scan.origin + range * dir);
          scan.sigmas.push_back(sigma);
        }
      }
      map.insertScan(scan);
    }
    std::size_t near = 0, all = 0;
    map.forEachKnownVoxel([&](const VoxelIndex& i, const Voxel& v) {
      if (!map.isOccupied(v)) return;
      ++all;
      near += std::abs(map.centreOf(i).x() - wall) <= 0.05 + 0.025;
    });
    return double(near) / double(std::max<std::size_t>(all, 1));
  };
  const double point_hit = occupied_near_plane(SensorModel::point_hit);
  const double uncertain = occupied_near_plane(SensorModel::range_uncertainty);
  EXPECT_GT(uncertain, point_hit) << "point hit " << point_hit << ", uncertainty model " << uncertain;
}

// The vector free-space walker against forEachRayKey, key by key, on rays chosen to be awkward:
// random directions, axis-parallel and diagonal rays (steps of 0 and ties between axes), rays
// inside one voxel, rays from voxel borders, rays leaving the bit box (keys handed on), long
// and short rays mixed so that lanes refill at different times.
#include "PackedVoxelIndex.h"
#include "RayKernels.h"

#include <KernelLevelGuard.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <tuple>
#include <vector>

using namespace rangemap;
using Key = std::tuple<int, int, int>;

namespace {

std::vector<octomap::point3d> awkwardEnds(const octomap::point3d& origin) {
  std::vector<octomap::point3d> ends;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f), small(-0.02f, 0.02f);
  for (int i = 0; i < 3000; ++i) ends.push_back(origin + octomap::point3d(u(rng), u(rng), u(rng)));
  for (int i = 0; i < 300; ++i) ends.push_back(origin + octomap::point3d(small(rng), small(rng), small(rng)));
  for (float d : {0.05f, 0.1f, 1.0f, 3.3f, -2.5f}) {
    ends.push_back(origin + octomap::point3d(d, 0, 0));
    ends.push_back(origin + octomap::point3d(0, d, 0));
    ends.push_back(origin + octomap::point3d(0, 0, d));
    ends.push_back(origin + octomap::point3d(d, d, 0));
    ends.push_back(origin + octomap::point3d(d, d, d));
    ends.push_back(origin + octomap::point3d(-d, d, 0.5f * d));
  }
  ends.push_back(origin);
  return ends;
}

}  // namespace

TEST(RayKernels, VectorWalkerVisitsExactlyTheScalarKeys) {
  const OctoMapKeying keying(0.05);
  for (const octomap::point3d& origin : {octomap::point3d(0.0f, 0.0f, 0.0f), octomap::point3d(0.125f, -0.3f, 1.1f),
                                        octomap::point3d(0.05f, 0.1f, -0.15f)}) {
    const auto ends = awkwardEnds(origin);
    std::set<Key> expected;
    std::vector<OctoMapKeying::RayWalk> walks;
    for (const auto& e : ends) {
      OctoMapKeying::RayWalk w;
      ASSERT_TRUE(keying.startRay(origin, e, w));
      walks.push_back(w);
      keying.forEachRayKey(origin, e, [&](const octomap::OcTreeKey& k) { expected.emplace(k[0], k[1], k[2]); });
    }
    // A box that holds only part of the keys: the rest must come out through `outside`.
    octomap::OcTreeKey o;
    ASSERT_TRUE(keying.coordToKeyChecked(origin, o));
    // Also a box far longer in y, which keeps only the blocks crossed (the sparse layout).
    const Eigen::Vector3i lo(o[0] - 40, o[1] - 50, o[2] - 30), hi(o[0] + 60, o[1] + 45, o[2] + 70);
    const Eigen::Vector3i far_hi = hi + Eigen::Vector3i(0, 12000, 0);
    for (const KernelLevel level : test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
      const test::ScopedKernelLevel forced(level);
      for (const Eigen::Vector3i& box_hi : {hi, far_hi}) {
        for (const auto sharing : {detail::BitSetSharing::shared, detail::BitSetSharing::exclusive}) {
          detail::BlockBitSet bits(lo, box_hi);
          ASSERT_EQ(bits.dense(), box_hi == hi);
          // On the dense set, also with the walks stepped by number marked in raster order.
          const bool raster = bits.dense() && sharing == detail::BitSetSharing::shared;
          detail::LinearBits linear(bits);
          std::set<Key> got, outside;
          detail::markRayKeys(walks.data(), walks.size(), &bits,
                              [&](const octomap::OcTreeKey& k) { outside.emplace(k[0], k[1], k[2]); }, sharing,
                              raster ? &linear : nullptr);
          if (raster) linear.unite(bits, 0, bits.blockCount());
          bits.forEach([&](const Eigen::Vector3i& v) { got.emplace(v.x(), v.y(), v.z()); });
          EXPECT_FALSE(outside.empty());
          for (const Key& k : outside) {
            EXPECT_FALSE(bits.contains({std::get<0>(k), std::get<1>(k), std::get<2>(k)}));
            got.insert(k);
          }
          EXPECT_EQ(got, expected) << kernelLevelName(level) << (bits.dense() ? ", all blocks" : ", sparse")
                                   << (sharing == detail::BitSetSharing::shared ? ", shared" : ", exclusive")
                                   << (raster ? ", raster order" : "");
        }
      }
    }
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

// What the vector walker's bit numbers rely on (BitNumbering::holds): an OctoMap walk's keys
// lie, on each axis, between its start's and two past its end's. Ends on and beside voxel
// borders (where rounding decides), rays along and close to the axes and diagonals, and rays
// across most of the key range, where the float direction errs the most in voxels.
TEST(RayKernels, OctoMapWalksStayWithinTwoVoxelsOfTheirEnds) {
  const OctoMapKeying keying(0.05);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> voxel(-300, 300), far(-30000, 30000), pick(0, 4);
  const float nudges[] = {0.0f, 1e-6f, -1e-6f, 1e-4f, -1e-4f};
  auto nearBorder = [&](int k, float scale) { return (float(k) + nudges[pick(rng)] * scale) * 0.05f; };
  int widest = 0, rays = 0;
  auto check = [&](const octomap::point3d& origin, const octomap::point3d& end) {
    octomap::OcTreeKey o, e;
    if (!keying.coordToKeyChecked(origin, o) || !keying.coordToKeyChecked(end, e)) return;
    ++rays;
    keying.forEachRayKey(origin, end, [&](const octomap::OcTreeKey& k) {
      for (int a = 0; a < 3; ++a) {
        const int from = std::min(int(o[a]), int(e[a])), to = std::max(int(o[a]), int(e[a]));
        widest = std::max({widest, from - int(k[a]), int(k[a]) - to});
      }
    });
  };
  for (int i = 0; i < 20000; ++i) {
    const octomap::point3d origin(unit(rng), unit(rng), unit(rng));
    // Short rays ending on or beside a border, some along an axis or a diagonal.
    octomap::point3d end(nearBorder(voxel(rng), 1), nearBorder(voxel(rng), 1), nearBorder(voxel(rng), 1));
    if (i % 5 == 1) end = octomap::point3d(end.x(), origin.y(), origin.z());
    if (i % 5 == 2) end = origin + octomap::point3d(1, 1, 1) * (end.x() - origin.x()) + octomap::point3d(0, 1e-6f, 0);
    check(origin, end);
  }
  for (int i = 0; i < 60; ++i) {
    const octomap::point3d origin(unit(rng), unit(rng), unit(rng));
    check(origin, octomap::point3d(nearBorder(far(rng), 100), nearBorder(far(rng), 100), nearBorder(voxel(rng), 1)));
  }
  EXPECT_GT(rays, 19000);
  EXPECT_LE(widest, 2);
  // The margin is needed: some walks pass their end's voxel.
  EXPECT_GE(widest, 1);
}

// What the vector walker's countdown relies on (RayWalk::steps): a walk whose end point lies
// inside its voxel by sureEndMargin ends by meeting that voxel after exactly `steps` steps, one
// per border between the keys. Ends just beyond and just within the margin on each side, on
// borders, rays along axes and diagonals, short ones and ones across most of the key range.
TEST(RayKernels, SureStepsAreTheStepsOfOctoMapWalks) {
  const OctoMapKeying keying(0.05);
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> voxel(-300, 300), far(-30000, 30000), pick(0, 6);
  int sure = 0, unsure = 0, near_margin = 0;
  auto check = [&](const octomap::point3d& origin, const octomap::point3d& end) {
    octomap::OcTreeKey o, e;
    if (!keying.coordToKeyChecked(origin, o) || !keying.coordToKeyChecked(end, e) || o == e) return;
    OctoMapKeying::RayWalk walk;
    ASSERT_TRUE(keying.startRay(origin, end, walk));
    if (walk.steps == 0) {
      ++unsure;
      return;
    }
    ++sure;
    std::uint32_t taken = 1;
    while (OctoMapKeying::nextRayKey(walk)) ++taken;
    ASSERT_EQ(taken, walk.steps) << "origin " << origin << " end " << end;
    ASSERT_TRUE(walk.current == walk.end) << "origin " << origin << " end " << end;  // met the end, not cut by length
  };
  // An end at key k on each axis, placed `m` margins (of a ray of about this length) inside its
  // voxel from the lower or the upper border, or on a border.
  auto endNear = [&](int kx, int ky, int kz, float length_voxels) {
    const double margin = 1e-5 * (double(length_voxels) + 1.0);
    const double places[] = {0.0, 0.5 * margin, 0.99 * margin, 1.05 * margin, 3 * margin, 0.5, 1e-7};
    octomap::point3d p;
    const int k[3] = {kx, ky, kz};
    for (int a = 0; a < 3; ++a) {
      const double inside = places[pick(rng)];
      const double at = (pick(rng) % 2) ? double(k[a]) + inside : double(k[a] + 1) - inside;
      p(a) = float(at * 0.05);
    }
    return p;
  };
  for (int i = 0; i < 20000; ++i) {
    const octomap::point3d origin(unit(rng), unit(rng), unit(rng));
    octomap::point3d end = endNear(voxel(rng), voxel(rng), voxel(rng), 300);
    if (i % 5 == 1) end = octomap::point3d(end.x(), origin.y(), origin.z());
    if (i % 5 == 2) end = origin + octomap::point3d(1, 1, 1) * (end.x() - origin.x());
    check(origin, end);
  }
  for (int i = 0; i < 200; ++i) {
    const octomap::point3d origin(unit(rng), unit(rng), unit(rng));
    check(origin, endNear(far(rng), far(rng), voxel(rng), 40000));
  }
  // The ends that land just beyond the margin (float rounding moves some inside it) are sure.
  for (int i = 0; i < 2000; ++i) {
    const octomap::point3d origin(unit(rng), unit(rng), unit(rng));
    const octomap::point3d end(float((voxel(rng) + 0.5) * 0.05), float((voxel(rng) + 0.5) * 0.05), float((voxel(rng) + 0.5) * 0.05));
    OctoMapKeying::RayWalk walk;
    if (!keying.startRay(origin, end, walk) || walk.current == walk.end) continue;
    ++near_margin;
    EXPECT_GT(walk.steps, 0u) << "an end at its voxel's centre is sure";
  }
  EXPECT_GT(sure, 4000);
  EXPECT_GT(unsure, 10000);
  EXPECT_GT(near_margin, 1900);
}

// The same for VoxelMap's walks (first and last voxel included): random rays around negative
// and positive coordinates, axis-parallel and diagonal ones, zero-length ones, and a box that
// leaves some voxels to `outside`.
TEST(RayKernels, VectorVoxelWalkerVisitsExactlyTheScalarVoxels) {
  const double res = 0.05;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (const Eigen::Vector3d& origin : {Eigen::Vector3d(0.01, 0.02, 0.03), Eigen::Vector3d(-1.234, 0.5, -0.75)}) {
    std::vector<Eigen::Vector3d> ends;
    for (int i = 0; i < 3000; ++i) ends.push_back(origin + Eigen::Vector3d(u(rng), u(rng), u(rng)));
    for (double d : {0.0, 0.05, 0.5, -1.7}) {
      ends.push_back(origin + Eigen::Vector3d(d, 0, 0));
      ends.push_back(origin + Eigen::Vector3d(0, d, d));
      ends.push_back(origin + Eigen::Vector3d(d, -d, d));
    }
    VoxelIndex io;
    ASSERT_TRUE(voxelIndexOf(origin, 1 / res, io));
    std::set<Key> expected;
    std::vector<VoxelWalk> walks;
    for (const auto& e : ends) {
      VoxelIndex ie;
      ASSERT_TRUE(voxelIndexOf(e, 1 / res, ie));
      walks.push_back(startVoxelWalk(origin, e, res, io, ie));
      walkVoxels(origin, e, res, io, ie, [&](const VoxelIndex& v) {
        expected.emplace(v.x(), v.y(), v.z());
        return true;
      });
    }
    // A box of all its blocks, and one far longer in x that keeps only the blocks crossed.
    const Eigen::Vector3i lo = io.array() - 40, hi = io.array() + 50;
    const Eigen::Vector3i far_hi = hi + Eigen::Vector3i(10000, 0, 0);
    for (const KernelLevel level : test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
      const test::ScopedKernelLevel forced(level);
      for (const Eigen::Vector3i& box_hi : {hi, far_hi}) {
        for (const auto sharing : {detail::BitSetSharing::shared, detail::BitSetSharing::exclusive}) {
          detail::BlockBitSet bits(lo, box_hi);
          ASSERT_EQ(bits.dense(), box_hi == hi);
          std::set<Key> got;
          std::size_t outside = 0;
          detail::markVoxelWalks(walks.data(), walks.size(), &bits, [&](const VoxelIndex& v) {
            EXPECT_FALSE(bits.contains(v));
            got.emplace(v.x(), v.y(), v.z());
            ++outside;
          }, sharing);
          bits.forEach([&](const Eigen::Vector3i& v) { got.emplace(v.x(), v.y(), v.z()); });
          EXPECT_GT(outside, 0u);
          EXPECT_EQ(got, expected) << kernelLevelName(level) << (bits.dense() ? ", all blocks" : ", sparse")
                                   << (sharing == detail::BitSetSharing::shared ? ", shared" : ", exclusive");
        }
      }
    }
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

// The batch ray set-up gives computeRayKeys' walk bit for bit: keys, steps, distances, length,
// and whether the ray is traced (ends outside the key range are not; their walks have no
// step), and lists the first traced ray of every run of equal end keys.
TEST(RayKernels, BatchRayStartEqualsStartRay) {
  const OctoMapKeying keying(0.05);
  const octomap::point3d origin(0.125f, -0.3f, 1.1f);
  auto ends = awkwardEnds(origin);
  ends.push_back(octomap::point3d(5000.0f, 0.0f, 0.0f));  // beyond the key range at 5 cm
  ends.push_back(octomap::point3d(0.0f, -1700.0f, 0.0f));
  ends.insert(ends.begin() + 3, octomap::point3d(0.0f, 0.0f, 2000.0f));  // in the vector code's first eight
  for (const KernelLevel level : test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
    const test::ScopedKernelLevel forced(level);
    std::vector<OctoMapKeying::RayWalk> walks(ends.size());
    std::unique_ptr<bool[]> traced(new bool[ends.size()]);
    std::vector<std::uint32_t> end_runs(ends.size());
    const detail::RayStarts found = detail::startRays(keying, origin, ends.data(), ends.size(), walks.data(), traced.get(), end_runs.data());
    end_runs.resize(found.end_runs);
    std::size_t untraced = 0;
    std::vector<std::uint32_t> expected_runs;
    octomap::OcTreeKey last_end;
    for (std::size_t i = 0; i < ends.size(); ++i) {
      OctoMapKeying::RayWalk expected;
      ASSERT_EQ(traced[i], keying.startRay(origin, ends[i], expected)) << "ray " << i;
      if (!traced[i]) {
        ++untraced;
        EXPECT_TRUE(walks[i].current == walks[i].end) << "an untraced ray has no step: ray " << i << ", " << kernelLevelName(level);
        last_end = walks[i].current;
        continue;
      }
      if (i == 0 || !(expected.end == last_end)) expected_runs.push_back(std::uint32_t(i));
      last_end = expected.end;
      ASSERT_TRUE(walks[i].current == expected.current && walks[i].end == expected.end) << "ray " << i;
      if (expected.current == expected.end) continue;  // no walk: the rest is not used
      for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(walks[i].step[a], expected.step[a]) << "ray " << i;
        EXPECT_EQ(walks[i].t_max[a], expected.t_max[a]) << "ray " << i;
        EXPECT_EQ(walks[i].t_delta[a], expected.t_delta[a]) << "ray " << i;
      }
      EXPECT_EQ(walks[i].length, expected.length) << "ray " << i;
      EXPECT_EQ(walks[i].steps, expected.steps) << "ray " << i;
    }
    EXPECT_EQ(found.untraced, untraced);
    EXPECT_EQ(untraced, 3u);
    EXPECT_EQ(end_runs, expected_runs);
    EXPECT_LT(expected_runs.size(), ends.size() - untraced);  // some neighbours share an end voxel
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

// Point keys against coordToKeyChecked, point by point, with both kernels: coordinates on voxel
// borders and at the ends of the key range (2^15 voxels either side), just beyond them, NaN and
// infinities, runs of points in one voxel (a key written once a run), in a count that is no
// multiple of eight (the vector kernel's scalar tail).
// At 0.5 m the range's ends are exact floats: ±16384 m scale to ±32768 exactly (the lower one a
// key, the upper one not).
void expectPointKeysEqualCoordToKeyChecked(double res);

TEST(RayKernels, PointKeysEqualCoordToKeyChecked) {
  for (double res : {0.05, 0.5}) {
    SCOPED_TRACE("resolution " + std::to_string(res));
    expectPointKeysEqualCoordToKeyChecked(res);
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

void expectPointKeysEqualCoordToKeyChecked(double res) {
  const OctoMapKeying keying(res);
  std::vector<Eigen::Vector3f> points;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  const float edge = float(32768 * res), nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (float c : {0.0f, -0.0f, 0.05f, -0.05f, 0.1f, -0.15f, edge, -edge, std::nextafter(edge, 0.0f), std::nextafter(-edge, 0.0f),
                  std::nextafter(edge, 2 * edge), std::nextafter(-edge, -2 * edge), nan, inf, -inf, 1e30f}) {
    points.emplace_back(c, 0.3f, -0.2f);
    points.emplace_back(0.3f, c, -0.2f);
    points.emplace_back(0.3f, -0.2f, c);
  }
  // Runs of one voxel (neighbouring pixels), across the vector code's groups of eight, and a
  // run broken by a point without a key.
  for (int i = 0; i < 40; ++i) points.emplace_back(1.0f + 1e-4f * float(i % 7), 2.0f, 3.0f + (i < 20 ? 0.0f : 0.5f));
  points.emplace_back(nan, 0.0f, 0.0f);
  points.emplace_back(1.0f, 2.0f, 3.5f);
  for (int i = 0; i < 12; ++i) points.push_back(points[std::size_t(i) * 5]);
  points.emplace_back(1.0f, 2.0f, 3.0f);  // a tail of a few points
  std::vector<std::uint64_t> expected_keys;
  std::size_t outside = 0;
  KeyBox box;
  std::uint64_t previous = detail::kNoPointKey;
  for (const Eigen::Vector3f& p : points) {
    octomap::OcTreeKey expected;
    std::uint64_t key = detail::kNoPointKey;
    if (keying.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), expected)) {
      box.add(voxelIndexOfKey(expected));
      key = detail::packVoxelIndex(voxelIndexOfKey(expected));
      if (key != previous) expected_keys.push_back(key);
    } else {
      ++outside;
    }
    previous = key;
  }
  EXPECT_GT(outside, 10u);
  EXPECT_LE(expected_keys.size() + outside + 38, points.size());  // the runs give their keys once
  for (const KernelLevel level : test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
    const test::ScopedKernelLevel forced(level);
    std::vector<std::uint64_t> keys(points.size());
    const detail::PointKeys found = detail::keysOfPoints(keying, points.data(), points.size(), keys.data());
    keys.resize(found.written);
    EXPECT_EQ(keys, expected_keys) << kernelLevelName(level);
    EXPECT_EQ(found.outside, outside);
    EXPECT_EQ(found.box.lo, box.lo);
    EXPECT_EQ(found.box.hi, box.hi);
  }
}

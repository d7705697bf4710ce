// The per-point end-voxel kernel, scalar and AVX2, against voxelIndexOf, point by point:
// ordinary, negative, boundary, NaN, infinite and out-of-range coordinates, and every length
// modulo the vector width.
#include "DistinctEnds.h"
#include "EndVoxels.h"
#include "PackedVoxelIndex.h"

#include <KernelLevelGuard.h>

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

using namespace rangemap;

namespace {
void expectKernelAgreesWithVoxelIndexOf(const std::vector<Eigen::Vector3f>& points);
}  // namespace

TEST(EndVoxels, KernelAgreesWithVoxelIndexOf) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coord(-30.0f, 30.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 5000; ++i) points.emplace_back(coord(rng), coord(rng), coord(rng));
  for (float special : {0.0f, -0.0f, 0.05f, -0.05f, 0.0499999f, -1e-9f, nan, inf, -inf, 1e7f, -1e7f, 52428.75f, -52428.75f}) {
    points.emplace_back(special, 1.0f, -1.0f);
    points.emplace_back(2.0f, special, 3.0f);
    points.emplace_back(-4.0f, 5.0f, special);
  }
  for (const KernelLevel level : test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx2})) {
    SCOPED_TRACE(kernelLevelName(level));
    const test::ScopedKernelLevel forced(level);
    expectKernelAgreesWithVoxelIndexOf(points);
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx2);
}

namespace {
void expectKernelAgreesWithVoxelIndexOf(const std::vector<Eigen::Vector3f>& points) {
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{4}, std::size_t{7}, points.size()}) {
    std::vector<std::uint64_t> ends(n);
    const detail::EndVoxelBox box = detail::packEndVoxels(points.data(), n, 20.0, ends.data());
    std::size_t valid = 0;
    VoxelIndex lo = VoxelIndex::Constant(std::numeric_limits<int>::max()), hi = VoxelIndex::Constant(std::numeric_limits<int>::min());
    for (std::size_t i = 0; i < n; ++i) {
      VoxelIndex expected;
      if (!voxelIndexOf(points[i], 20.0, expected)) {
        EXPECT_EQ(ends[i], detail::kNoEnd) << "point " << i << ": " << points[i].transpose();
        continue;
      }
      ASSERT_NE(ends[i], detail::kNoEnd) << "point " << i << ": " << points[i].transpose();
      EXPECT_EQ(detail::unpackVoxelIndex(ends[i]), expected) << "point " << i << ": " << points[i].transpose();
      lo = lo.cwiseMin(expected);
      hi = hi.cwiseMax(expected);
      ++valid;
    }
    EXPECT_EQ(box.valid, valid);
    if (valid > 0) {
      EXPECT_EQ(box.box.lo, lo);
      EXPECT_EQ(box.box.hi, hi);
    }
  }
}
}  // namespace

// packEndRun, the per-point pass of a scan's distinct ends (end voxel, cut at max range, repeats
// in a row dropped), in its AVX-512 form and its scalar one: the same box, counts and set of
// ends, with and without max range, for points that repeat their voxel in runs (a depth image's
// neighbours), NaN, out-of-range and far points, every length modulo the vector width.
TEST(EndVoxels, EndRunsAgreeAcrossKernels) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coord(-6.0f, 6.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3f p(coord(rng), coord(rng), coord(rng));
    for (int r = 0; r < 1 + i % 5; ++r) points.push_back(p + Eigen::Vector3f::Constant(0.001f * float(r)));
    if (i % 97 == 0) points.emplace_back(nan, 1.0f, 2.0f);
    if (i % 89 == 0) points.emplace_back(1e7f, 0.0f, 0.0f);
    if (i % 83 == 0) points.push_back(p);  // after an invalid point: the same voxel again
  }
  const Eigen::Vector3d origin(0.3, -0.2, 0.1);
  // Points at the max range (4 m) and just inside and beyond it, where a vector range test with
  // too wide or too narrow a margin would cut the wrong ones.
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d direction = Eigen::Vector3d(coord(rng), coord(rng), coord(rng)).normalized();
    for (const double offset : {-1e-4, -1e-6, 0.0, 1e-6, 1e-4, 1e-3}) points.push_back((origin + (4.0 + offset) * direction).cast<float>());
  }
  using Result = std::tuple<KeyBox, std::size_t, std::size_t, std::set<std::uint64_t>, std::size_t>;
  const auto run = [&](std::size_t n, double max_range) {
    std::vector<std::uint64_t> ends(n + 3, 0);
    const detail::EndBox box = detail::packEndRun(points.data(), n, origin, max_range, 20.0, ends.data(), 3);
    EXPECT_EQ(box.runs.size(), 1u);
    EXPECT_EQ(box.runs[0].begin, 3u);
    const std::set<std::uint64_t> keys(ends.begin() + 3, ends.begin() + 3 + std::ptrdiff_t(box.runs[0].count));
    EXPECT_EQ(keys.count(detail::kNoEnd), 0u);
    return Result{box.box, box.valid, box.clipped, keys, box.runs[0].count};
  };
  for (const double max_range : {-1.0, 4.0}) {
    for (const std::size_t n : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{13}, points.size()}) {
      SCOPED_TRACE("max range " + std::to_string(max_range) + ", n " + std::to_string(n));
      Result scalar, vector;
      {
        const test::ScopedKernelLevel forced(KernelLevel::scalar);
        scalar = run(n, max_range);
      }
      vector = run(n, max_range);
      EXPECT_EQ(std::get<0>(vector).lo, std::get<0>(scalar).lo);
      EXPECT_EQ(std::get<0>(vector).hi, std::get<0>(scalar).hi);
      EXPECT_EQ(std::get<1>(vector), std::get<1>(scalar));
      EXPECT_EQ(std::get<2>(vector), std::get<2>(scalar));
      EXPECT_EQ(std::get<3>(vector), std::get<3>(scalar));
      EXPECT_LT(std::get<4>(scalar), std::max<std::size_t>(n, 1) * 2 / 3 + 8);  // repeats were dropped
      if (n == points.size()) {
        EXPECT_EQ(std::get<2>(scalar) > 0, max_range > 0);
      }
    }
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

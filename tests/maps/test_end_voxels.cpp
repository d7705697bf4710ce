// The per-point end-voxel kernel, scalar and AVX2, against voxelIndexOf, point by point:
// ordinary, negative, boundary, NaN, infinite and out-of-range coordinates, and every length
// modulo the vector width.
#include "EndVoxels.h"
#include "PackedVoxelIndex.h"

#include <KernelLevelGuard.h>

#include <gtest/gtest.h>

#include <limits>
#include <random>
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

// The one switch every vector kernel obeys: forced levels are seen, given back, refused above
// the CPU, and read from RANGEMAP_KERNEL at start-up.
#include <KernelLevelGuard.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

using namespace rangemap;

TEST(KernelLevel, ForcedLevelIsSeenAndGivenBack) {
  if (std::getenv("RANGEMAP_KERNEL")) GTEST_SKIP() << "RANGEMAP_KERNEL is set: the automatic level is not the CPU's";
  EXPECT_EQ(kernelLevel(), cpuKernelLevel());
  {
    const test::ScopedKernelLevel forced(KernelLevel::scalar);
    EXPECT_EQ(kernelLevel(), KernelLevel::scalar);
    EXPECT_TRUE(kernelsMayUse(KernelLevel::scalar));
    EXPECT_FALSE(kernelsMayUse(KernelLevel::avx2));
    EXPECT_FALSE(kernelsMayUse(KernelLevel::avx512));
  }
  EXPECT_EQ(kernelLevel(), cpuKernelLevel());
}

TEST(KernelLevel, GuardGivesTheLevelBackWhenATestEndsEarly) {
  auto leave_early = [] {
    const test::ScopedKernelLevel forced(KernelLevel::scalar);
    throw std::runtime_error("an assertion failed");
  };
  EXPECT_THROW(leave_early(), std::runtime_error);
  EXPECT_EQ(kernelLevel(), cpuKernelLevel());
}

TEST(KernelLevel, LevelAboveTheCpuIsRefused) {
  if (cpuKernelLevel() == KernelLevel::avx512) {
    GTEST_SKIP() << "this CPU runs every level: there is none above it to refuse";
  }
  const KernelLevel above = cpuKernelLevel() == KernelLevel::scalar ? KernelLevel::avx2 : KernelLevel::avx512;
  EXPECT_THROW(forceKernelLevel(above), std::invalid_argument);
  EXPECT_EQ(kernelLevel(), cpuKernelLevel());
}

TEST(KernelLevel, NamesAreTheEnvironmentValues) {
  EXPECT_STREQ(kernelLevelName(KernelLevel::scalar), "scalar");
  EXPECT_STREQ(kernelLevelName(KernelLevel::avx2), "avx2");
  EXPECT_STREQ(kernelLevelName(KernelLevel::avx512), "avx512");
}

// Run by ctest with RANGEMAP_KERNEL=scalar (tests/core/CMakeLists.txt).
TEST(KernelLevelEnvironment, ScalarFromEnvironment) {
  const char* forced = std::getenv("RANGEMAP_KERNEL");
  if (!forced || std::strcmp(forced, "scalar") != 0) GTEST_SKIP() << "run with RANGEMAP_KERNEL=scalar";
  EXPECT_EQ(kernelLevel(), KernelLevel::scalar);
  forceKernelLevel(std::nullopt);  // back to the environment's choice, not the CPU's
  EXPECT_EQ(kernelLevel(), KernelLevel::scalar);
}

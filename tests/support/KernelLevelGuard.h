#pragma once

#include <rangemap/core/KernelLevel.h>

#include <optional>
#include <vector>

namespace rangemap::test {

/// Forces every vector kernel down to `level` for the guard's lifetime and gives the choice back
/// after, also when an assertion leaves the test early.
class ScopedKernelLevel {
 public:
  explicit ScopedKernelLevel(KernelLevel level) { forceKernelLevel(level); }
  ~ScopedKernelLevel() { forceKernelLevel(std::nullopt); }
  ScopedKernelLevel(const ScopedKernelLevel&) = delete;
  ScopedKernelLevel& operator=(const ScopedKernelLevel&) = delete;
};

/// Whether this CPU runs the kernels of `level`.
inline bool cpuRuns(KernelLevel level) { return cpuKernelLevel() >= level; }

/// The levels `wanted` that this CPU runs, in order (scalar always).
inline std::vector<KernelLevel> levelsThisCpuRuns(std::initializer_list<KernelLevel> wanted) {
  std::vector<KernelLevel> out;
  for (KernelLevel level : wanted) {
    if (cpuRuns(level)) out.push_back(level);
  }
  return out;
}

}  // namespace rangemap::test

/// Ends a test that held a vector kernel to the scalar one as skipped, with the reason, when the
/// CPU cannot run that kernel: such a test never passes silently.
#define RANGEMAP_SKIP_UNLESS_CPU_RUNS(level)                                                           \
  do {                                                                                                 \
    if (!::rangemap::test::cpuRuns(level))                                                             \
      GTEST_SKIP() << "this CPU does not run " << ::rangemap::kernelLevelName(level)                   \
                   << " kernels: only the scalar kernel was checked, not the vector one";             \
  } while (false)

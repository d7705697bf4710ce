#pragma once

// For white-box tests of the maps library (its private maps/src on the include path).
#include "RayKernels.h"

namespace rangemap::test {

/// Forces a free-space walker for the guard's lifetime and gives the choice back to the CPU
/// after, also when an assertion leaves the test early.
class ScopedRayKernel {
 public:
  explicit ScopedRayKernel(detail::RayKernel kernel) { detail::setRayKernel(kernel); }
  ~ScopedRayKernel() { detail::setRayKernel(detail::RayKernel::automatic); }
  ScopedRayKernel(const ScopedRayKernel&) = delete;
  ScopedRayKernel& operator=(const ScopedRayKernel&) = delete;
};

/// Whether this CPU runs the AVX-512 walkers.
inline bool cpuRunsVectorRayKernel() {
  const ScopedRayKernel automatic(detail::RayKernel::automatic);
  return detail::activeRayKernel() == detail::RayKernel::avx512;
}

/// Ends a test that checked the scalar walker as skipped, with the reason, when the CPU has no
/// vector walker to hold to it: such a test never passes silently.
#define RANGEMAP_SKIP_WITHOUT_VECTOR_RAY_KERNEL()                                              \
  do {                                                                                          \
    if (!::rangemap::test::cpuRunsVectorRayKernel())                                            \
      GTEST_SKIP() << "this CPU has no AVX-512: only the scalar walker was checked, not the vector one"; \
  } while (false)

}  // namespace rangemap::test

#pragma once

#include <optional>

namespace rangemap {

/// The instruction sets the hand-vectorised kernels (depth projection, free-space walkers, end
/// voxels, bit counting) may use. Every kernel gives the same result, bit for bit, at every
/// level; the level only changes how fast. Ordered: a CPU that runs a level runs those below.
enum class KernelLevel {
  scalar,  ///< portable code only
  avx2,    ///< AVX2 and POPCNT
  avx512,  ///< AVX-512 F, BW and VL
};

/// The highest level this CPU runs, detected once.
KernelLevel cpuKernelLevel();

/// The level every kernel uses now: the CPU's, or the one forced by forceKernelLevel or, at
/// start-up, by the environment variable RANGEMAP_KERNEL=scalar|avx2|avx512 (a level above the
/// CPU's is lowered to it). Cheap enough to ask per batch of work.
KernelLevel kernelLevel();

/// Whether kernels may use `level`'s instructions now.
inline bool kernelsMayUse(KernelLevel level) { return kernelLevel() >= level; }

/// Caps every kernel at `level` process-wide, or gives the choice back (nullopt: the CPU's level,
/// or RANGEMAP_KERNEL's).
/// For tests that hold the vector kernels to the scalar ones, and for benchmarks. Throws
/// std::invalid_argument for a level this CPU cannot run. Not meant to be called while kernels
/// run on other threads (they may see either level, both correct).
void forceKernelLevel(std::optional<KernelLevel> level);

/// "scalar", "avx2" or "avx512".
const char* kernelLevelName(KernelLevel level);

}  // namespace rangemap

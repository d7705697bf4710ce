#include <rangemap/core/KernelLevel.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rangemap {
namespace {

KernelLevel detectCpuKernelLevel() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl")) {
    return KernelLevel::avx512;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) return KernelLevel::avx2;
#endif
  return KernelLevel::scalar;
}

/// RANGEMAP_KERNEL's level, capped at the CPU's; the CPU's when unset. An unknown name is
/// ignored rather than thrown at static-initialisation time, where nobody could catch it.
KernelLevel startupKernelLevel() {
  const KernelLevel cpu = cpuKernelLevel();
  const char* forced = std::getenv("RANGEMAP_KERNEL");
  if (!forced) return cpu;
  for (KernelLevel level : {KernelLevel::scalar, KernelLevel::avx2, KernelLevel::avx512}) {
    if (std::strcmp(forced, kernelLevelName(level)) == 0) return level < cpu ? level : cpu;
  }
  return cpu;
}

KernelLevel automaticKernelLevel() {
  static const KernelLevel level = startupKernelLevel();
  return level;
}

std::atomic<KernelLevel>& currentLevel() {
  static std::atomic<KernelLevel> level{automaticKernelLevel()};
  return level;
}

}  // namespace

KernelLevel cpuKernelLevel() {
  static const KernelLevel level = detectCpuKernelLevel();
  return level;
}

KernelLevel kernelLevel() { return currentLevel().load(std::memory_order_relaxed); }

void forceKernelLevel(std::optional<KernelLevel> level) {
  if (level && *level > cpuKernelLevel()) {
    throw std::invalid_argument(std::string("forceKernelLevel: this CPU cannot run ") + kernelLevelName(*level) +
                                " (it runs up to " + kernelLevelName(cpuKernelLevel()) + ")");
  }
  currentLevel().store(level ? *level : automaticKernelLevel(), std::memory_order_relaxed);
}

const char* kernelLevelName(KernelLevel level) {
  switch (level) {
    case KernelLevel::scalar: return "scalar";
    case KernelLevel::avx2: return "avx2";
    case KernelLevel::avx512: return "avx512";
  }
  return "unknown";
}

}  // namespace rangemap

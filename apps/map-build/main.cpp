// map-build: the batch mapper. Reads a log of range/depth observations and their poses and
// writes maps; all algorithms live in the rangemap libraries.
#include "Cli.h"
#include "Executors.h"
#include "Planner.h"
#include "Run.h"
#include "TileSteps.h"

#include <rangemap/files/FileError.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>
#include <exception>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace {

/// Keeps the per-scan scratch (ray bit sets of up to 8 MB, point buffers) in the heap between
/// scans: by default glibc maps such buffers afresh and returns them on free, so each scan paid
/// its page faults again (a third of map-build at 2 cm on the TUM frames). One arena: the
/// pipeline's threads hand buffers to each other, and more arenas only held more memory.
void keepScratchMemoryBetweenScans() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  mallopt(M_ARENA_MAX, 1);
#endif
}

void* below_the_first_huge_page = nullptr;  // kept for the process's life, never touched

/// Transparent huge pages for the heap, as glibc's tunable glibc.malloc.hugetlb=1 gives them
/// (which a process cannot set for itself): the heap's first 240 MB are taken from the system
/// at once (in pieces below the mmap threshold, so from the heap itself), advised MADV_HUGEPAGE
/// and given back to malloc, which keeps them (the trim threshold is above them). Scans, bit
/// sets and map blocks then fault in 2 MB at a time instead of 4 KB; on this kind of VM each
/// fault costs microseconds, and map-build took ~4700 of them on the 60 TUM frames at 5 cm
/// (about 1200 with huge pages). Nothing is resident until touched. Without THP it changes nothing.
void adviseHugePagesForTheHeap() {
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kPiece = std::size_t{30} << 20, kPieces = 8, kHuge = std::size_t{2} << 20;
  mallopt(M_TRIM_THRESHOLD, int((kPiece * kPieces) + (std::size_t{64} << 20)));
  void* pieces[kPieces] = {};
  // Memory below the break has been touched in 4 KB pages already (start-up code allocated and
  // freed ~600 KB there): a 2 MB block with one such page never becomes a huge page.
  const auto touched_end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::uintptr_t lo = UINTPTR_MAX, hi = 0;  // the pieces follow each other at the heap's top
  for (void*& p : pieces) {
    p = std::malloc(kPiece);
    if (!p) break;
    lo = std::min(lo, reinterpret_cast<std::uintptr_t>(p));
    hi = std::max(hi, reinterpret_cast<std::uintptr_t>(p) + kPiece);
  }
  const std::uintptr_t begin = (std::max(lo, touched_end) + kHuge - 1) & ~(kHuge - 1), end = hi & ~(kHuge - 1);
  if (hi > 0 && end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: failure is harmless
  // The freed pieces coalesce into the heap's top, and malloc carves from its low end: the first
  // scan buffers would fill the unadvised memory below `begin` in 4 KB faults (about 230 to 500:
  // the first megabyte or two every run touches). So the first piece is kept, shrunk in place to
  // end there: a pad never touched.
  const bool first_is_lowest = pieces[0] && reinterpret_cast<std::uintptr_t>(pieces[0]) == lo;
  void* pad = first_is_lowest && begin > lo ? std::realloc(pieces[0], begin - lo) : nullptr;
  if (pad) {
    below_the_first_huge_page = pad;
    pieces[0] = nullptr;
  }
  for (void* p : pieces) std::free(p);
#endif
}

namespace app = rangemap::app;

bool tileable(const app::MapBuildConfig& config) {
  try {
    app::checkTileable(config);
    return true;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "map-build: usage error: %s\n", e.what());
    return false;
  }
}

/// `map-build plan|tile|merge ...`: one step of a tiled build.
int runStep(const std::string& step, int argc, char** argv) {
  int exit_code = 0;
  const bool request = step == "plan" && std::any_of(argv + 1, argv + argc, [](const char* a) { return std::string(a) == "--request"; });
  if (step == "plan" && !request) {
    auto config = app::parseCommandLine(argc, argv, exit_code, true);
    if (!config) return exit_code;
    if (!tileable(*config)) return 2;
    return app::runPlan(*config, config->tiling.plan_dir);
  }
  const auto args = app::parseTileStep(step, argc, argv, exit_code);
  if (!args) return exit_code;
  if (step == "tile") return app::runTile(args->plan_dir, *args->group, args->threads, args->quiet);
  if (step == "merge") return app::runMerge(args->plan_dir, args->quiet);
  return app::runPlanRequest(args->plan_dir, args->quiet);
}

}  // namespace

int main(int argc, char** argv) {
  keepScratchMemoryBetweenScans();
  adviseHugePagesForTheHeap();
  int exit_code = 0;
  try {
    const std::string first = argc > 1 ? argv[1] : "";
    if (first == "plan" || first == "tile" || first == "merge") return runStep(first, argc - 1, argv + 1);
    const auto config = app::parseCommandLine(argc, argv, exit_code);
    if (!config) return exit_code;
    if (!config->tiling.executor.empty()) return tileable(*config) ? app::runTiled(*config) : 2;
    return app::run(*config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "map-build: error: %s\n", e.what());
    return 1;
  }
}

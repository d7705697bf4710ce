// map-build: the batch mapper. Reads a log of range/depth observations and their poses and
// writes maps; all algorithms live in the rangemap libraries.
#include "Cli.h"
#include "Run.h"

#include <rangemap/files/FileError.h>

#include <cstdio>
#include <exception>

#if defined(__GLIBC__)
#include <malloc.h>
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

}  // namespace

int main(int argc, char** argv) {
  keepScratchMemoryBetweenScans();
  int exit_code = 0;
  const auto config = rangemap::app::parseCommandLine(argc, argv, exit_code);
  if (!config) return exit_code;
  try {
    return rangemap::app::run(*config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "map-build: error: %s\n", e.what());
    return 1;
  }
}

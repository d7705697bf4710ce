// map-build: the batch mapper. Reads a log of range/depth observations and their poses and
// writes maps; all algorithms live in the rangemap libraries.
#include "Cli.h"
#include "Run.h"

#include <rangemap/files/FileError.h>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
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

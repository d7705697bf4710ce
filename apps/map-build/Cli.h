#pragma once

#include "Config.h"

#include <optional>
#include <string>

namespace rangemap::app {

/// Parses the command line (with --config FILE.json and --set key=value). Prints help or the
/// version and returns nothing with exit_code 0, or prints a usage error and returns nothing with
/// exit_code 2.
/// With `plan`, argv is that of `map-build plan`: a second positional names the plan folder.
std::optional<MapBuildConfig> parseCommandLine(int argc, char** argv, int& exit_code, bool plan = false);

/// `map-build tile PLAN_DIR [--group K] [--threads N]`, and `map-build merge PLAN_DIR`.
struct TileStepArgs {
  std::string plan_dir;
  std::optional<int> group;  ///< absent: SLURM_ARRAY_TASK_ID
  std::optional<int> threads;
  bool quiet = false;
  bool request = false;  ///< plan --request: the plan folder's request.json holds the options
};
std::optional<TileStepArgs> parseTileStep(const std::string& step, int argc, char** argv, int& exit_code);

}  // namespace rangemap::app

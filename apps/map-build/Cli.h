#pragma once

#include "Config.h"

#include <optional>

namespace rangemap::app {

/// Parses the command line (with --config FILE.json and --set key=value). Prints help or the
/// version and returns nothing with exit_code 0, or prints a usage error and returns nothing with
/// exit_code 2.
std::optional<MapBuildConfig> parseCommandLine(int argc, char** argv, int& exit_code);

}  // namespace rangemap::app

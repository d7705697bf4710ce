#pragma once

#include "Config.h"

namespace rangemap::app {

/// Runs map-build with a parsed configuration; returns the process exit code.
int run(const MapBuildConfig& config);

}  // namespace rangemap::app

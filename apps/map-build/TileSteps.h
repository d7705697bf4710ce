#pragma once

#include "Config.h"

#include <optional>
#include <string>

namespace rangemap::app {

// The three steps of a tiled build. Each writes atomically and may be run again: a step killed
// and run again writes the same bytes.

/// `map-build plan`: reads the input and writes PLAN_DIR/plan.json. Over an existing plan of the
/// same options, the fragments of tiles that no changed frame reaches (a frame whose pose
/// changed, under its old or its new pose) are kept, so that only the others are built again.
/// Returns the exit code.
int runPlan(MapBuildConfig config, const std::string& plan_dir);
/// `map-build plan --request PLAN_DIR`: the plan of the request a Slurm executor left there.
int runPlanRequest(const std::string& plan_dir, bool quiet);
/// `map-build tile`: builds the tiles of one group that have no fragment yet and writes their
/// fragments. `threads` overrides the plan's.
int runTile(const std::string& plan_dir, int group, std::optional<int> threads, bool quiet);
/// `map-build merge`: writes every output from the fragments (all renamed into place together).
int runMerge(const std::string& plan_dir, bool quiet);

/// The configuration with its paths made absolute (tile jobs may run elsewhere).
MapBuildConfig withAbsolutePaths(MapBuildConfig config);

}  // namespace rangemap::app

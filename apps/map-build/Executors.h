#pragma once

#include "Config.h"

namespace rangemap::app {

/// `map-build ... --executor local|slurm`: plan, tiles and merge as one command. `local` runs the
/// tile jobs in a pool of processes on this machine; `slurm` submits the plan, a job array of
/// the tile groups and the merge, chained by --dependency=afterok, waits for them and reports
/// the tasks that failed. The plan folder stays after a failure: the same command run again
/// builds only the tiles that have no fragment. Returns the exit code.
int runTiled(MapBuildConfig config);

}  // namespace rangemap::app

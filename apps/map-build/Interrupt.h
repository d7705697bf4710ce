#pragma once

namespace rangemap::app {

/// SIGINT and SIGTERM set a flag instead of ending the process, so that map-build can stop
/// between frames and leave every output as it was.
void catchInterrupts();
bool interrupted();

}  // namespace rangemap::app

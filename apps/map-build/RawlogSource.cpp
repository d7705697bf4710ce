#include "Input.h"

#include <rangemap/observation/FileError.h>

namespace rangemap::app {

std::unique_ptr<FrameSource> openRawlog(const MapBuildConfig& config) {
  throw FileError(config.input, "MRPT rawlog input is not available in this build yet");
}

}  // namespace rangemap::app

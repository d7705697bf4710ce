// libFuzzer target: any text given to the trajectory parser is a trajectory or a FileError
// naming the line, and lookups on what was parsed never crash.
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/Trajectory.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = rangemap::fuzz::writeInput(data, size);
  try {
    const auto t = rangemap::io::Trajectory::load(path);
    const double mid = 0.5 * (t.startTime() + t.endTime());
    (void)t.at(mid, 1e9);
    (void)t.at(t.startTime() - 1, 1.0);
  } catch (const rangemap::FileError&) {
  }
  return 0;
}

// libFuzzer target: any bytes given to the rawlog reader end in observations, a clean stop or a
// FileError; never a crash, a hang or an unbounded allocation.
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = rangemap::fuzz::writeInput(data, size);
  try {
    rangemap::io::RawlogReader reader(path);
    while (auto obs = reader.next()) {
      // Touch what a user would: projection of what was read must not crash either.
      if (obs->hasRangeImage && obs->cameraParams.isValid() && obs->rangeImage.size() < (1 << 20)) {
        try {
          obs->project3DPointsFromDepthImage();
        } catch (const std::invalid_argument&) {
        }
      }
    }
  } catch (const rangemap::FileError&) {
  }
  return 0;
}

// libFuzzer target: OctoMap's .bt and .ot files as rangemap reads them. The first input byte
// picks the reader (0: readBt, 1: readOt, 2: readColourOt), the rest is the file; whatever it
// holds, the reader gives a tree or a FileError naming the file, never a crash, a hang or
// another exception. OctoMap's own readers trust their input: the check in front of them is
// what is fuzzed here.
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/OctreeFiles.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string& path = rangemap::fuzz::writeInput(data + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        rangemap::io::readBt(path);
        break;
      case 1:
        rangemap::io::readOt(path);
        break;
      default:
        rangemap::io::readColourOt(path);
        break;
    }
  } catch (const rangemap::FileError&) {
  }
  return 0;
}

// libFuzzer target: the map files rangemap reads back. The first input byte picks the reader
// (0: readBt, 1: readOt, 2: readColourOt, 3: readPcd, 4: readPly), the rest is the file;
// whatever it holds, the reader gives a map or a cloud or a FileError naming the file, never a
// crash, a hang, a huge allocation or another exception. OctoMap's own readers trust their
// input: the check in front of them is what is fuzzed for .bt and .ot.
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string& path = rangemap::fuzz::writeInput(data + 1, size - 1);
  try {
    switch (data[0] % 5) {
      case 0:
        rangemap::io::readBt(path);
        break;
      case 1:
        rangemap::io::readOt(path);
        break;
      case 2:
        rangemap::io::readColourOt(path);
        break;
      case 3:
        rangemap::io::readPcd(path);
        break;
      default:
        rangemap::io::readPly(path);
        break;
    }
  } catch (const rangemap::FileError&) {
  }
  return 0;
}

// libFuzzer target: the voxel map's .vdb reader. Whatever the file holds, readVdb gives a map or
// a FileError naming the file, never a crash, a hang or another exception. OpenVDB's reader
// itself aborts on damaged input: it runs in a child process, and what is fuzzed here is the
// check in front of it and the parent's check of every record the child sends back. (A fork per
// input: this target runs at hundreds of inputs a second, not thousands.)
#include "FuzzInput.h"

#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/VdbFile.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = rangemap::fuzz::writeInput(data, size);
  try {
    rangemap::io::readVdb(path, 1);
  } catch (const rangemap::FileError&) {
  }
  return 0;
}

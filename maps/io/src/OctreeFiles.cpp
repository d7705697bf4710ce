#include <rangemap/maps/io/OctreeFiles.h>

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <sstream>

namespace rangemap::io {
namespace {

void writeStream(const std::string& path, const std::ostringstream& os) {
  const std::string bytes = os.str();
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace

void writeBt(const OccupancyOctree& map, const std::string& path) {
  std::ostringstream os;
  if (!map.octree().writeBinaryConst(os)) throw FileError(path, "OctoMap could not serialise the tree");
  writeStream(path, os);
}

void writeBt(const ColourOctree& map, const std::string& path) {
  std::ostringstream os;
  if (!map.octree().writeBinaryConst(os)) throw FileError(path, "OctoMap could not serialise the tree");
  writeStream(path, os);
}

void writeOt(const OccupancyOctree& map, const std::string& path) {
  std::ostringstream os;
  if (!map.octree().write(os)) throw FileError(path, "OctoMap could not serialise the tree");
  writeStream(path, os);
}

void writeOt(const ColourOctree& map, const std::string& path) {
  std::ostringstream os;
  if (!map.octree().write(os)) throw FileError(path, "OctoMap could not serialise the tree");
  writeStream(path, os);
}

}  // namespace rangemap::io

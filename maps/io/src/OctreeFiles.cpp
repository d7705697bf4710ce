#include <rangemap/maps/io/OctreeFiles.h>

#include "OctreeFileCheck.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>

#include <algorithm>
#include <sstream>
#include <string_view>

namespace rangemap::io {
namespace {

void writeStream(const std::string& path, const std::ostringstream& os, const Eigen::Vector3d& map_origin) {
  const std::string bytes = detail::withMapOrigin(os.str(), map_origin);
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

/// The bytes of OctoMap's writeBinaryConst: its header (written here, with the origin's comment)
/// and its node data. writeBinaryConst itself prints " done." on standard error.
void writeBinaryTree(const octomap::AbstractOccupancyOcTree& tree, const Eigen::Vector3d& map_origin, const std::string& path) {
  std::ostringstream os;
  os << detail::octreeFileHeader(detail::OctreeFileKind::binary, tree.getTreeType(), tree.size(), tree.getResolution(), map_origin);
  tree.writeBinaryData(os);
  if (!os.good()) throw FileError(path, "OctoMap could not serialise the tree");
  const std::string bytes = os.str();
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

OctreeOptions withResolution(OctreeOptions options, double resolution) {
  options.occupancy.resolution = resolution;
  return options;
}

/// Checks the file, then hands its node data to OctoMap's own reader (`read_data`), which fills
/// the tree of a map made with the file's resolution.
template <class Map, class ReadData>
Map readOctreeFile(const std::string& path, const OctreeOptions& options, detail::OctreeFileKind kind,
                   std::initializer_list<std::string_view> ids, ReadData read_data) {
  const std::string bytes = readAllBytes(path);
  const detail::OctreeFileLayout layout = detail::checkOctreeFile(path, bytes, kind);
  if (std::find(ids.begin(), ids.end(), layout.id) == ids.end()) {
    throw FileError(path, "holds a " + layout.id + (layout.id == "ColorOcTree" ? ": read it with readColourOt" : ": read it with readOt"), 0);
  }
  Map map(withResolution(options, layout.resolution), layout.map_origin.value_or(Eigen::Vector3d::Zero()));
  if (layout.size > 0) {
    std::istringstream data(bytes.substr(layout.data_offset));
    auto& tree = map.octree();
    read_data(tree, data);
    if (tree.size() != layout.size) throw FileError(path, "OctoMap read a different tree than the file holds", layout.data_offset);
  }
  return map;
}

}  // namespace

OccupancyOctree readBt(const std::string& path, const OctreeOptions& options) {
  return readOctreeFile<OccupancyOctree>(path, options, detail::OctreeFileKind::binary, {"OcTree", "ColorOcTree"},
                                         [](octomap::OcTree& tree, std::istream& data) { tree.readBinaryData(data); });
}

OccupancyOctree readOt(const std::string& path, const OctreeOptions& options) {
  return readOctreeFile<OccupancyOctree>(path, options, detail::OctreeFileKind::full, {"OcTree"},
                                         [](octomap::OcTree& tree, std::istream& data) { tree.readData(data); });
}

ColourOctree readColourOt(const std::string& path, const OctreeOptions& options) {
  return readOctreeFile<ColourOctree>(path, options, detail::OctreeFileKind::full, {"ColorOcTree"},
                                      [](octomap::ColorOcTree& tree, std::istream& data) { tree.readData(data); });
}

void writeBt(const OccupancyOctree& map, const std::string& path) { writeBinaryTree(map.octree(), map.mapOrigin(), path); }

void writeBt(const ColourOctree& map, const std::string& path) { writeBinaryTree(map.octree(), map.mapOrigin(), path); }

void writeOt(const OccupancyOctree& map, const std::string& path) {
  std::ostringstream os;
  if (!map.octree().write(os)) throw FileError(path, "OctoMap could not serialise the tree");
  writeStream(path, os, map.mapOrigin());
}

void writeOt(const ColourOctree& map, const std::string& path) {
  std::ostringstream os;
  if (!map.octree().write(os)) throw FileError(path, "OctoMap could not serialise the tree");
  writeStream(path, os, map.mapOrigin());
}

}  // namespace rangemap::io

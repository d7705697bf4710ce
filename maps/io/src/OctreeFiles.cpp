#include <rangemap/maps/io/OctreeFiles.h>

#include "MaximumLikelihoodPrune.h"
#include "OctreeFileCheck.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>

#include <octomap/ColorOcTree.h>

#include <algorithm>
#include <sstream>
#include <string_view>

namespace rangemap::io {
namespace {

/// A tree's file: the header OctoMap writes before its nodes (with the origin's comment), then
/// the nodes as `write_nodes` serialises them (returning the node count the header gives), moved
/// out of the stream, not copied: the nodes of a large tree are tens of MB.
template <class WriteNodes>
void writeTreeFile(const std::string& path, detail::OctreeFileKind kind, const octomap::AbstractOcTree& tree,
                   const Eigen::Vector3d& map_origin, WriteNodes write_nodes) {
  std::ostringstream os;
  std::string nodes;
  const std::uint64_t count = write_nodes(os, nodes);
  if (!os.good()) throw FileError(path, "OctoMap could not serialise the tree");
  detail::writeOctreeFile(path, kind, tree.getTreeType(), count, tree.getResolution(), map_origin, nodes);
}

/// The nodes OctoMap's writeBinary writes (the tree made maximum-likelihood and pruned first),
/// without changing the tree: an OcTree's node stream pruned as writeBinary would prune the tree
/// (MaximumLikelihoodPrune.h), a ColorOcTree, whose nodes are equal only with equal colours too,
/// through a copy. writeBinaryConst prints " done." on standard error; the stream is taken
/// from writeBinaryData, which does not.
void writeBinaryTree(const octomap::AbstractOccupancyOcTree& tree, const Eigen::Vector3d& map_origin, const std::string& path) {
  writeTreeFile(path, detail::OctreeFileKind::binary, tree, map_origin, [&](std::ostringstream& os, std::string& nodes) {
    if (const auto* colour = dynamic_cast<const octomap::ColorOcTree*>(&tree)) {
      octomap::ColorOcTree copy(*colour);
      copy.toMaxLikelihood();
      copy.prune();
      copy.writeBinaryData(os);
      nodes = std::move(os).str();
      return std::uint64_t(copy.size());
    }
    tree.writeBinaryData(os);
    std::uint64_t count = tree.size();
    nodes = detail::maximumLikelihoodPruned(std::move(os).str(), count);
    return count;
  });
}

/// OctoMap's AbstractOcTree::write.
void writeFullTree(const octomap::AbstractOcTree& tree, const Eigen::Vector3d& map_origin, const std::string& path) {
  writeTreeFile(path, detail::OctreeFileKind::full, tree, map_origin, [&](std::ostringstream& os, std::string& nodes) {
    tree.writeData(os);
    nodes = std::move(os).str();
    return std::uint64_t(tree.size());
  });
}

/// An input stream over bytes held elsewhere, for OctoMap's readers, which take a std::istream:
/// an istringstream of the node data would be a second and a third copy of the file.
class ByteViewStream : private std::streambuf, public std::istream {
 public:
  explicit ByteViewStream(std::string_view bytes) : std::istream(this) {
    char* begin = const_cast<char*>(bytes.data());  // only ever read: std::streambuf's get area is char*
    setg(begin, begin, begin + bytes.size());
  }
};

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
    ByteViewStream data(std::string_view(bytes).substr(layout.data_offset));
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

void writeOt(const OccupancyOctree& map, const std::string& path) { writeFullTree(map.octree(), map.mapOrigin(), path); }

void writeOt(const ColourOctree& map, const std::string& path) { writeFullTree(map.octree(), map.mapOrigin(), path); }

}  // namespace rangemap::io

// Tile fragments of OctoMap files: the subtree under a tile's node, as the whole map's file holds
// it, and the fragment files tile jobs hand to the merge.
#include <rangemap/maps/io/OctreeTiles.h>

#include "OctreeFragmentFile.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace rangemap::io {
namespace {

using OcNode = octomap::OcTreeNode;

std::uint64_t subtreeNodes(const octomap::OcTree& tree, const OcNode* node) {
  std::uint64_t n = 1;
  if (!tree.nodeHasChildren(node)) return n;
  for (unsigned c = 0; c < 8; ++c) {
    if (tree.nodeChildExists(node, c)) n += subtreeNodes(tree, tree.getNodeChild(node, c));
  }
  return n;
}

/// OctoMap's .ot node stream (OcTreeBaseImpl::writeNodesRecurs, which is protected): the node's
/// value, a byte of child flags, then the children in order.
void writeOtNodes(const octomap::OcTree& tree, const OcNode* node, std::string& out) {
  const float value = node->getValue();
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
  unsigned char flags = 0;
  for (unsigned c = 0; c < 8; ++c) flags = static_cast<unsigned char>(flags | (tree.nodeChildExists(node, c) ? 1u << c : 0u));
  out.push_back(static_cast<char>(flags));
  for (unsigned c = 0; c < 8; ++c) {
    if (flags & (1u << c)) writeOtNodes(tree, tree.getNodeChild(node, c), out);
  }
}

/// The tile's node, or the leaf above it that holds it whole (a node pruned above the tile), or
/// nothing where the tree has no node there. `found_depth` is where the descent stopped.
const OcNode* descendTo(const octomap::OcTree& tree, const OctreeTile& tile, int& found_depth) {
  const OcNode* node = tree.getRoot();
  found_depth = 0;
  if (!node) return nullptr;
  for (int d = 0; d < tile.depth; ++d) {
    if (!tree.nodeHasChildren(node)) return node;
    const unsigned c = static_cast<unsigned>((tile.code >> (3 * (tile.depth - 1 - d))) & 7u);
    if (!tree.nodeChildExists(node, c)) return nullptr;
    node = tree.getNodeChild(node, c);
    found_depth = d + 1;
  }
  return node;
}

OctreeFragment fragmentOf(const OccupancyOctree& map, const OctreeTile& tile, OctreeFileFormat format) {
  const octomap::OcTree& tree = map.octree();
  OctreeFragment f;
  f.format = format;
  f.tile = tile;
  f.resolution = map.resolution();
  int found_depth = 0;
  const OcNode* node = descendTo(tree, tile, found_depth);
  if (!node) return f;
  f.exists = true;
  f.log_odds = node->getValue();
  f.occupied = tree.isNodeOccupied(node);
  f.leaf = found_depth < tile.depth || !tree.nodeHasChildren(node);
  if (f.leaf) {
    f.nodes = 1;
    if (format == OctreeFileFormat::ot) {
      f.bytes.append(reinterpret_cast<const char*>(&f.log_odds), sizeof f.log_odds);
      f.bytes.push_back('\0');
    }
    return f;
  }
  f.nodes = subtreeNodes(tree, node);
  if (format == OctreeFileFormat::ot) {
    writeOtNodes(tree, node, f.bytes);
  } else {
    std::ostringstream os;
    tree.writeBinaryNode(os, node);
    f.bytes = os.str();
  }
  return f;
}

std::vector<OctreeFragment> fragmentsOf(const OccupancyOctree& map, const OctreeTileSet& tiles, OctreeFileFormat format) {
  std::vector<OctreeFragment> out;
  for (const OctreeTile& tile : tiles.tiles()) out.push_back(fragmentOf(map, tile, format));
  return out;
}

template <class T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

template <class T>
T take(const char*& at) {
  T value;
  std::memcpy(&value, at, sizeof value);
  at += sizeof value;
  return value;
}

}  // namespace

std::vector<OctreeFragment> btFragments(const OccupancyOctree& map, const OctreeTileSet& tiles) {
  return fragmentsOf(map, tiles, OctreeFileFormat::bt);
}

std::vector<OctreeFragment> otFragments(const OccupancyOctree& map, const OctreeTileSet& tiles) {
  return fragmentsOf(map, tiles, OctreeFileFormat::ot);
}

namespace detail {

std::uint64_t fragmentChecksum(std::uint64_t hash, const char* data, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) hash = (hash ^ static_cast<unsigned char>(data[i])) * 0x100000001b3ull;  // FNV-1a
  return hash;
}

std::string fragmentHeaderBytes(const OctreeFragment& f) {
  std::string h(kFragmentMagic);
  put<std::uint8_t>(h, static_cast<std::uint8_t>(f.format));
  put<std::uint8_t>(h, static_cast<std::uint8_t>(f.tile.depth));
  put<std::uint8_t>(h, static_cast<std::uint8_t>((f.exists ? 1u : 0u) | (f.leaf ? 2u : 0u) | (f.occupied ? 4u : 0u)));
  put<std::uint8_t>(h, 0);
  put<float>(h, f.log_odds);
  put<std::uint64_t>(h, f.tile.code);
  put<double>(h, f.resolution);
  put<std::uint64_t>(h, f.nodes);
  put<std::uint64_t>(h, f.bytes.size());
  return h;
}

OctreeFragment parseFragmentHeader(const std::string& path, const std::string& h, std::uint64_t file_size) {
  if (h.size() < kFragmentHeaderSize || h.compare(0, kFragmentMagic.size(), kFragmentMagic) != 0) {
    throw FileError(path, "not a rangemap octree fragment (its first bytes are not '" + std::string(kFragmentMagic.substr(0, 23)) + "')", 0);
  }
  const char* at = h.data() + kFragmentMagic.size();
  OctreeFragment f;
  const auto format = take<std::uint8_t>(at), depth = take<std::uint8_t>(at), flags = take<std::uint8_t>(at);
  take<std::uint8_t>(at);
  f.log_odds = take<float>(at);
  f.tile = {depth, take<std::uint64_t>(at)};
  f.resolution = take<double>(at);
  f.nodes = take<std::uint64_t>(at);
  const auto size = take<std::uint64_t>(at);
  auto bad = [&](bool wrong, const std::string& what) {
    if (wrong) throw FileError(path, "damaged octree fragment: " + what, kFragmentMagic.size());
  };
  bad(format > 1 || depth > OctreeTile::kMaxDepth || flags > 7, "format, depth or flags out of range");
  bad(depth < 21 && f.tile.code >> (3 * depth) != 0, "tile code beyond its depth");
  bad(!(std::isfinite(f.resolution) && f.resolution > 0) || !std::isfinite(f.log_odds), "resolution or log-odds not finite");
  bad(file_size < kFragmentHeaderSize + sizeof(std::uint64_t) || size != file_size - kFragmentHeaderSize - sizeof(std::uint64_t),
      "its node stream is " + std::to_string(size) + " bytes but the file holds " + std::to_string(file_size) + " (truncated?)");
  f.format = static_cast<OctreeFileFormat>(format);
  f.exists = flags & 1u, f.leaf = flags & 2u, f.occupied = flags & 4u;
  bad(!f.exists && (size != 0 || f.nodes != 0), "an empty tile with nodes");
  // .ot: five bytes a node; .bt: two bytes an inner node, for up to eight children.
  bad(f.format == OctreeFileFormat::ot ? size != f.nodes * (sizeof(float) + 1) : f.nodes > 4 * size + 1,
      "its node count does not fit its node stream");
  return f;
}

}  // namespace detail

void writeOctreeFragment(const OctreeFragment& fragment, const std::string& path) {
  std::string bytes = detail::fragmentHeaderBytes(fragment);
  bytes += fragment.bytes;
  const std::uint64_t sum = detail::fragmentChecksum(detail::kChecksumSeed, bytes.data(), bytes.size());
  put<std::uint64_t>(bytes, sum);
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

OctreeFragment readOctreeFragmentHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw FileError(path, "cannot open the octree fragment");
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  std::string h(std::min<std::uint64_t>(file_size, detail::kFragmentHeaderSize), '\0');
  in.read(h.data(), std::streamsize(h.size()));
  return detail::parseFragmentHeader(path, h, file_size);
}

OctreeFragment readOctreeFragment(const std::string& path) {
  OctreeFragment f = readOctreeFragmentHeader(path);
  std::ifstream in(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), {});
  const std::size_t body = all.size() - sizeof(std::uint64_t);
  const char* at = all.data() + body;
  if (take<std::uint64_t>(at) != detail::fragmentChecksum(detail::kChecksumSeed, all.data(), body)) {
    throw FileError(path, "damaged octree fragment: checksum mismatch", body);
  }
  f.bytes = all.substr(detail::kFragmentHeaderSize, body - detail::kFragmentHeaderSize);
  return f;
}

}  // namespace rangemap::io

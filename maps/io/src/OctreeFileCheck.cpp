#include "OctreeFileCheck.h"

#include "TextHeader.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace rangemap::io::detail {
namespace {

constexpr int kLeafDepth = 16;                     // OctoMap's tree depth: 16-bit keys
constexpr std::size_t kLongestHeader = 64 * 1024;  // no real header comes close

std::string_view firstLine(OctreeFileKind kind) {
  return kind == OctreeFileKind::binary ? "# Octomap OcTree binary file" : "# Octomap OcTree file";
}

/// "# rangemap map_origin x y z": three finite numbers.
void readMapOrigin(const std::string& path, const HeaderLine& line, OctreeFileLayout& layout) {
  if (line.tokens.size() != 6 || line.tokens[2] != "map_origin") {
    throw FileError(path, "a rangemap header comment other than \"# rangemap map_origin x y z\"", line.offset);
  }
  Eigen::Vector3d origin;
  for (int a = 0; a < 3; ++a) origin(a) = headerNumber<double>(line.tokens[std::size_t(3 + a)], path, "map origin", line.offset);
  if (!origin.allFinite()) throw FileError(path, "the map origin is not finite", line.offset);
  layout.map_origin = origin;
}

/// Reads the header lines as OctoMap's readHeader does: '#' comments, then id, size and res in
/// any order, up to the line "data".
OctreeFileLayout parseHeader(const std::string& path, std::string_view bytes, OctreeFileKind kind) {
  const std::size_t first_end = bytes.find('\n');
  if (first_end == std::string_view::npos || bytes.substr(0, first_end).substr(0, firstLine(kind).size()) != firstLine(kind)) {
    throw FileError(path, "not an OctoMap " + std::string(kind == OctreeFileKind::binary ? ".bt" : ".ot") +
                              " file: the first line must start with \"" + std::string(firstLine(kind)) + "\"", 0);
  }
  OctreeFileLayout layout;
  bool has_size = false, has_res = false;
  std::size_t pos = first_end + 1;
  HeaderLine line;
  while (true) {
    if (!nextHeaderLine(bytes, pos, kLongestHeader, line)) throw FileError(path, "header without a \"data\" line", pos);
    if (line.tokens.size() >= 2 && line.tokens[0] == "#" && line.tokens[1] == "rangemap") {
      readMapOrigin(path, line, layout);
      continue;
    }
    if (line.tokens.empty() || line.tokens[0].starts_with("#")) continue;
    const std::string_view key = line.tokens[0], value = line.tokens.size() > 1 ? line.tokens[1] : "";
    if (key == "data") {
      layout.data_offset = pos;
      break;
    }
    if (key == "id") {
      layout.id = std::string(value);
    } else if (key == "size") {
      layout.size = headerNumber<std::uint64_t>(value, path, "node count", line.offset);
      has_size = true;
    } else if (key == "res") {
      layout.resolution = headerNumber<double>(value, path, "resolution", line.offset);
      if (!std::isfinite(layout.resolution) || layout.resolution <= 0 || layout.resolution > 1e6) {
        throw FileError(path, "resolution " + std::string(value) + " is out of range", line.offset);
      }
      has_res = true;
    }  // unknown keywords are skipped, as OctoMap skips them
  }
  if (layout.id != "OcTree" && layout.id != "ColorOcTree") {
    throw FileError(path, "tree class \"" + layout.id + "\" is not OcTree or ColorOcTree", 0);
  }
  if (!has_size || !has_res) throw FileError(path, "header without a size or res line", 0);
  return layout;
}

/// Walks the node data, counting nodes; `pos` advances past each node read.
class NodeWalk {
 public:
  NodeWalk(const std::string& path, std::string_view data, std::size_t base, std::size_t payload)
      : path_(path), data_(data), base_(base), payload_(payload) {}

  /// .bt: an inner node at `depth` and, depth first, its inner children.
  void binaryNode(int depth) {
    const std::size_t at = take(2);
    const auto codes = static_cast<std::uint16_t>(static_cast<std::uint8_t>(data_[at]) | static_cast<std::uint8_t>(data_[at + 1]) << 8);
    if (codes == 0) fail("an inner node without children", at);
    for (int i = 0; i < 8; ++i) {
      const int code = (codes >> (2 * i)) & 3;
      nodes_ += code != 0;
      if (code == 3 && depth + 1 >= kLeafDepth) fail("an inner node at the leaf level (depth 16)", at);
    }
    for (int i = 0; i < 8; ++i) {
      if (((codes >> (2 * i)) & 3) == 3) binaryNode(depth + 1);
    }
  }

  /// .ot: a node's value (and colour), its child flags, then its children.
  void fullNode(int depth) {
    const std::size_t at = take(payload_ + 1);
    float log_odds;
    std::memcpy(&log_odds, data_.data() + at, sizeof log_odds);
    if (!std::isfinite(log_odds)) fail("a node with a non-finite log-odds", at);
    const auto children = static_cast<std::uint8_t>(data_[at + payload_]);
    if (children != 0 && depth >= kLeafDepth) fail("a node with children at the leaf level (depth 16)", at);
    for (int i = 0; i < 8; ++i) {
      if (children & (1u << i)) {
        ++nodes_;
        fullNode(depth + 1);
      }
    }
  }

  std::uint64_t nodes() const { return nodes_; }

 private:
  std::size_t take(std::size_t n) {
    if (data_.size() - pos_ < n) fail("node data ends in the middle of a node (truncated file?)", pos_);
    const std::size_t at = pos_;
    pos_ += n;
    return at;
  }
  [[noreturn]] void fail(const std::string& what, std::size_t at) const { throw FileError(path_, what, base_ + at); }

  const std::string& path_;
  std::string_view data_;
  std::size_t base_, payload_, pos_ = 0;
  std::uint64_t nodes_ = 1;  // the root
};

}  // namespace

std::string mapOriginComment(const Eigen::Vector3d& origin) {
  if (origin.isZero(0.0)) return {};
  char line[128];
  std::snprintf(line, sizeof line, "# rangemap map_origin %.17g %.17g %.17g\n", origin.x(), origin.y(), origin.z());
  return line;
}

std::string octreeFileHeader(OctreeFileKind kind, std::string_view id, std::uint64_t nodes, double resolution,
                             const Eigen::Vector3d& origin) {
  std::ostringstream h;
  h << (kind == OctreeFileKind::binary ? "# Octomap OcTree binary file\n" : "# Octomap OcTree file\n") << mapOriginComment(origin)
    << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
    << "id " << id << "\n"
    << "size " << nodes << "\n"
    << "res " << resolution << "\n"
    << "data\n";
  return h.str();
}

void writeOctreeFile(const std::string& path, OctreeFileKind kind, std::string_view id, std::uint64_t nodes, double resolution,
                     const Eigen::Vector3d& origin, std::string_view stream) {
  const std::string header = octreeFileHeader(kind, id, nodes, resolution, origin);
  const auto bytesOf = [](std::string_view s) { return std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); };
  writeFileAtomically(path, {bytesOf(header), bytesOf(stream)});
}

OctreeFileLayout checkOctreeFile(const std::string& path, std::string_view bytes, OctreeFileKind kind) {
  OctreeFileLayout layout = parseHeader(path, bytes, kind);
  if (layout.size == 0) return layout;  // an empty tree: OctoMap reads no data
  const std::size_t payload = sizeof(float) + (layout.id == "ColorOcTree" ? 3 : 0);
  NodeWalk walk(path, bytes.substr(layout.data_offset), layout.data_offset, payload);
  if (kind == OctreeFileKind::binary) {
    walk.binaryNode(0);
  } else {
    walk.fullNode(0);
  }
  if (walk.nodes() != layout.size) {
    throw FileError(path, "the header states " + std::to_string(layout.size) + " nodes, the data holds " + std::to_string(walk.nodes()),
                    layout.data_offset);
  }
  return layout;
}

}  // namespace rangemap::io::detail

#pragma once

// What a .bt or .ot file holds, checked to the last node before OctoMap's own readers see it:
// they trust their input (a truncated file or a stray inner node below the leaf level makes them
// read past the data or recurse without end).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace rangemap::io::detail {

enum class OctreeFileKind {
  binary,  ///< .bt: two bytes of child codes per inner node
  full,    ///< .ot: every node's value (and colour) and a byte of child flags
};

struct OctreeFileLayout {
  std::string id;          ///< the tree class: "OcTree", "ColorOcTree"
  std::uint64_t size = 0;  ///< nodes, as the header states and the data holds
  double resolution = 0;
  std::size_t data_offset = 0;  ///< where the node data starts
  /// The map origin rangemap writes in a comment line ("# rangemap map_origin x y z"), if any.
  std::optional<Eigen::Vector3d> map_origin;
};

/// The comment line that carries a map's double-precision origin in an OctoMap file's header
/// (OctoMap's readers skip '#' lines); empty for the origin (0,0,0), so that such files stay
/// byte for byte what OctoMap writes.
std::string mapOriginComment(const Eigen::Vector3d& origin);

/// The header OctoMap's writers put before a tree's nodes (first line, id, size, res, data)
/// with mapOriginComment(origin) after the first line.
std::string octreeFileHeader(OctreeFileKind kind, std::string_view id, std::uint64_t nodes, double resolution,
                             const Eigen::Vector3d& origin);

/// Writes octreeFileHeader(kind, id, nodes, resolution, origin) and then `stream`, atomically,
/// without joining them in memory (a stream is tens of MB for a large map).
void writeOctreeFile(const std::string& path, OctreeFileKind kind, std::string_view id, std::uint64_t nodes, double resolution,
                     const Eigen::Vector3d& origin, std::string_view stream);

/// Parses the header and walks every node of `bytes`, the content of `path`. Throws FileError
/// naming the path and the byte offset for a wrong first line, a missing or malformed id, size
/// or resolution, a tree class other than OcTree or ColorOcTree, truncated node data, an inner
/// node below the leaf level (depth 16), an inner node without children, a non-finite log-odds
/// (.ot), or a node count that differs from the header's.
OctreeFileLayout checkOctreeFile(const std::string& path, std::string_view bytes, OctreeFileKind kind);

}  // namespace rangemap::io::detail

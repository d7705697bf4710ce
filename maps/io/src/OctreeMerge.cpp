// The merge of tile fragments into one OctoMap file: the levels above the tiles are rebuilt from
// the fragments' headers (pruned as OctoMap prunes), then the file is written depth first, each
// tile's node stream copied from its fragment in turn.
#include <rangemap/maps/io/OctreeTiles.h>

#include "MaximumLikelihoodPrune.h"
#include "OctreeFileCheck.h"
#include "OctreeFragmentFile.h"

#include <rangemap/files/AtomicFile.h>
#include <rangemap/files/FileError.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <sstream>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rangemap::io {
namespace {

constexpr int kTreeDepth = OctreeTile::kTreeDepth;

struct Fragment {
  std::string path;
  OctreeFragment header;  // without its node stream
  std::uint64_t stream_bytes = 0;
};

/// A node of the merged tree at or above the tiles: a tile's node, or one the merge makes.
struct MergedNode {
  bool leaf = false, occupied = false;
  float log_odds = 0.0f;
  std::uint64_t nodes = 1;  ///< written nodes of its subtree, its own included
  int fragment = -1;        ///< the tile's fragment, for a tile's node
  std::array<int, 8> children{-1, -1, -1, -1, -1, -1, -1, -1};
};

class MergedTree {
 public:
  MergedTree(std::vector<Fragment> fragments, OctreeFileFormat format) : fragments_(std::move(fragments)), format_(format) {
    std::sort(fragments_.begin(), fragments_.end(), [](const Fragment& a, const Fragment& b) {
      return a.header.tile.firstLeafCode() < b.header.tile.firstLeafCode();
    });
    if (!fragments_.empty()) root_ = build(0, fragments_.size(), kTreeDepth);
  }

  std::uint64_t nodeCount() const { return root_ < 0 ? 0 : nodes_[std::size_t(root_)].nodes; }
  void write(std::ostream& out) {
    if (root_ >= 0) writeNode(root_, out);
  }

 private:
  /// The node `level` levels above the leaves over fragments_[lo, hi); -1 where nothing is known.
  int build(std::size_t lo, std::size_t hi, int level) {
    const OctreeTile& first = fragments_[lo].header.tile;
    if (first.depth == kTreeDepth - level) {
      if (hi - lo != 1) throw std::invalid_argument("octree merge: tiles overlap at " + fragments_[lo].path);
      return tileNode(int(lo));
    }
    MergedNode node;
    for (std::size_t i = lo; i < hi;) {
      const unsigned c = childAt(fragments_[i].header.tile, level);
      if (c == 8) throw std::invalid_argument("octree merge: tiles overlap at " + fragments_[i].path);
      std::size_t j = i + 1;
      while (j < hi && childAt(fragments_[j].header.tile, level) == c) ++j;
      node.children[c] = build(i, j, level - 1);
      i = j;
    }
    return close(node, level < kTreeDepth);
  }

  /// Which child of the node `level` levels above the leaves holds the tile.
  static unsigned childAt(const OctreeTile& tile, int level) {
    if (kTreeDepth - tile.depth >= level) return 8;  // the tile is this node or above it: overlap
    return unsigned((tile.firstLeafCode() >> (3 * (level - 1))) & 7u);
  }

  int tileNode(int i) {
    const OctreeFragment& h = fragments_[std::size_t(i)].header;
    if (!h.exists) return -1;
    nodes_.push_back({h.leaf, h.occupied, h.log_odds, h.nodes, i});
    return int(nodes_.size() - 1);
  }

  /// A node made above the tiles: pruned into a leaf when its eight children are leaves of one
  /// log-odds, otherwise an inner node of their maximum log-odds (OctoMap's inner occupancy).
  int close(MergedNode node, bool may_collapse) {
    std::array<const MergedNode*, 8> child{};
    bool any = false, collapses = may_collapse;
    for (unsigned c = 0; c < 8; ++c) {
      child[c] = node.children[c] < 0 ? nullptr : &nodes_[std::size_t(node.children[c])];
      any |= child[c] != nullptr;
      collapses = collapses && child[c] && child[c]->leaf && child[c]->log_odds == child[0]->log_odds;
    }
    if (!any) return -1;
    if (collapses) {
      node = {true, child[0]->occupied, child[0]->log_odds, 1, -1, {-1, -1, -1, -1, -1, -1, -1, -1}};
    } else {
      node.log_odds = -std::numeric_limits<float>::max();
      for (const MergedNode* n : child) {
        if (!n) continue;
        node.log_odds = std::max(node.log_odds, n->log_odds);
        node.nodes += n->nodes;
      }
    }
    nodes_.push_back(node);
    return int(nodes_.size() - 1);
  }

  void writeNode(int index, std::ostream& out) {
    const MergedNode& node = nodes_[std::size_t(index)];
    if (node.fragment >= 0) return copyStream(fragments_[std::size_t(node.fragment)], out);
    if (format_ == OctreeFileFormat::ot) {
      out.write(reinterpret_cast<const char*>(&node.log_odds), sizeof node.log_odds);
      unsigned char flags = 0;
      for (unsigned c = 0; c < 8; ++c) flags = static_cast<unsigned char>(flags | (node.children[c] >= 0 ? 1u << c : 0u));
      out.put(static_cast<char>(flags));
    } else if (!node.leaf) {
      unsigned codes = 0;
      for (unsigned c = 0; c < 8; ++c) {
        if (node.children[c] < 0) continue;
        const MergedNode& n = nodes_[std::size_t(node.children[c])];
        codes |= (!n.leaf ? 3u : n.occupied ? 2u : 1u) << (2 * c);
      }
      out.put(static_cast<char>(codes & 0xFFu));
      out.put(static_cast<char>(codes >> 8));
    }
    for (int c : node.children) {
      if (c >= 0) writeNode(c, out);
    }
  }

  /// The fragment's node stream, checked against its checksum as it is copied.
  static void copyStream(const Fragment& f, std::ostream& out) {
    std::ifstream in(f.path, std::ios::binary);
    if (!in) throw FileError(f.path, "cannot open the octree fragment");
    std::string header(detail::kFragmentHeaderSize, '\0');
    in.read(header.data(), std::streamsize(header.size()));
    std::uint64_t sum = detail::fragmentChecksum(detail::kChecksumSeed, header.data(), header.size());
    std::array<char, 1 << 16> buffer;
    for (std::uint64_t left = f.stream_bytes; left > 0;) {
      const auto n = static_cast<std::streamsize>(std::min<std::uint64_t>(left, buffer.size()));
      if (!in.read(buffer.data(), n)) throw FileError(f.path, "octree fragment changed while it was merged");
      sum = detail::fragmentChecksum(sum, buffer.data(), std::size_t(n));
      out.write(buffer.data(), n);
      left -= std::uint64_t(n);
    }
    std::uint64_t stored = 0;
    if (!in.read(reinterpret_cast<char*>(&stored), sizeof stored) || stored != sum) {
      throw FileError(f.path, "damaged octree fragment: checksum mismatch");
    }
  }

  std::vector<Fragment> fragments_;
  OctreeFileFormat format_;
  std::vector<MergedNode> nodes_;
  int root_ = -1;
};


}  // namespace

void mergeOctreeFragments(const std::vector<std::string>& fragment_paths, OctreeFileFormat format, double resolution,
                          const Eigen::Vector3d& map_origin, const std::string& path) {
  std::vector<Fragment> fragments;
  for (const std::string& p : fragment_paths) {
    Fragment f{p, readOctreeFragmentHeader(p), 0};
    std::error_code ec;
    f.stream_bytes = std::filesystem::file_size(p, ec) - detail::kFragmentHeaderSize - sizeof(std::uint64_t);
    if (f.header.format != format) throw FileError(p, "octree fragment of another format than the merged file's");
    if (f.header.resolution != resolution) {
      throw FileError(p, "octree fragment of resolution " + std::to_string(f.header.resolution) + " m, the merge's is " +
                             std::to_string(resolution) + " m");
    }
    fragments.push_back(std::move(f));
  }
  MergedTree tree(std::move(fragments), format);
  if (format == OctreeFileFormat::bt) {
    // Pruned as OctoMap's writeBinary prunes, which needs the whole node stream (2 bytes an
    // inner node): the one merge that holds its output in memory.
    std::ostringstream merged;
    tree.write(merged);
    std::uint64_t nodes = tree.nodeCount();
    const std::string stream = detail::maximumLikelihoodPruned(std::move(merged).str(), nodes);
    detail::writeOctreeFile(path, detail::OctreeFileKind::binary, "OcTree", nodes, resolution, map_origin, stream);
    return;
  }
  writeFileAtomicallyWith(path, [&](const std::string& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    out << detail::octreeFileHeader(detail::OctreeFileKind::full, "OcTree", tree.nodeCount(), resolution, map_origin);
    tree.write(out);
    out.flush();
    if (!out) throw FileError(path, "cannot write the merged map (disk full?)");
  });
}

}  // namespace rangemap::io

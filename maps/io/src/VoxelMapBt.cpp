// A voxel map written as OctoMap's .bt without building an OcTree: the bytes OctoMap's
// writeBinaryConst gives for toOccupancyOctree(map), from the voxels walked in the tree's own
// depth-first order. The tree would allocate a node per voxel only to be serialised and freed;
// this walk allocates one array.
#include <rangemap/maps/io/OctreeFiles.h>

#include "OctreeFileCheck.h"

#include <rangemap/maps/Morton.h>

#include <rangemap/maps/OctoMapRays.h>
#include <rangemap/files/AtomicFile.h>

#include <algorithm>
#include <array>
#include <span>
#include <sstream>
#include <vector>

namespace rangemap::io {
namespace {

constexpr int kTreeLevels = 16;  // OctoMap's tree depth: 16-bit keys

struct Leaf {
  std::uint64_t code;  // Morton code of the 16-bit OctoMap key (rangemap::detail::mortonOf)
  float log_odds;
  bool occupied;
};

/// Every known voxel whose OctoMap key exists, sorted by Morton code: blocks sorted by the
/// Morton code of their key prefix, voxels in Morton order inside each. Blocks are aligned with
/// key bits (OctoMap's key offset 2^15 is a multiple of 8), so no voxel needs sorting.
std::vector<Leaf> leavesInTreeOrder(const VoxelMap& map, std::size_t* skipped) {
  struct BlockRef {
    std::uint64_t code;
    const VoxelMap::Block* block;
  };
  std::vector<BlockRef> blocks;
  std::size_t n_skipped = 0;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) {
    const Eigen::Vector3i k = first.array() + OctoMapKeying::kTreeMaxVal;
    if ((k.array() < 0).any() || (k.array() > 65535).any()) {
      n_skipped += static_cast<std::size_t>(
          std::count_if(block.voxels.begin(), block.voxels.end(), [](const Voxel& v) { return v.known; }));
      return;
    }
    blocks.push_back({rangemap::detail::mortonOf(unsigned(k.x()), unsigned(k.y()), unsigned(k.z())), &block});
  });
  std::sort(blocks.begin(), blocks.end(), [](const BlockRef& a, const BlockRef& b) { return a.code < b.code; });
  std::vector<Leaf> leaves;
  leaves.reserve(blocks.size() * VoxelMap::kBlockVoxels);
  for (const BlockRef& b : blocks) {
    for (unsigned m = 0; m < 512; ++m) {
      const Voxel& v = b.block->voxels[rangemap::detail::kMortonToRaster[m]];
      if (v.known) leaves.push_back({b.code | m, v.log_odds, map.isOccupied(v)});
    }
  }
  if (skipped) *skipped = n_skipped;
  return leaves;
}

/// OctoMap's binary node stream of a tree holding `leaves` at the finest level, pruned as
/// OcTree::prune() leaves a fresh tree: a node below the root collapses into a leaf when all its
/// eight children are leaves of equal log-odds. Pre-order, two bytes per inner node, two bits
/// per child: 00 unknown, 10 free leaf, 01 occupied leaf, 11 inner node.
class BtNodeWriter {
 public:
  explicit BtNodeWriter(std::span<const Leaf> leaves) : leaves_(leaves) {}

  void writeTree() {
    if (!leaves_.empty()) write(0, leaves_.size(), kTreeLevels);
  }
  const std::string& bytes() const { return bytes_; }
  std::size_t nodeCount() const { return nodes_; }

 private:
  struct Node {
    bool exists = false;
    bool leaf = false;
    float log_odds = 0.0f;
    bool occupied = false;
  };

  /// The node over leaves_[lo, hi), all of which share the key bits above `level`.
  Node write(std::size_t lo, std::size_t hi, int level) {
    ++nodes_;
    if (level == 0) return {true, true, leaves_[lo].log_odds, leaves_[lo].occupied};
    const std::size_t at = bytes_.size();
    bytes_.append(2, '\0');
    const int shift = 3 * (level - 1);
    std::array<Node, 8> child{};
    for (std::size_t i = lo; i < hi;) {
      const std::uint64_t prefix = leaves_[i].code >> shift;
      const auto end = std::partition_point(leaves_.begin() + std::ptrdiff_t(i), leaves_.begin() + std::ptrdiff_t(hi),
                                            [&](const Leaf& l) { return (l.code >> shift) == prefix; });
      const auto j = static_cast<std::size_t>(end - leaves_.begin());
      child[prefix & 7u] = write(i, j, level - 1);
      i = j;
    }
    if (level < kTreeLevels && collapsible(child)) {
      bytes_.resize(at);
      nodes_ -= 8;
      return child[0];
    }
    std::array<std::uint8_t, 2> bits{};
    for (unsigned c = 0; c < 8; ++c) {
      if (!child[c].exists) continue;
      const unsigned code = !child[c].leaf ? 3u : child[c].occupied ? 2u : 1u;
      bits[c / 4] = static_cast<std::uint8_t>(bits[c / 4] | (code << (2 * (c % 4))));
    }
    bytes_[at] = static_cast<char>(bits[0]);
    bytes_[at + 1] = static_cast<char>(bits[1]);
    return {true, false};
  }

  static bool collapsible(const std::array<Node, 8>& child) {
    return std::all_of(child.begin(), child.end(),
                       [&](const Node& n) { return n.exists && n.leaf && n.log_odds == child[0].log_odds; });
  }

  std::span<const Leaf> leaves_;
  std::string bytes_;
  std::size_t nodes_ = 0;
};

}  // namespace

void writeBt(const VoxelMap& map, const std::string& path, std::size_t* skipped) {
  const std::vector<Leaf> leaves = leavesInTreeOrder(map, skipped);
  BtNodeWriter writer(leaves);
  writer.writeTree();
  std::ostringstream header;
  header << "# Octomap OcTree binary file\n"
         << io::detail::mapOriginComment(map.mapOrigin())
         << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
         << "id OcTree\n"
         << "size " << writer.nodeCount() << "\n"
         << "res " << map.resolution() << "\n"
         << "data\n";
  std::string bytes = header.str();
  bytes += writer.bytes();
  writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

}  // namespace rangemap::io

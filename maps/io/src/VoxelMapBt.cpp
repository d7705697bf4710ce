// A voxel map written as OctoMap's .bt or .ot without building an OcTree: the bytes OctoMap's
// writeBinaryConst (or write) gives for toOccupancyOctree(map), from the map's blocks walked in the tree's
// own depth-first order. A block of 8×8×8 voxels is exactly a node three levels above the leaves
// (OctoMap's key offset 2^15 is a multiple of 8), so the walk sorts the blocks only and reads
// each block's voxels in place: no node, and no copy of the voxels, is made.
#include <rangemap/maps/io/OctreeFiles.h>
#include <rangemap/maps/io/OctreeTiles.h>

#include "MaximumLikelihoodPrune.h"
#include "OctreeFileCheck.h"
#include "VoxelMapBt.h"

#include <rangemap/maps/Morton.h>

#include <rangemap/maps/OctoMapRays.h>
#include <octomap/octomap_utils.h>
#include <rangemap/files/AtomicFile.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <limits>
#include <span>
#include <sstream>
#include <vector>

namespace rangemap::io {
namespace {

constexpr int kTreeLevels = 16;  // OctoMap's tree depth: 16-bit keys
constexpr int kBlockLevels = 3;  // a block is the node 3 levels above its 512 leaves

struct BlockRef {
  std::uint64_t code;  // Morton code of the block's first OctoMap key, >> 9
  const VoxelMap::Block* block;
};

/// Every allocated block whose OctoMap keys exist, sorted by Morton code: the tree's depth-first
/// order of the nodes they are. Counts the known voxels of the others into `skipped`.
/// With `centre` as OctoMap's key 32768 and, when given, only the blocks inside `region`.
std::vector<BlockRef> blocksInTreeOrder(const VoxelMap& map, std::size_t* skipped, const VoxelIndex& centre = VoxelIndex::Zero(),
                                        const KeyBox* region = nullptr) {
  std::vector<BlockRef> blocks;
  std::size_t n_skipped = 0;
  map.forEachBlock([&](const VoxelIndex& first, const VoxelMap::Block& block) {
    if (region && !region->contains(first)) return;
    const Eigen::Vector3i k = first.array() - centre.array() + OctoMapKeying::kTreeMaxVal;
    if ((k.array() < 0).any() || (k.array() > 65535).any()) {
      n_skipped += static_cast<std::size_t>(block.knownCount());
      return;
    }
    blocks.push_back({rangemap::detail::mortonOf(unsigned(k.x()), unsigned(k.y()), unsigned(k.z())) >> 9, &block});
  });
  std::sort(blocks.begin(), blocks.end(), [](const BlockRef& a, const BlockRef& b) { return a.code < b.code; });
  if (skipped) *skipped = n_skipped;
  return blocks;
}

/// Bit c of a byte to bit 2c: the two-bit child codes of a node from a mask of its children.
constexpr std::array<std::uint16_t, 256> kSpreadTwoBits = [] {
  std::array<std::uint16_t, 256> t{};
  for (unsigned b = 0; b < 256; ++b) {
    for (unsigned c = 0; c < 8; ++c) t[b] = static_cast<std::uint16_t>(t[b] | (((b >> c) & 1u) << (2 * c)));
  }
  return t;
}();

/// OctoMap's two node streams: .bt's (pre-order, two bytes per inner node, two bits per child:
/// 00 unknown, 01 free leaf, 10 occupied leaf, 11 inner node) and .ot's (pre-order, every node
/// as its float log-odds and a byte of child bits; an inner node holds its children's largest
/// log-odds, as OcTree::updateInnerOccupancy leaves it).
enum class NodeStream { binary, full };

/// The node stream of a tree holding the map's known voxels at the finest level (their
/// log-odds clamped as OcTree::setNodeValue clamps them), pruned as OcTree::prune() leaves a
/// fresh tree: a node below the root collapses into a leaf when all its eight children are
/// leaves of equal log-odds.
template <NodeStream kStream>
class NodeStreamWriter {
 public:
  /// Writes the blocks' subtrees on `threads` threads (0: all).
  NodeStreamWriter(const VoxelMap& map, std::span<const BlockRef> blocks, int threads = 1)
      : map_(map),
        blocks_(blocks),
        threads_(threads),
        clamp_min_(octomap::logodds(map.occupancyOptions().clamp_min)),
        clamp_max_(octomap::logodds(map.occupancyOptions().clamp_max)) {}

  void writeTree() {
    if (blocks_.empty()) return;
    writeBlockSubtrees();
    writeAboveBlocks(0, blocks_.size(), kTreeLevels);
  }
  /// The subtree of a tile that holds all the blocks (none outside it).
  io::OctreeFragment writeTile(const OctreeTile& tile) {
    static_assert(kStream == NodeStream::binary, "fragments of voxel maps are .bt's");
    io::OctreeFragment f;
    f.format = io::OctreeFileFormat::bt;
    f.tile = tile;
    f.resolution = map_.resolution();
    if (blocks_.empty()) return f;
    writeBlockSubtrees();
    const Node root = writeAboveBlocks(0, blocks_.size(), kTreeLevels - tile.depth);
    f.exists = root.exists, f.leaf = root.leaf, f.occupied = root.occupied, f.log_odds = root.log_odds;
    f.nodes = nodes_;
    f.bytes = std::move(bytes_);
    return f;
  }
  const std::string& bytes() const { return bytes_; }
  std::size_t nodeCount() const { return nodes_; }

 private:
  static constexpr std::size_t kRecordBytes = kStream == NodeStream::binary ? 2 : sizeof(float) + 1;

  /// What a parent needs of a child subtree: whether it exists, whether it is a leaf (of which
  /// state), and its log-odds (a leaf's own, an inner node's largest child's).
  struct Node {
    bool exists = false;
    bool leaf = false;
    float log_odds = 0.0f;
    bool occupied = false;
  };

  /// A block's subtree, written apart from the rest of the stream.
  struct BlockSubtree {
    Node node;
    std::size_t end = 0;    // where its bytes end in its chunk's
    std::size_t nodes = 0;  // how many nodes it holds
  };
  static constexpr std::size_t kChunkBlocks = 256;

  /// Every block's subtree (most of the work: each of its voxels read, re-indexed and clamped),
  /// chunks of blocks in parallel, each into bytes of its own; writeAboveBlocks then puts the
  /// nodes above the blocks around them.
  void writeBlockSubtrees() {
    const std::size_t n = blocks_.size(), chunks = (n + kChunkBlocks - 1) / kChunkBlocks;
    chunk_bytes_.assign(chunks, std::string());
    subtrees_.assign(n, BlockSubtree{});
    const auto write_chunks = [&] {
      tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
        NodeStreamWriter part(map_, blocks_);
        for (std::size_t i = c * kChunkBlocks; i < std::min(n, (c + 1) * kChunkBlocks); ++i) {
          const std::size_t nodes_before = part.nodes_;
          const Node node = part.writeBlock(*blocks_[i].block);
          subtrees_[i] = {node, part.bytes_.size(), part.nodes_ - nodes_before};
        }
        chunk_bytes_[c] = std::move(part.bytes_);
      });
    };
    if (threads_ > 0) {
      tbb::task_arena(threads_).execute(write_chunks);
    } else {
      write_chunks();
    }
    std::size_t total = 0;
    for (const std::string& b : chunk_bytes_) total += b.size();
    bytes_.reserve(total + total / 8);  // the nodes above the blocks are a small part
  }

  /// Block i's subtree, appended to the stream; a chunk's bytes go once its last block is in.
  Node appendBlockSubtree(std::size_t i) {
    std::string& chunk = chunk_bytes_[i / kChunkBlocks];
    const std::size_t begin = i % kChunkBlocks == 0 ? 0 : subtrees_[i - 1].end;
    const BlockSubtree& s = subtrees_[i];
    bytes_.append(chunk, begin, s.end - begin);
    nodes_ += s.nodes;
    if (i % kChunkBlocks == kChunkBlocks - 1 || i + 1 == subtrees_.size()) std::string().swap(chunk);
    return s.node;
  }

  /// The node over blocks_[lo, hi), which share the key bits above `level`.
  Node writeAboveBlocks(std::size_t lo, std::size_t hi, int level) {
    if (level == kBlockLevels) return appendBlockSubtree(lo);
    const std::size_t at = openNode();
    const int shift = 3 * (level - 1 - kBlockLevels);
    std::array<Node, 8> child{};
    for (std::size_t i = lo; i < hi;) {
      const std::uint64_t prefix = blocks_[i].code >> shift;
      std::size_t j = i + 1;
      while (j < hi && (blocks_[j].code >> shift) == prefix) ++j;
      child[prefix & 7u] = writeAboveBlocks(i, j, level - 1);
      i = j;
    }
    return closeNode(at, child, level < kTreeLevels);
  }

  /// A block's subtree, from a Morton-ordered view of its voxels.
  Node writeBlock(const VoxelMap::Block& block) {
    known_.fill(0), occupied_.fill(0);
    for (unsigned w = 0; w < block.known.size(); ++w) {
      for (std::uint64_t bits = block.known[w]; bits; bits &= bits - 1) {
        const int r = int(64 * w) + std::countr_zero(bits);
        const unsigned m = rangemap::detail::kRasterToMorton[unsigned(r)];
        const float log_odds = block.logOdds(r);  // decoded once for both uses
        known_[m >> 6] |= std::uint64_t{1} << (m & 63u);
        if (map_.isOccupied(Voxel{log_odds, 0, true})) occupied_[m >> 6] |= std::uint64_t{1} << (m & 63u);
        log_odds_[m] = std::clamp(log_odds, clamp_min_, clamp_max_);
      }
    }
    return writeInBlock(0, kBlockLevels);
  }

  /// The node `level` levels above the leaves over the block's Morton indices from `base`.
  Node writeInBlock(unsigned base, int level) {
    if (level == 1) return writeOctet(base);
    if (level == 2 ? known_[base >> 6] == 0 : std::all_of(known_.begin(), known_.end(), [](std::uint64_t w) { return w == 0; })) {
      return {};
    }
    const std::size_t at = openNode();
    const unsigned child_span = 1u << (3 * (level - 1));
    std::array<Node, 8> child{};
    for (unsigned c = 0; c < 8; ++c) child[c] = writeInBlock(base + c * child_span, level - 1);
    return closeNode(at, child, true);
  }

  /// The node over eight leaves, straight from the bit masks.
  Node writeOctet(unsigned base) {
    const auto known = static_cast<unsigned>((known_[base >> 6] >> (base & 63u)) & 0xFFu);
    if (known == 0) return {};
    const auto occupied = static_cast<unsigned>((occupied_[base >> 6] >> (base & 63u)) & 0xFFu);
    const float* lo = &log_odds_[base];
    if (known == 0xFFu && std::all_of(lo + 1, lo + 8, [&](float v) { return v == lo[0]; })) {
      ++nodes_;
      if constexpr (kStream == NodeStream::full) appendRecord(lo[0], 0);
      return {true, true, lo[0], (occupied & 1u) != 0};
    }
    nodes_ += 1 + std::size_t(std::popcount(known));
    if constexpr (kStream == NodeStream::binary) {
      const unsigned codes = kSpreadTwoBits[known & ~occupied] | (unsigned(kSpreadTwoBits[occupied]) << 1);
      bytes_.push_back(static_cast<char>(codes & 0xFFu));
      bytes_.push_back(static_cast<char>(codes >> 8));
      return {true, false};
    } else {
      float largest = -std::numeric_limits<float>::max();
      for (unsigned c = 0; c < 8; ++c) largest = (known >> c & 1u) ? std::max(largest, lo[c]) : largest;
      appendRecord(largest, known);
      for (unsigned c = 0; c < 8; ++c) {
        if (known >> c & 1u) appendRecord(lo[c], 0);
      }
      return {true, false, largest, false};
    }
  }

  /// A node of the full stream: its log-odds, then which children follow.
  void appendRecord(float log_odds, unsigned children) {
    char record[kRecordBytes];
    std::memcpy(record, &log_odds, sizeof log_odds);
    record[sizeof log_odds] = static_cast<char>(children);
    bytes_.append(record, sizeof record);
  }

  /// Counts an inner node and holds its record's place; returns where it is.
  std::size_t openNode() {
    ++nodes_;
    bytes_.append(kRecordBytes, '\0');
    return bytes_.size() - kRecordBytes;
  }

  /// Fills in the record of the node opened at `at`, or takes it back: as a leaf when it may
  /// collapse and its children allow, not at all when none of them exists.
  Node closeNode(std::size_t at, const std::array<Node, 8>& child, bool may_collapse) {
    const bool none = std::none_of(child.begin(), child.end(), [](const Node& n) { return n.exists; });
    const bool collapses = may_collapse && std::all_of(child.begin(), child.end(), [&](const Node& n) {
      return n.exists && n.leaf && n.log_odds == child[0].log_odds;
    });
    if (none || collapses) {
      bytes_.resize(at);
      nodes_ -= collapses ? 8 : 1;
      if constexpr (kStream == NodeStream::full) {
        if (collapses) appendRecord(child[0].log_odds, 0);  // a binary stream's record has no log-odds
      }
      return none ? Node{} : child[0];
    }
    if constexpr (kStream == NodeStream::binary) {
      unsigned codes = 0;
      for (unsigned c = 0; c < 8; ++c) {
        if (child[c].exists) codes |= (!child[c].leaf ? 3u : child[c].occupied ? 2u : 1u) << (2 * c);
      }
      bytes_[at] = static_cast<char>(codes & 0xFFu);
      bytes_[at + 1] = static_cast<char>(codes >> 8);
      return {true, false};
    } else {
      float largest = -std::numeric_limits<float>::max();
      unsigned children = 0;
      for (unsigned c = 0; c < 8; ++c) {
        if (!child[c].exists) continue;
        largest = std::max(largest, child[c].log_odds);
        children |= 1u << c;
      }
      std::memcpy(&bytes_[at], &largest, sizeof largest);
      bytes_[at + sizeof largest] = static_cast<char>(children);
      return {true, false, largest, false};
    }
  }

  const VoxelMap& map_;
  std::span<const BlockRef> blocks_;
  int threads_ = 1;
  float clamp_min_, clamp_max_;
  std::string bytes_;
  std::size_t nodes_ = 0;
  std::vector<std::string> chunk_bytes_;
  std::vector<BlockSubtree> subtrees_;
  // The block being written, in Morton order.
  std::array<std::uint64_t, 8> known_{}, occupied_{};
  std::array<float, VoxelMap::kBlockVoxels> log_odds_{};
};

}  // namespace

std::vector<OctreeFragment> btFragments(const VoxelMap& map, const OctreeTileSet& tiles) {
  const std::vector<BlockRef> blocks = blocksInTreeOrder(map, nullptr);
  std::vector<OctreeFragment> out;
  for (const OctreeTile& tile : tiles.tiles()) {
    // A block is the node at depth 13; the tile's blocks are the run of codes under its own.
    const int shift = 3 * (OctreeTile::kMaxDepth - tile.depth);
    auto below = [&](const BlockRef& b, std::uint64_t c) { return (b.code >> shift) < c; };
    const auto lo = std::lower_bound(blocks.begin(), blocks.end(), tile.code, below);
    const auto hi = std::lower_bound(lo, blocks.end(), tile.code + 1, below);
    NodeStreamWriter<NodeStream::binary> writer(map, std::span(lo, hi), map.options().threads);
    out.push_back(writer.writeTile(tile));
  }
  return out;
}

namespace detail {

void writeVoxelMapBt(const VoxelMap& map, const std::string& path, const VoxelIndex& centre, const KeyBox* region, std::size_t* skipped) {
  const std::vector<BlockRef> blocks = blocksInTreeOrder(map, skipped, centre, region);
  NodeStreamWriter<NodeStream::binary> writer(map, blocks, map.options().threads);
  writer.writeTree();
  const Eigen::Vector3d origin = map.mapOrigin() + centre.cast<double>() * map.resolution();
  std::uint64_t nodes = writer.nodeCount();
  const std::string stream = maximumLikelihoodPruned(writer.bytes(), nodes);  // as OctoMap's writeBinary
  writeOctreeFile(path, OctreeFileKind::binary, "OcTree", nodes, map.resolution(), origin, stream);
}

}  // namespace detail

void writeBt(const VoxelMap& map, const std::string& path, std::size_t* skipped) {
  detail::writeVoxelMapBt(map, path, VoxelIndex::Zero(), nullptr, skipped);
}

void writeOt(const VoxelMap& map, const std::string& path, std::size_t* skipped) {
  const std::vector<BlockRef> blocks = blocksInTreeOrder(map, skipped);
  NodeStreamWriter<NodeStream::full> writer(map, blocks, map.options().threads);
  writer.writeTree();
  io::detail::writeOctreeFile(path, io::detail::OctreeFileKind::full, "OcTree", writer.nodeCount(), map.resolution(), map.mapOrigin(),
                              writer.bytes());
}

}  // namespace rangemap::io

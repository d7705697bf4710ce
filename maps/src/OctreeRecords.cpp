// OccupancyOctree's recorded insertions, for exact re-mapping: traceScan records what insertScan
// would apply, applyScanUpdates applies such a record (in every block or in some only), and
// eraseBlocks forgets blocks of leaves, so that records replayed into them rebuild them.
#include <rangemap/maps/OccupancyOctree.h>

#include "OctoMapUpdate.h"
#include "OctreeBatchUpdate.h"

#include <algorithm>
#include <stdexcept>

namespace rangemap {
namespace {

using OctreeNode = octomap::OcTreeNode;

constexpr unsigned kLeavesPerBlockBits = 9;  // 8×8×8 leaves: three tree levels
constexpr unsigned kBlockDepth = 16 - 3;

/// The record of a scan's updates, from its codes ((Morton code << 1) | occupied, increasing).
OctreeScanUpdates recordOfCodes(const std::vector<std::uint64_t>& codes) {
  OctreeScanUpdates out;
  for (const std::uint64_t code : codes) {
    const std::uint64_t leaf = code >> 1;
    const std::uint64_t key = leaf >> kLeavesPerBlockBits;
    if (out.blocks.empty() || out.blocks.back().key != key) out.blocks.push_back({key, {}, {}});
    const unsigned m = unsigned(leaf & 511u);
    auto& words = (code & 1u) ? out.blocks.back().occupied : out.blocks.back().free;
    words[m >> 6] |= std::uint64_t{1} << (m & 63u);
    ++((code & 1u) ? out.occupied_updates : out.free_updates);
  }
  return out;
}

/// The codes of a record's blocks (those in `only` when given), in increasing order.
std::vector<std::uint64_t> codesOfRecord(const OctreeScanUpdates& updates, const std::unordered_set<std::uint64_t>* only) {
  std::vector<std::uint64_t> codes;
  for (const OctreeScanUpdates::Block& block : updates.blocks) {
    if (only && !only->contains(block.key)) continue;
    for (unsigned w = 0; w < 8; ++w) {
      for (std::uint64_t bits = block.free[w] | block.occupied[w]; bits; bits &= bits - 1) {
        const unsigned m = 64 * w + unsigned(__builtin_ctzll(bits));
        const std::uint64_t hit = (block.occupied[w] >> (m & 63u)) & 1u;
        codes.push_back((((block.key << kLeavesPerBlockBits) | m) << 1) | hit);
      }
    }
  }
  return codes;
}

/// Frees a node's descendants through OctoMap's own calls: the tree frees a node's children only
/// when it prunes it, so every child is made an equal leaf first.
void makeLeaf(octomap::OcTree& tree, OctreeNode* node) {
  if (!tree.nodeHasChildren(node)) return;
  for (unsigned i = 0; i < 8; ++i) {
    OctreeNode* child = tree.nodeChildExists(node, i) ? tree.getNodeChild(node, i) : tree.createNodeChild(node, i);
    makeLeaf(tree, child);
    child->setLogOdds(0.0f);
  }
  tree.pruneNode(node);
}

/// Deletes child `pos` of a node with everything below it.
void deleteSubtree(octomap::OcTree& tree, OctreeNode* parent, unsigned pos) {
  makeLeaf(tree, tree.getNodeChild(parent, pos));
  tree.deleteNodeChild(parent, pos);
}

/// Deletes child `pos` of a node after the last of its own children was deleted: OctoMap then
/// still holds the child's (empty) children array, which only pruning frees.
void deleteEmptied(octomap::OcTree& tree, OctreeNode* parent, unsigned pos) {
  OctreeNode* node = tree.getNodeChild(parent, pos);
  for (unsigned i = 0; i < 8; ++i) tree.createNodeChild(node, i)->setLogOdds(0.0f);
  tree.pruneNode(node);
  tree.deleteNodeChild(parent, pos);
}

/// Deletes the blocks with the given keys (sorted) from a tree, depth-first in one walk.
class BlockEraser {
 public:
  BlockEraser(octomap::OcTree& tree, std::vector<std::uint64_t> keys) : tree_(tree), keys_(std::move(keys)) {}

  void erase() {
    OctreeNode* root = tree_.getRoot();
    if (!root || keys_.empty()) return;
    if (descend(root, 0, 0, keys_.size())) tree_.clear();
  }

 private:
  static unsigned childAt(std::uint64_t key, unsigned depth) { return unsigned(key >> (3 * (kBlockDepth - 1 - depth))) & 7u; }

  /// Deletes the blocks of keys [b, e) below a node at `depth`; returns whether the node is left
  /// without children (with an empty children array: deleteEmptied).
  bool descend(OctreeNode* node, unsigned depth, std::size_t b, std::size_t e) {
    if (!tree_.nodeHasChildren(node)) tree_.expandNode(node);  // a pruned node around the blocks
    for (std::size_t i = b; i < e;) {
      const unsigned pos = childAt(keys_[i], depth);
      std::size_t j = i + 1;
      while (j < e && childAt(keys_[j], depth) == pos) ++j;
      if (tree_.nodeChildExists(node, pos)) {
        OctreeNode* child = tree_.getNodeChild(node, pos);
        if (depth + 1 == kBlockDepth) {
          deleteSubtree(tree_, node, pos);
        } else if (descend(child, depth + 1, i, j)) {
          deleteEmptied(tree_, node, pos);
        }
      }
      i = j;
    }
    if (!tree_.nodeHasChildren(node)) return true;
    node->updateOccupancyChildren();
    return false;
  }

  octomap::OcTree& tree_;
  std::vector<std::uint64_t> keys_;
};

}  // namespace

OctreeScanUpdates OccupancyOctree::traceScan(const Scan& scan, InsertStats* stats) const {
  if (options_.occupancy.sensor_model == SensorModel::range_uncertainty) {
    throw std::logic_error("OccupancyOctree::traceScan records OctoMap's sensor model; the range_uncertainty model has no record");
  }
  const OctoMapKeying keying(tree_.getResolution());
  const detail::OctoMapScanUpdate update(keying, scan, options_.occupancy.max_range_m, options_.discretize, options_.threads);
  OctreeScanUpdates record = recordOfCodes(update.sortedCodes(options_.threads));
  if (record.free_updates + record.occupied_updates > 0) record.key_box = update.keyBox();
  if (stats) *stats += update.stats();
  return record;
}

bool OccupancyOctree::applyScanUpdates(const OctreeScanUpdates& updates, const std::unordered_set<std::uint64_t>* only) {
  std::vector<std::uint64_t> codes = codesOfRecord(updates, only);
  if (codes.empty()) return false;
  detail::OctreeBatchUpdate<octomap::OcTree>(tree_, std::move(codes)).apply();
  if (known_keys_) known_keys_->add(updates.key_box);
  return true;
}

void OccupancyOctree::eraseBlocks(const std::unordered_set<std::uint64_t>& keys) {
  std::vector<std::uint64_t> sorted(keys.begin(), keys.end());
  std::sort(sorted.begin(), sorted.end());
  BlockEraser(tree_, std::move(sorted)).erase();
}

}  // namespace rangemap

#pragma once

#include "OctoMapUpdate.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace rangemap::detail {

/// Applies a scan's updates to an OctoMap tree in one depth-first traversal instead of one
/// root-to-leaf descent per voxel: keys are sorted in the tree's own child order (Morton order,
/// most significant level first), so every path prefix is walked once, and each inner node is
/// re-evaluated (pruned, or set to the maximum of its children) once, after its whole subtree.
///
/// The result equals calling tree.updateNode(key, occupied, lazy_eval = false) for every key in
/// any order, as OctoMap's insertPointCloud does: the scan's keys are distinct, an update to one
/// voxel does not change another voxel's leaf, OctoMap's early abort (skip an update when the
/// deepest existing node on the key's path is already clamped in that direction) is decided by
/// that node's value, which expansion copies to the children, and pruning in the middle of the
/// scan or at the end gives the same leaves. The parity tests check this against OctoMap itself.
template <class Tree>
class OctreeBatchUpdate {
 public:
  using Node = typename Tree::NodeType;

  OctreeBatchUpdate(Tree& tree, const OctoMapScanUpdate& update) : tree_(tree) {
    const float hit = tree.getProbHitLog(), miss = tree.getProbMissLog();
    update.forEach([&](const octomap::OcTreeKey& k, bool occupied) { items_.push_back({morton(k), k, occupied ? hit : miss}); });
    std::sort(items_.begin(), items_.end(), [](const Item& a, const Item& b) { return a.code < b.code; });
  }

  void apply() {
    if (items_.empty()) return;
    // OctoMap's own call for the first key creates the root when the tree is empty.
    std::size_t first = 0;
    if (!tree_.getRoot()) {
      tree_.updateNode(items_.front().key, items_.front().update, false);
      first = 1;
    }
    if (first < items_.size()) descend(tree_.getRoot(), 0, first, items_.size(), false);
  }

 private:
  struct Item {
    std::uint64_t code;
    octomap::OcTreeKey key;
    float update;
  };

  static constexpr unsigned kDepth = 16;

  static unsigned childAt(const octomap::OcTreeKey& k, unsigned depth) {
    const unsigned bit = kDepth - 1 - depth;
    return ((k[0] >> bit) & 1u) | (((k[1] >> bit) & 1u) << 1) | (((k[2] >> bit) & 1u) << 2);
  }

  static std::uint64_t morton(const octomap::OcTreeKey& k) {
    std::uint64_t code = 0;
    for (unsigned d = 0; d < kDepth; ++d) code = (code << 3) | childAt(k, d);
    return code;
  }

  bool clampedFor(const Node* node, float update) const {
    const float v = node->getLogOdds();
    return (update >= 0 && v >= tree_.getClampingThresMaxLog()) || (update <= 0 && v <= tree_.getClampingThresMinLog());
  }

  /// Keeps, in order, the items of [b, e) whose update a childless node of this value would not
  /// abort; returns the new end.
  std::size_t dropAborted(const Node* node, std::size_t b, std::size_t e) {
    return static_cast<std::size_t>(std::stable_partition(items_.begin() + long(b), items_.begin() + long(e),
                                                          [&](const Item& it) { return !clampedFor(node, it.update); }) -
                                    items_.begin());
  }

  void descend(Node* node, unsigned depth, std::size_t b, std::size_t e, bool just_created) {
    if (!just_created && !tree_.nodeHasChildren(node)) {
      e = dropAborted(node, b, e);
      if (b == e) return;
    }
    if (depth == kDepth) {
      tree_.updateNodeLogOdds(node, items_[b].update);  // keys are distinct: one item here
      return;
    }
    if (!just_created && !tree_.nodeHasChildren(node)) tree_.expandNode(node);  // a pruned node
    for (std::size_t i = b; i < e;) {
      const unsigned pos = childAt(items_[i].key, depth);
      std::size_t j = i + 1;
      while (j < e && childAt(items_[j].key, depth) == pos) ++j;
      bool created = false;
      if (!tree_.nodeChildExists(node, pos)) {
        tree_.createNodeChild(node, pos);
        created = true;
      }
      descend(tree_.getNodeChild(node, pos), depth + 1, i, j, created);
      i = j;
    }
    if (!tree_.pruneNode(node)) node->updateOccupancyChildren();
  }

  Tree& tree_;
  std::vector<Item> items_;
};

/// One scan into an OctoMap tree with insertPointCloud's semantics (see OccupancyOctree).
template <class Tree>
InsertStats insertOctoMapScan(Tree& tree, const Scan& scan, double max_range, bool discretize, int threads) {
  const OctoMapKeying keying(tree.getResolution());
  const OctoMapScanUpdate update(keying, scan, max_range, discretize, threads);
  OctreeBatchUpdate<Tree>(tree, update).apply();
  return update.stats();
}

}  // namespace rangemap::detail

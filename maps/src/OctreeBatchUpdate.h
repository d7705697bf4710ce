#pragma once

#include "OctoMapUpdate.h"

#include <rangemap/maps/Morton.h>

#include <algorithm>
#include <cstdint>
#include <utility>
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

  OctreeBatchUpdate(Tree& tree, const OctoMapScanUpdate& update, int threads) : OctreeBatchUpdate(tree, update.sortedCodes(threads)) {}
  /// Updates as OctoMapScanUpdate::sortedCodes gives them: distinct keys, in increasing order.
  OctreeBatchUpdate(Tree& tree, std::vector<std::uint64_t> codes)
      : tree_(tree), hit_(tree.getProbHitLog()), miss_(tree.getProbMissLog()), codes_(std::move(codes)) {}

  void apply() {
    if (codes_.empty()) return;
    // OctoMap's own call for the first key creates the root when the tree is empty.
    std::size_t first = 0;
    if (!tree_.getRoot()) {
      tree_.updateNode(keyOf(codes_.front()), updateOf(codes_.front()), false);
      first = 1;
    }
    if (first < codes_.size()) descend(tree_.getRoot(), 0, first, codes_.size(), false);
  }

 private:
  static constexpr unsigned kDepth = 16;

  /// The child of a node at `depth` on the path of the key with this code (x bit, y bit << 1,
  /// z bit << 2: OctoMap's child order).
  static unsigned childAt(std::uint64_t code, unsigned depth) { return unsigned(code >> (3 * (kDepth - 1 - depth) + 1)) & 7u; }

  static octomap::OcTreeKey keyOf(std::uint64_t code) { return keyOfMorton(code >> 1); }
  float updateOf(std::uint64_t code) const { return (code & 1) ? hit_ : miss_; }

  bool clampedFor(const Node* node, float update) const {
    const float v = node->getLogOdds();
    return (update >= 0 && v >= tree_.getClampingThresMaxLog()) || (update <= 0 && v <= tree_.getClampingThresMinLog());
  }

  /// Keeps, in order, the codes of [b, e) whose update a childless node of this value would not
  /// abort; returns the new end.
  std::size_t dropAborted(const Node* node, std::size_t b, std::size_t e) {
    return static_cast<std::size_t>(std::stable_partition(codes_.begin() + long(b), codes_.begin() + long(e),
                                                          [&](std::uint64_t c) { return !clampedFor(node, updateOf(c)); }) -
                                    codes_.begin());
  }

  void descend(Node* node, unsigned depth, std::size_t b, std::size_t e, bool just_created) {
    if (!just_created && !tree_.nodeHasChildren(node)) {
      e = dropAborted(node, b, e);
      if (b == e) return;
    }
    if (depth == kDepth) {
      tree_.updateNodeLogOdds(node, updateOf(codes_[b]));  // keys are distinct: one code here
      return;
    }
    if (!just_created && !tree_.nodeHasChildren(node)) tree_.expandNode(node);  // a pruned node
    for (std::size_t i = b; i < e;) {
      const unsigned pos = childAt(codes_[i], depth);
      std::size_t j = i + 1;
      while (j < e && childAt(codes_[j], depth) == pos) ++j;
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
  float hit_, miss_;
  std::vector<std::uint64_t> codes_;  // OctoMapScanUpdate::sortedCodes
};

/// One scan into an OctoMap tree with insertPointCloud's semantics (see OccupancyOctree); grows
/// `known_keys` (when there is one) to hold every key the scan updated.
template <class Tree>
InsertStats insertOctoMapScan(Tree& tree, const Scan& scan, double max_range, bool discretize, int threads,
                              std::optional<KeyBox>& known_keys) {
  const OctoMapKeying keying(tree.getResolution());
  const OctoMapScanUpdate update(keying, scan, max_range, discretize, threads);
  OctreeBatchUpdate<Tree>(tree, update, threads).apply();
  if (known_keys && update.stats().free_updates + update.stats().occupied_updates > 0) known_keys->add(update.keyBox());
  return update.stats();
}

}  // namespace rangemap::detail

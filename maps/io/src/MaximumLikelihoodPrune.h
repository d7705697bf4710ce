#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace rangemap::io::detail {

/// The .bt node stream OctoMap's writeBinary writes for the OcTree whose writeBinaryConst stream
/// `stream` is (pre-order, a 16-bit record of two-bit child codes per inner node). writeBinary
/// first makes the tree maximum-likelihood (each node at the clamping bound on its side of the
/// occupancy threshold) and prunes it: from depth 15 up to depth 1, each level's nodes whose
/// eight children are leaves of equal value collapse into a leaf, and pruning stops after the
/// first level where none does (OcTreeBaseImpl::prune). A leaf's code is its maximum-likelihood
/// value, so the stream alone decides what collapses. `nodes` is the tree's node count, as the
/// header gives it; it drops by the nodes pruned away. For OcTree streams: a ColorOcTree's
/// nodes are equal only with equal colours too. Throws std::logic_error on a malformed stream.
std::string maximumLikelihoodPruned(std::string_view stream, std::uint64_t& nodes);

}  // namespace rangemap::io::detail

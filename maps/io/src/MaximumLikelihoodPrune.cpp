#include "MaximumLikelihoodPrune.h"

#include <array>
#include <stdexcept>
#include <vector>

namespace rangemap::io::detail {
namespace {

constexpr unsigned kInner = 3;       // the two-bit code of a child with children
constexpr unsigned kTreeDepth = 16;  // OctoMap's

/// The 16-bit record at `pos`: child i's code in bits 2i and 2i+1 (children 0-3 in the first byte).
unsigned recordAt(std::string_view s, std::size_t pos) { return std::uint8_t(s[pos]) | (unsigned(std::uint8_t(s[pos + 1])) << 8); }

/// Pass one: for every inner node in pre-order, the leaf code it collapses into when every
/// level below it is pruned (0: it stays inner), and how many nodes collapse at each depth.
class CollapseFinder {
 public:
  explicit CollapseFinder(std::string_view stream) : s_(stream) {}

  void run() {
    if (!s_.empty()) visit(0);
    if (pos_ != s_.size()) throw std::logic_error("maximumLikelihoodPruned: bytes after the root's subtree");
  }
  const std::vector<std::uint8_t>& collapsesInto() const { return collapses_into_; }
  /// The deepest depth at which nothing collapses, where OctoMap's pruning stops (0: never).
  unsigned stopDepth() const {
    for (unsigned d = kTreeDepth - 1; d > 0; --d) {
      if (counts_[d] == 0) return d;
    }
    return 0;
  }

 private:
  unsigned visit(unsigned depth) {
    if (depth >= kTreeDepth || pos_ + 2 > s_.size()) throw std::logic_error("maximumLikelihoodPruned: malformed stream");
    const unsigned record = recordAt(s_, pos_);
    pos_ += 2;
    const std::size_t index = collapses_into_.size();
    collapses_into_.push_back(0);
    unsigned first = 0;
    bool uniform = true;
    for (unsigned i = 0; i < 8; ++i) {
      unsigned code = (record >> (2 * i)) & 3u;
      if (code == kInner) code = visit(depth + 1);
      if (i == 0) first = code;
      uniform = uniform && code != 0 && code != kInner && code == first;
    }
    if (depth == 0 || !uniform) return kInner;  // the root is never pruned
    collapses_into_[index] = std::uint8_t(first);
    ++counts_[depth];
    return first;
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  std::vector<std::uint8_t> collapses_into_;
  std::array<std::uint64_t, kTreeDepth> counts_{};
};

/// Pass two: the stream again, the collapsing nodes below the stop depth written as leaves of
/// their parents and their subtrees left out.
class PrunedWriter {
 public:
  PrunedWriter(std::string_view stream, const std::vector<std::uint8_t>& collapses_into, unsigned stop_depth)
      : s_(stream), collapses_into_(collapses_into), stop_depth_(stop_depth) {}

  std::string run() {
    out_.reserve(s_.size());
    if (!s_.empty()) write(0);
    return std::move(out_);
  }
  std::uint64_t removed() const { return removed_; }

 private:
  unsigned readRecord() {
    const unsigned record = recordAt(s_, pos_);
    pos_ += 2;
    ++index_;
    return record;
  }
  /// Steps over a subtree; returns its node count.
  std::uint64_t skip() {
    const unsigned record = readRecord();
    std::uint64_t n = 1;
    for (unsigned i = 0; i < 8; ++i) {
      const unsigned code = (record >> (2 * i)) & 3u;
      n += code == kInner ? skip() : code != 0;
    }
    return n;
  }
  void write(unsigned depth) {
    const unsigned record = readRecord();
    const std::size_t at = out_.size();
    out_.append(2, '\0');  // the record, once its children are known
    unsigned written = 0;
    for (unsigned i = 0; i < 8; ++i) {
      unsigned code = (record >> (2 * i)) & 3u;
      if (code == kInner && depth + 1 > stop_depth_ && collapses_into_[index_] != 0) {
        code = collapses_into_[index_];
        removed_ += skip() - 1;
      } else if (code == kInner) {
        write(depth + 1);
      }
      written |= code << (2 * i);
    }
    out_[at] = char(written & 0xFFu);
    out_[at + 1] = char(written >> 8);
  }

  std::string_view s_;
  const std::vector<std::uint8_t>& collapses_into_;
  unsigned stop_depth_;
  std::size_t pos_ = 0, index_ = 0;
  std::string out_;
  std::uint64_t removed_ = 0;
};

}  // namespace

std::string maximumLikelihoodPruned(std::string_view stream, std::uint64_t& nodes) {
  CollapseFinder finder(stream);
  finder.run();
  PrunedWriter writer(stream, finder.collapsesInto(), finder.stopDepth());
  std::string out = writer.run();
  nodes -= writer.removed();
  return out;
}

}  // namespace rangemap::io::detail

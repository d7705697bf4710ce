#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

namespace rangemap {

/// Semantic labels per pixel of a range image, as MRPT's TPixelLabelInfo: pixel (row, col)
/// carries label i when bit i of its bit field is set, and `names` says what label i is.
/// `bitfield_bytes` (1, 2, 4 or 8) is MRPT's BITFIELD_BYTES, the width a rawlog stores each
/// pixel's field in; label ids must stay below 8 × bitfield_bytes.
struct PixelLabels {
  using BitFields = Eigen::Matrix<std::uint64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  std::uint8_t bitfield_bytes = 1;
  BitFields bits;
  std::map<std::uint32_t, std::string> names;

  explicit PixelLabels(std::uint8_t bytes = 1) : bitfield_bytes(bytes) {
    if (bytes != 1 && bytes != 2 && bytes != 4 && bytes != 8) {
      throw std::invalid_argument("PixelLabels: the bit field is 1, 2, 4 or 8 bytes wide");
    }
  }

  int maxLabels() const { return 8 * bitfield_bytes; }
  Eigen::Index rows() const { return bits.rows(); }
  Eigen::Index cols() const { return bits.cols(); }

  /// Every pixel without labels.
  void setSize(Eigen::Index rows, Eigen::Index cols) { bits = BitFields::Zero(rows, cols); }
  void setLabel(Eigen::Index row, Eigen::Index col, unsigned label) { bits(row, col) |= bitOf(label); }
  void unsetLabel(Eigen::Index row, Eigen::Index col, unsigned label) { bits(row, col) &= ~bitOf(label); }
  void unsetAll(Eigen::Index row, Eigen::Index col) { bits(row, col) = 0; }
  bool checkLabel(Eigen::Index row, Eigen::Index col, unsigned label) const { return (bits(row, col) & bitOf(label)) != 0; }
  void setLabelName(unsigned label, const std::string& name) { names[label] = name; }

  friend bool operator==(const PixelLabels& a, const PixelLabels& b) {
    return a.bitfield_bytes == b.bitfield_bytes && a.bits.rows() == b.bits.rows() && a.bits.cols() == b.bits.cols() &&
           a.bits == b.bits && a.names == b.names;
  }

 private:
  std::uint64_t bitOf(unsigned label) const {
    if (label >= unsigned(maxLabels())) {
      throw std::out_of_range("PixelLabels: label " + std::to_string(label) + " does not fit in " +
                              std::to_string(int(bitfield_bytes)) + "-byte bit fields");
    }
    return std::uint64_t{1} << label;
  }
};

}  // namespace rangemap

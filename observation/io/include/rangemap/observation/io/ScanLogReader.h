#pragma once

#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/observation/io/ScanGraphReader.h>

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>

namespace rangemap::io {

/// Reads OctoMap's plain-text scan log (what log2graph converts into a scan graph, read as
/// ScanGraph::readPlainASCII reads it) one node at a time: a line "NODE x y z roll pitch yaw"
/// opens a node (its pose: metres and radians), each following line "x y z" is one of its points
/// in the node's frame; numbers are read as floats and anything after the third (the sixth on a
/// NODE line) is ignored, as OctoMap ignores it. Lines that are empty, start with '#' or start
/// with a space are skipped, as OctoMap skips them; so are lines holding only whitespace (OctoMap
/// would read a point of zeros and uninitialised values from them). Unlike OctoMap's reader, a last
/// line without a line end is read (OctoMap drops it). Plain, gzip or zstd files. Errors are
/// FileErrors naming the file and the line: a point before the first NODE, a line with too few
/// numbers or one that is not a number, a number beyond float's range, a pose that is not
/// finite, a line longer than 1 MiB.
class ScanLogReader {
 public:
  /// Opens `path`. Throws FileError.
  explicit ScanLogReader(std::string path);

  /// The next node (its id: its index in the log), or nothing after the last. The pose is the
  /// one OctoMap makes of the line (octomathQuaternionFromEuler). Throws FileError.
  std::optional<ScanGraphNode> next();

  /// Whether the file's first line that OctoMap would not skip is a NODE line (a scan log, not
  /// a rawlog or anything else). Never throws; false for a file that cannot be read.
  static bool looksLike(const std::string& path);

  /// The nodes returned so far.
  std::size_t nodesRead() const { return nodes_; }
  const std::string& path() const { return file_.path(); }

 private:
  bool nextLine(std::string& line);

  CompressedInputFile file_;
  std::string buffer_;
  std::size_t begin_ = 0;  // the unread part of buffer_ starts here
  std::uint64_t line_ = 0;
  std::size_t nodes_ = 0;
  std::optional<ScanGraphNode> pending_;  // the node whose points are being read
};

/// octomath::Quaternion(roll, pitch, yaw), the rotation of OctoMap's Pose6D(x, y, z, roll, pitch,
/// yaw), computed as octomath computes it (a double rotation matrix, then each part's float);
/// octomath's order: u (the scalar part), x, y, z.
Eigen::Vector4f octomathQuaternionFromEuler(double roll, double pitch, double yaw);

}  // namespace rangemap::io

#pragma once

#include <rangemap/files/CompressedInputFile.h>

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::io {

/// One node of an OctoMap scan graph (octomap::ScanNode): a point cloud in the node's frame and
/// the node's pose, as OctoMap holds them (floats rounded from the file's doubles).
struct ScanGraphNode {
  std::uint32_t id = 0;
  std::vector<Eigen::Vector3f> points;
  Eigen::Vector3f translation = Eigen::Vector3f::Zero();
  /// octomath::Quaternion's order: u (the scalar part), x, y, z.
  Eigen::Vector4f rotation = Eigen::Vector4f(1, 0, 0, 0);
};

/// Reads OctoMap's binary scan graph (`.graph`, as ScanGraph::writeBinary writes it: the node
/// count, each node's points, pose and id, then the edges) one node at a time, so memory holds
/// one node's cloud. Plain, gzip or zstd files. Every count is checked against the data (a count
/// that claims more than the file holds fails at the file's end, allocating no more than it
/// holds), every size field against the 3 or 4 OctoMap writes, every pose for finite values and
/// a unit quaternion (within 1e-3: OctoMap rotates by q·v·q̄, which scales a non-unit q's
/// points); errors are FileErrors naming the file, the byte offset and the node.
class ScanGraphReader {
 public:
  /// Opens `path` and reads the node count. Throws FileError.
  explicit ScanGraphReader(std::string path);

  /// The next node, or nothing after the last one (the edges are then read and checked: that
  /// they fit the file, name nodes of the graph, and end it). Throws FileError.
  std::optional<ScanGraphNode> next();

  /// The node count the file declares.
  std::size_t size() const { return nodes_; }
  /// The edges, once next() has returned nothing.
  std::size_t edges() const { return edges_; }
  const std::string& path() const { return file_.path(); }

 private:
  void readEdges();

  CompressedInputFile file_;
  std::size_t nodes_ = 0;
  std::size_t read_ = 0;
  std::size_t edges_ = 0;
  std::vector<std::uint32_t> ids_;
  bool done_ = false;
};

/// What OctoMap's graph2tree inserts for a node: its points in the world frame and the sensor
/// origin, computed as graph2tree computes them, in octomath's float quaternion arithmetic
/// (points p → q·p·q̄ + t; origin: the node pose applied to its inverse applied to t), so that
/// the tree built from them is graph2tree's leaf for leaf. `points_global` is graph2tree's -g:
/// the points are already in the world frame and the origin is t. Transforms `node.points` in
/// place and returns the origin.
Eigen::Vector3f toWorldFrameAsGraph2tree(ScanGraphNode& node, bool points_global = false);
/// The same into `world` (resized to the node's points), the node left as it is.
Eigen::Vector3f toWorldFrameAsGraph2tree(const ScanGraphNode& node, std::vector<Eigen::Vector3f>& world, bool points_global = false);

}  // namespace rangemap::io

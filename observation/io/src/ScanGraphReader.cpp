#include <rangemap/observation/io/ScanGraphReader.h>

#include <rangemap/files/FileError.h>

#include <algorithm>
#include <cmath>
#include <cstring>

// The layout is octomap's (ScanGraph.cpp, Pointcloud.cpp, math/Vector3.cpp, math/Quaternion.cpp):
// every number little-endian; a Vector3 is an int32 3 then three float64, a Quaternion an int32 4
// then four float64 (u x y z); OctoMap rounds each float64 to float as it reads it.
namespace rangemap::io {
namespace {

constexpr std::size_t kPointBytes = 4 + 3 * 8;
constexpr std::size_t kPoseBytes = (4 + 3 * 8) + (4 + 4 * 8);

double doubleAt(const std::uint8_t* p) {
  double v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

std::int32_t int32At(const std::uint8_t* p) {
  std::int32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

std::string nodeName(std::size_t index) { return "node " + std::to_string(index); }

/// A pose record: translation and rotation, with their size fields checked and values finite,
/// the quaternion of unit length.
void readPose(CompressedInputFile& file, const std::string& owner, Eigen::Vector3f& t, Eigen::Vector4f& q) {
  const std::uint64_t at = file.offset();
  std::uint8_t b[kPoseBytes];
  file.readExact(b, sizeof b, (owner + "'s pose").c_str());
  if (int32At(b) != 3 || int32At(b + 28) != 4) {
    throw FileError(file.path(), owner + ": a pose's size fields are " + std::to_string(int32At(b)) + " and " +
                                     std::to_string(int32At(b + 28)) + ", not 3 and 4 (not an OctoMap scan graph?)",
                    at);
  }
  double norm2 = 0;
  for (int i = 0; i < 3; ++i) t[i] = float(doubleAt(b + 4 + 8 * i));
  for (int i = 0; i < 4; ++i) {
    const double v = doubleAt(b + 32 + 8 * i);
    q[i] = float(v);
    norm2 += v * v;
  }
  if (!t.allFinite() || !q.allFinite()) throw FileError(file.path(), owner + ": the pose is not finite", at);
  if (!(std::abs(std::sqrt(norm2) - 1.0) <= 1e-3)) {
    throw FileError(file.path(), owner + ": the pose's quaternion has length " + std::to_string(std::sqrt(norm2)) + ", not 1", at);
  }
}

}  // namespace

ScanGraphReader::ScanGraphReader(std::string path) : file_(path) {
  nodes_ = file_.readValue<std::uint32_t>("the node count");
}

std::optional<ScanGraphNode> ScanGraphReader::next() {
  if (read_ == nodes_) {
    if (!done_) readEdges();
    return std::nullopt;
  }
  const std::string owner = nodeName(read_);
  ScanGraphNode node;
  const std::uint64_t count = file_.readValue<std::uint32_t>((owner + "'s point count").c_str());
  std::vector<std::uint8_t> chunk;
  constexpr std::uint64_t kChunkPoints = 1 << 16;  // grown a chunk at a time: a corrupt count fails at the end
  for (std::uint64_t done = 0; done < count;) {
    const std::uint64_t m = std::min(kChunkPoints, count - done);
    const std::uint64_t at = file_.offset();
    file_.readArray(chunk, m * kPointBytes, (owner + "'s points").c_str());
    for (std::uint64_t i = 0; i < m; ++i) {
      const std::uint8_t* r = chunk.data() + i * kPointBytes;
      if (int32At(r) != 3) {
        throw FileError(file_.path(), owner + ", point " + std::to_string(done + i) + ": size field " + std::to_string(int32At(r)) +
                                          ", not 3 (not an OctoMap scan graph?)",
                        at + i * kPointBytes);
      }
      node.points.emplace_back(float(doubleAt(r + 4)), float(doubleAt(r + 12)), float(doubleAt(r + 20)));
    }
    done += m;
  }
  readPose(file_, owner, node.translation, node.rotation);
  node.id = file_.readValue<std::uint32_t>((owner + "'s id").c_str());
  ids_.push_back(node.id);
  ++read_;
  return node;
}

void ScanGraphReader::readEdges() {
  done_ = true;
  edges_ = file_.readValue<std::uint32_t>("the edge count");
  std::sort(ids_.begin(), ids_.end());
  for (std::size_t e = 0; e < edges_; ++e) {
    const std::string owner = "edge " + std::to_string(e);
    const std::uint64_t at = file_.offset();
    const auto first = file_.readValue<std::uint32_t>((owner + "'s first node").c_str());
    const auto second = file_.readValue<std::uint32_t>((owner + "'s second node").c_str());
    for (const std::uint32_t id : {first, second}) {
      if (!std::binary_search(ids_.begin(), ids_.end(), id)) {
        throw FileError(file_.path(), owner + " names node id " + std::to_string(id) + ", which the graph does not hold", at);
      }
    }
    Eigen::Vector3f t;
    Eigen::Vector4f q;
    readPose(file_, owner, t, q);
    (void)file_.readValue<double>((owner + "'s weight").c_str());
  }
  std::uint8_t extra;
  const std::uint64_t end = file_.offset();
  if (file_.read(&extra, 1) != 0) throw FileError(file_.path(), "data after the last edge (not an OctoMap scan graph?)", end);
}

}  // namespace rangemap::io

// OctoMap scan graphs (.graph) and the plain-text scan logs log2graph converts into them as
// map-build input: each node a frame whose end points are made on the worker threads exactly as
// graph2tree makes them (io::toWorldFrameAsGraph2tree).
#include "Input.h"

#include <rangemap/observation/io/ScanGraphReader.h>
#include <rangemap/observation/io/ScanLogReader.h>

#include <stdexcept>

namespace rangemap::app {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// What a node reader tells --info beyond its nodes and points.
nlohmann::json described(const io::ScanGraphReader& r) {
  return {{"format", "OctoMap scan graph"}, {"nodes", r.size()}, {"edges", r.edges()}};
}
nlohmann::json described(const io::ScanLogReader& r) { return {{"format", "OctoMap scan log"}, {"nodes", r.nodesRead()}}; }

std::string kindOf(const io::ScanGraphReader&) { return "graph"; }
std::string kindOf(const io::ScanLogReader&) { return "scanlog"; }

std::optional<std::size_t> nodeCount(const io::ScanGraphReader& r) { return r.size(); }
std::optional<std::size_t> nodeCount(const io::ScanLogReader&) { return std::nullopt; }  // known only once read

template <class NodeReader>
class ScanGraphSource : public FrameSource {
 public:
  explicit ScanGraphSource(const MapBuildConfig& c) : config_(c), reader_(c.input) {}

  std::optional<Frame> next() override {
    std::optional<io::ScanGraphNode> node = reader_.next();
    if (!node) return std::nullopt;
    auto shared = std::make_shared<const io::ScanGraphNode>(std::move(*node));
    Frame frame{index_, double(index_), nullptr, {}, Pose3D()};  // the points carry the node's pose
    frame.world_points = [shared, global = config_.graph_global] {
      WorldPoints w;
      w.origin = io::toWorldFrameAsGraph2tree(*shared, w.points, global);
      return w;
    };
    ++index_;
    return frame;
  }
  bool framesCarryPoses() const override { return true; }
  std::optional<io::Trajectory> ownPoses() const override { return std::nullopt; }
  io::Trajectory loadPoses(const std::string&) const override {
    throw std::invalid_argument("a scan graph's nodes carry their own poses: --poses does not apply to " + config_.input);
  }
  std::string kind() const override { return kindOf(reader_); }
  std::optional<std::size_t> sizeHint() const override { return nodeCount(reader_); }
  nlohmann::json describe() override {
    std::size_t points = 0;
    while (auto node = reader_.next()) points += node->points.size();
    nlohmann::json j = described(reader_);
    j["input"] = config_.input;
    j["points"] = points;
    return j;
  }

 private:
  MapBuildConfig config_;
  NodeReader reader_;
  std::size_t index_ = 0;
};

}  // namespace

bool looksLikeScanGraph(const std::string& path) {
  return endsWith(path, ".graph") || endsWith(path, ".graph.gz") || endsWith(path, ".graph.zst");
}

bool looksLikeScanLog(const std::string& path) { return io::ScanLogReader::looksLike(path); }

std::unique_ptr<FrameSource> openScanGraph(const MapBuildConfig& config) {
  return std::make_unique<ScanGraphSource<io::ScanGraphReader>>(config);
}
std::unique_ptr<FrameSource> openScanLog(const MapBuildConfig& config) {
  return std::make_unique<ScanGraphSource<io::ScanLogReader>>(config);
}

}  // namespace rangemap::app

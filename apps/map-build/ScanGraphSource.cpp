// OctoMap scan graphs (.graph) as map-build input: each node a frame whose end points are made
// on the worker threads exactly as graph2tree makes them (io::toWorldFrameAsGraph2tree).
#include "Input.h"

#include <rangemap/observation/io/ScanGraphReader.h>

#include <stdexcept>

namespace rangemap::app {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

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
  std::string kind() const override { return "graph"; }
  std::optional<std::size_t> sizeHint() const override { return reader_.size(); }
  nlohmann::json describe() override {
    std::size_t points = 0;
    while (auto node = reader_.next()) points += node->points.size();
    return {{"input", config_.input},
            {"format", "OctoMap scan graph"},
            {"nodes", reader_.size()},
            {"edges", reader_.edges()},
            {"points", points}};
  }

 private:
  MapBuildConfig config_;
  io::ScanGraphReader reader_;
  std::size_t index_ = 0;
};

}  // namespace

bool looksLikeScanGraph(const std::string& path) {
  return endsWith(path, ".graph") || endsWith(path, ".graph.gz") || endsWith(path, ".graph.zst");
}

std::unique_ptr<FrameSource> openScanGraph(const MapBuildConfig& config) { return std::make_unique<ScanGraphSource>(config); }

}  // namespace rangemap::app

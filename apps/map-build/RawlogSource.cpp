#include "Input.h"

#include <rangemap/observation/io/RawlogReader.h>

#include <cstdio>
#include <set>

namespace rangemap::app {
namespace {

class RawlogSource : public FrameSource {
 public:
  explicit RawlogSource(const MapBuildConfig& c) : config_(c), reader_(c.input) {}

  std::optional<Frame> next() override {
    auto obs = reader_.next();
    if (!obs) {
      reportStop();
      return std::nullopt;
    }
    const std::size_t k = index_++;
    return Frame{k, timestampToUnixSeconds(obs->timestamp), std::move(obs)};
  }
  std::optional<io::Trajectory> ownPoses() const override { return std::nullopt; }
  std::string kind() const override { return "rawlog"; }
  std::map<std::string, std::size_t> skipped() const override {
    std::map<std::string, std::size_t> out;
    if (reader_.stopped()) out["not read: the rest of the rawlog from class " + reader_.stopped()->class_name] = 1;
    return out;
  }

  nlohmann::json describe() override {
    std::size_t count = 0, points = 0;
    std::set<std::pair<long, long>> sizes;
    double t0 = 0, t1 = 0;
    std::optional<io::Trajectory> poses;
    if (!config_.poses.empty()) poses = io::Trajectory::load(config_.poses);
    std::size_t covered = 0;
    while (auto obs = reader_.next()) {
      const double t = timestampToUnixSeconds(obs->timestamp);
      if (count == 0) t0 = t;
      t1 = t;
      ++count;
      points += obs->points3D_x.size();
      if (obs->hasRangeImage) sizes.insert({long(obs->rangeImage.cols()), long(obs->rangeImage.rows())});
      if (poses && poses->at(t, config_.max_gap)) ++covered;
    }
    nlohmann::json j = {{"input", config_.input},
                        {"format", "MRPT rawlog"},
                        {"observations", {{"CObservation3DRangeScan", count}}},
                        {"points3D", points},
                        {"range_image_sizes", nlohmann::json::array()},
                        {"images_directory", reader_.imagesDirectory()}};
    for (const auto& [w, h] : sizes) j["range_image_sizes"].push_back(std::to_string(w) + "x" + std::to_string(h));
    for (const auto& [cls, n] : reader_.skipped()) j["observations"][cls] = n;
    if (count > 0) j["time_span_s"] = {t0, t1};
    if (!reader_.comment().empty()) j["comment"] = reader_.comment();
    j["complete"] = !reader_.stopped().has_value();
    if (reader_.stopped()) j["stopped"] = reader_.stopped()->message;
    if (poses) j["pose_coverage"] = {{"pose_samples", poses->size()}, {"frames_with_pose", covered}};
    return j;
  }

 private:
  void reportStop() {
    if (reported_ || !reader_.stopped()) return;
    reported_ = true;
    if (!config_.quiet) std::fprintf(stderr, "map-build: warning: %s\n", reader_.stopped()->message.c_str());
  }

  MapBuildConfig config_;
  io::RawlogReader reader_;
  std::size_t index_ = 0;
  bool reported_ = false;
};

}  // namespace

std::unique_ptr<FrameSource> openRawlog(const MapBuildConfig& config) { return std::make_unique<RawlogSource>(config); }

}  // namespace rangemap::app

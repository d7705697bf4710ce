#include "Input.h"

#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/SimplemapReader.h>

#include <algorithm>
#include <cstdio>
#include <set>

namespace rangemap::app {
namespace {

constexpr const char* kUnprojectable = "not projected: rotating scans of several rings without organised points";

/// What becomes of 2D scans' rays without a return (--free-no-return): free space out to MRPT's
/// grid limit, which map-build takes from --max-range (the scan's maxRange without one).
NoReturnRays noReturnRaysOf(const MapBuildConfig& config) {
  return NoReturnRays{config.free_no_return, config.max_range > 0 ? static_cast<float>(config.max_range) : 0.0f};
}

/// What maps take of an observation: 2D, Velodyne and rotating scans as the 3D scan of their
/// points; nullptr for a rotating scan that cannot be projected.
std::shared_ptr<const Observation3DRangeScan> asRangeScan3D(io::RawlogObservation obs, const NoReturnRays& no_return) {
  if (auto* rotating = std::get_if<std::shared_ptr<ObservationRotatingScan>>(&obs)) {
    if (!(*rotating)->canProject()) return nullptr;
    return std::make_shared<const Observation3DRangeScan>((*rotating)->toRangeScan3D());
  }
  if (auto* scan2d = std::get_if<std::shared_ptr<Observation2DRangeScan>>(&obs)) {
    return std::make_shared<const Observation3DRangeScan>((*scan2d)->toRangeScan3D(no_return));
  }
  if (auto* velodyne = std::get_if<std::shared_ptr<ObservationVelodyneScan>>(&obs)) {
    return std::make_shared<const Observation3DRangeScan>((*velodyne)->toRangeScan3D());
  }
  return std::get<std::shared_ptr<Observation3DRangeScan>>(std::move(obs));
}

/// The counts --info reports, by observation class.
struct ObservationCounts {
  std::size_t scans_3d = 0, scans_2d = 0, velodyne = 0, rotating = 0, points = 0, with_odometry = 0;
  std::set<std::pair<long, long>> sizes;
  double t0 = 0, t1 = 0;

  void add(const io::RawlogObservation& obs, bool has_odometry) {
    const Observation3DRangeScan* o3 = nullptr;
    TTimeStamp stamp = 0;
    if (auto* s2 = std::get_if<std::shared_ptr<Observation2DRangeScan>>(&obs)) {
      ++scans_2d;
      stamp = (*s2)->timestamp;
      points += (*s2)->getScanSize();
    } else if (auto* rs = std::get_if<std::shared_ptr<ObservationRotatingScan>>(&obs)) {
      ++rotating;
      stamp = (*rs)->timestamp;
      points += static_cast<std::size_t>((*rs)->rangeImage.size());
    } else if (auto* v = std::get_if<std::shared_ptr<ObservationVelodyneScan>>(&obs)) {
      ++velodyne;
      stamp = (*v)->timestamp;
      points += (*v)->point_cloud.size() > 0 || (*v)->calibration.empty() ? (*v)->point_cloud.size() : (*v)->generatePointCloud().size();
    } else {
      o3 = std::get<std::shared_ptr<Observation3DRangeScan>>(obs).get();
      ++scans_3d;
      stamp = o3->timestamp;
      points += o3->points3D_x.size();
      if (o3->hasRangeImage) sizes.insert({long(o3->rangeImage.cols()), long(o3->rangeImage.rows())});
    }
    const double t = timestampToUnixSeconds(stamp);
    if (scans_2d + scans_3d + velodyne + rotating == 1) t0 = t;
    t1 = t;
    with_odometry += has_odometry;
  }
  nlohmann::json json() const {
    nlohmann::json j = {{"observations",
                         {{"CObservation3DRangeScan", scans_3d}, {"CObservation2DRangeScan", scans_2d}, {"CObservationVelodyneScan", velodyne},
                          {"CObservationRotatingScan", rotating}}},
                        {"points3D", points},
                        {"range_image_sizes", nlohmann::json::array()}};
    for (const auto& [w, h] : sizes) j["range_image_sizes"].push_back(std::to_string(w) + "x" + std::to_string(h));
    if (scans_2d + scans_3d + velodyne + rotating > 0) j["time_span_s"] = {t0, t1};
    return j;
  }
};

/// What --info says of how far a reader got: the classes stepped over, whether it read to the end.
void addReadState(const std::map<std::string, std::size_t>& skipped, const std::optional<io::RawlogStop>& stopped, nlohmann::json& j) {
  for (const auto& [cls, n] : skipped) j["observations"][cls] = n;
  j["complete"] = !stopped.has_value();
  if (stopped) j["stopped"] = stopped->message;
}

/// What a reader left out, by reason: the rest of the file after a class it cannot step over,
/// and the rotating scans that cannot be projected.
std::map<std::string, std::size_t> skippedFrames(const char* file_kind, const std::optional<io::RawlogStop>& stopped,
                                                 std::size_t unprojectable) {
  std::map<std::string, std::size_t> out;
  if (stopped) out[std::string("not read: the rest of the ") + file_kind + " from class " + stopped->class_name] = 1;
  if (unprojectable > 0) out[kUnprojectable] = unprojectable;
  return out;
}

/// Warns once on standard error where a reader had to stop.
class StopWarning {
 public:
  void warnOnce(const std::optional<io::RawlogStop>& stopped, bool quiet) {
    if (warned_ || !stopped) return;
    warned_ = true;
    if (!quiet) std::fprintf(stderr, "map-build: warning: %s\n", stopped->message.c_str());
  }

 private:
  bool warned_ = false;
};

class RawlogSource : public FrameSource {
 public:
  explicit RawlogSource(const MapBuildConfig& c) : config_(c), reader_(c.input) {}

  std::optional<Frame> next() override {
    while (std::optional<io::RawlogEntry> e = reader_.nextEntry()) {
      std::shared_ptr<const Observation3DRangeScan> obs = asRangeScan3D(std::move(e->observation), noReturnRaysOf(config_));
      if (!obs) {
        ++unprojectable_;
        continue;
      }
      const double t = timestampToUnixSeconds(obs->timestamp);
      return Frame{index_++, t, std::move(obs), {}, e->odometry};
    }
    reportStop();
    return std::nullopt;
  }
  std::optional<io::Trajectory> ownPoses() const override { return std::nullopt; }
  std::string kind() const override { return "rawlog"; }
  std::map<std::string, std::size_t> skipped() const override { return skippedFrames("rawlog", reader_.stopped(), unprojectable_); }
  std::map<std::string, std::size_t> otherRecords() const override { return reader_.skipped(); }

  nlohmann::json describe() override {
    std::optional<io::Trajectory> poses;
    if (!config_.poses.empty() && config_.poses != "odometry") poses = io::Trajectory::load(config_.poses);
    ObservationCounts counts;
    std::size_t covered = 0;
    while (auto e = reader_.nextEntry()) {
      counts.add(e->observation, e->odometry.has_value());
      if (poses && poses->at(counts.t1, config_.max_gap)) ++covered;
    }
    nlohmann::json j = {{"input", config_.input}, {"format", "MRPT rawlog"}, {"images_directory", reader_.imagesDirectory()}};
    j.update(counts.json());
    addReadState(reader_.skipped(), reader_.stopped(), j);
    j["observations_with_odometry"] = counts.with_odometry;
    if (!reader_.comment().empty()) j["comment"] = reader_.comment();
    if (poses) j["pose_coverage"] = {{"pose_samples", poses->size()}, {"frames_with_pose", covered}};
    return j;
  }

 private:
  void reportStop() { stop_warning_.warnOnce(reader_.stopped(), config_.quiet); }

  MapBuildConfig config_;
  io::RawlogReader reader_;
  std::size_t index_ = 0;
  std::size_t unprojectable_ = 0;
  StopWarning stop_warning_;
};

/// A simplemap: one frame per observation of each keyframe, posed by the keyframe.
class SimplemapSource : public FrameSource {
 public:
  explicit SimplemapSource(const MapBuildConfig& c) : config_(c), reader_(c.input) {}

  std::optional<Frame> next() override {
    while (pending_.empty()) {
      std::optional<io::SimplemapKeyframe> kf = reader_.next();
      if (!kf) {
        reportStop();
        return std::nullopt;
      }
      pose_ = kf->robotPose;
      for (auto& obs : kf->observations) {
        if (auto scan = asRangeScan3D(std::move(obs), noReturnRaysOf(config_))) {
          pending_.push_back(std::move(scan));
        } else {
          ++unprojectable_;
        }
      }
      std::reverse(pending_.begin(), pending_.end());
    }
    std::shared_ptr<const Observation3DRangeScan> obs = std::move(pending_.back());
    pending_.pop_back();
    const double t = timestampToUnixSeconds(obs->timestamp);
    return Frame{index_++, t, std::move(obs), {}, pose_};
  }
  bool framesCarryPoses() const override { return true; }
  std::optional<io::Trajectory> ownPoses() const override { return std::nullopt; }
  std::string kind() const override { return "simplemap"; }
  std::optional<std::size_t> sizeHint() const override { return std::nullopt; }
  std::map<std::string, std::size_t> skipped() const override { return skippedFrames("simplemap", reader_.stopped(), unprojectable_); }
  std::map<std::string, std::size_t> otherRecords() const override { return reader_.skipped(); }
  nlohmann::json describe() override {
    ObservationCounts counts;
    while (auto kf = reader_.next()) {
      for (const auto& obs : kf->observations) counts.add(obs, true);
    }
    nlohmann::json j = {{"input", config_.input}, {"format", "MRPT simplemap"}, {"keyframes", reader_.size()}};
    j.update(counts.json());
    addReadState(reader_.skipped(), reader_.stopped(), j);
    return j;
  }

 private:
  void reportStop() { stop_warning_.warnOnce(reader_.stopped(), config_.quiet); }

  MapBuildConfig config_;
  io::SimplemapReader reader_;
  std::vector<std::shared_ptr<const Observation3DRangeScan>> pending_;
  Pose3D pose_;
  std::size_t index_ = 0;
  std::size_t unprojectable_ = 0;
  StopWarning stop_warning_;
};

}  // namespace

std::unique_ptr<FrameSource> openRawlog(const MapBuildConfig& config) {
  if (config.format == "simplemap" || (config.format == "auto" && io::isSimplemapFile(config.input))) {
    return std::make_unique<SimplemapSource>(config);
  }
  return std::make_unique<RawlogSource>(config);
}

}  // namespace rangemap::app

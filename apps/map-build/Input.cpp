#include "Input.h"

#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/KittiSequence.h>
#include <rangemap/observation/io/TumRgbdFolder.h>

#include <filesystem>

namespace rangemap::app {
namespace fs = std::filesystem;

namespace {

nlohmann::json poseCoverage(const std::optional<io::Trajectory>& poses, const std::vector<double>& times, double max_gap) {
  if (!poses) return {{"poses", "none"}};
  std::size_t covered = 0;
  for (double t : times) covered += poses->at(t, max_gap).has_value();
  return {{"pose_samples", poses->size()},
          {"pose_time_span_s", poses->endTime() - poses->startTime()},
          {"frames_with_pose", covered}};
}

class TumSource : public FrameSource {
 public:
  TumSource(const MapBuildConfig& c) : config_(c), folder_(c.input, options(c)) {}

  std::optional<Frame> next() override {
    if (i_ >= folder_.size()) return std::nullopt;
    const std::size_t k = i_++;
    Frame frame{k, folder_.timestamp(k), nullptr, [this, k] { return std::shared_ptr<const Observation3DRangeScan>(folder_.load(k)); }};
    frame.place = (std::filesystem::path(folder_.folder()) / folder_.depthFile(k)).string();
    return frame;
  }
  std::optional<io::Trajectory> ownPoses() const override { return folder_.groundTruth(); }
  std::string kind() const override { return "tum"; }
  std::optional<std::size_t> sizeHint() const override { return folder_.size(); }
  nlohmann::json describe() override {
    std::vector<double> times;
    for (std::size_t k = 0; k < folder_.size(); ++k) times.push_back(folder_.timestamp(k));
    nlohmann::json j = {{"input", folder_.folder()},
                        {"format", "TUM RGB-D folder"},
                        {"observations", {{"Observation3DRangeScan", folder_.size()}}},
                        {"camera", {{"fx", folder_.camera().fx}, {"fy", folder_.camera().fy}, {"cx", folder_.camera().cx}, {"cy", folder_.camera().cy}}}};
    if (!times.empty()) {
      const auto first = folder_.load(0);
      j["image_size"] = {first->rangeImage.cols(), first->rangeImage.rows()};
      j["colour"] = first->hasIntensityImage;
      j["time_span_s"] = {times.front(), times.back()};
    }
    j["pose_coverage"] = poseCoverage(ownPoses(), times, config_.max_gap);
    return j;
  }

 private:
  static io::TumRgbdOptions options(const MapBuildConfig& c) {
    io::TumRgbdOptions o;
    o.depth_factor = c.depth_factor;
    o.colour = c.colour || c.info;  // colour frames cost a PNG decode each: only when asked for
    if (c.intrinsics.size() == 4) {
      TCamera cam;
      cam.fx = c.intrinsics[0], cam.fy = c.intrinsics[1], cam.cx = c.intrinsics[2], cam.cy = c.intrinsics[3];
      o.camera = cam;
    }
    return o;
  }
  MapBuildConfig config_;
  io::TumRgbdFolder folder_;
  std::size_t i_ = 0;
};

class KittiSource : public FrameSource {
 public:
  explicit KittiSource(const MapBuildConfig& c) : config_(c), seq_(c.input) {}

  std::optional<Frame> next() override {
    if (i_ >= seq_.size()) return std::nullopt;
    const std::size_t k = i_++;
    return Frame{k, seq_.timestamp(k), nullptr, [this, k] { return std::shared_ptr<const Observation3DRangeScan>(seq_.load(k)); }};
  }
  std::optional<io::Trajectory> ownPoses() const override {
    const std::string file = seq_.defaultPosesFile();
    if (!fs::exists(file)) return std::nullopt;
    return seq_.lidarPoses(file);
  }
  io::Trajectory loadPoses(const std::string& path) const override {
    // A KITTI-format file holds cam0 poses; a TUM-format one is taken as LiDAR poses as is.
    const io::Trajectory probe = io::Trajectory::load(path, io::TrajectoryFormat::detect, &seq_.times());
    return probe.format() == io::TrajectoryFormat::kitti ? seq_.lidarPoses(path) : probe;
  }
  std::string kind() const override { return "kitti"; }
  std::optional<std::size_t> sizeHint() const override { return seq_.size(); }
  nlohmann::json describe() override {
    std::vector<double> times;
    for (std::size_t k = 0; k < seq_.size(); ++k) times.push_back(seq_.timestamp(k));
    nlohmann::json j = {{"input", config_.input},
                        {"format", "KITTI odometry sequence"},
                        {"observations", {{"Observation3DRangeScan", seq_.size()}}},
                        {"frames", {seq_.frameIndex(0), seq_.frameIndex(seq_.size() - 1)}},
                        {"time_span_s", {times.front(), times.back()}},
                        {"points_in_first_scan", seq_.load(0)->points3D_x.size()}};
    j["pose_coverage"] = poseCoverage(ownPoses(), times, config_.max_gap);
    return j;
  }

 private:
  MapBuildConfig config_;
  io::KittiSequence seq_;
  std::size_t i_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> openRawlog(const MapBuildConfig& config);      // RawlogSource.cpp
std::unique_ptr<FrameSource> openScanGraph(const MapBuildConfig& config);   // ScanGraphSource.cpp
std::unique_ptr<FrameSource> openScanLog(const MapBuildConfig& config);     // ScanGraphSource.cpp
bool looksLikeScanGraph(const std::string& path);                            // ScanGraphSource.cpp
bool looksLikeScanLog(const std::string& path);                              // ScanGraphSource.cpp
std::unique_ptr<FrameSource> openCloudFolder(const MapBuildConfig& config);  // CloudFolderSource.cpp
bool looksLikeCloudFolder(const std::string& path);                          // CloudFolderSource.cpp

std::unique_ptr<FrameSource> openInput(const MapBuildConfig& config) {
  std::error_code ec;
  if (!fs::exists(config.input, ec)) throw FileError(config.input, "no such file or folder");
  std::string format = config.format;
  if (format == "auto") {
    if (io::TumRgbdFolder::looksLike(config.input)) {
      format = "tum";
    } else if (io::KittiSequence::looksLike(config.input)) {
      format = "kitti";
    } else if (looksLikeCloudFolder(config.input)) {
      format = "clouds";
    } else if (fs::is_regular_file(config.input, ec)) {
      // A rawlog or a simplemap: told apart by content, as a scan log is.
      format = looksLikeScanGraph(config.input) ? "graph" : looksLikeScanLog(config.input) ? "scanlog" : "rawlog";

    } else {
      throw FileError(config.input, "not a rawlog, a scan graph or log, a TUM RGB-D folder (depth.txt), a KITTI sequence (velodyne/, times.txt) or a folder of .pcd/.ply clouds");
    }
  }
  if (format == "tum") return std::make_unique<TumSource>(config);
  if (format == "kitti") return std::make_unique<KittiSource>(config);
  if (format == "graph") return openScanGraph(config);
  if (format == "scanlog") return openScanLog(config);
  if (format == "clouds") return openCloudFolder(config);
  return openRawlog(config);  // "rawlog", "simplemap" or a file detected as either
}

}  // namespace rangemap::app

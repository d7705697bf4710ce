#include <rangemap/observation/io/TumRgbdFolder.h>

#include <rangemap/files/FileError.h>

#include <rangemap/files/ImageFiles.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cctype>
#include <sstream>
#include <stdexcept>

namespace rangemap::io {
namespace fs = std::filesystem;

namespace {

TCamera pinhole(double fx, double fy, double cx, double cy) {
  TCamera cam;
  cam.fx = fx, cam.fy = fy, cam.cx = cx, cam.cy = cy;
  return cam;
}

}  // namespace

bool TumRgbdFolder::looksLike(const std::string& folder) {
  std::error_code ec;
  return fs::is_regular_file(fs::path(folder) / "depth.txt", ec);
}

std::optional<TCamera> TumRgbdFolder::publishedCamera(const std::string& name) {
  std::string lower(name);
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  // "freiburgN" or "frN", N in 1..3, not followed by another digit.
  char which = 0;
  for (const std::string prefix : {"freiburg", "fr"}) {
    for (std::size_t at = lower.find(prefix); at != std::string::npos && !which; at = lower.find(prefix, at + 1)) {
      const std::size_t d = at + prefix.size();
      if (d < lower.size() && lower[d] >= '1' && lower[d] <= '3' && (d + 1 == lower.size() || !std::isdigit(static_cast<unsigned char>(lower[d + 1])))) {
        which = lower[d];
      }
    }
    if (which) break;
  }
  switch (which) {
    case '1': return pinhole(517.3, 516.5, 318.6, 255.3);
    case '2': return pinhole(520.9, 521.0, 325.1, 249.7);
    case '3': return pinhole(535.4, 539.2, 320.1, 247.6);
    default: return std::nullopt;
  }
}

std::vector<TumRgbdFolder::Entry> TumRgbdFolder::readIndex(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  std::vector<Entry> out;
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string stamp, file;
    if (!(ss >> stamp >> file)) throw FileError(path, "expected 'timestamp filename'", {}, n);
    double t = 0;
    const auto [p, ec] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), t);
    if (ec != std::errc() || p != stamp.data() + stamp.size() || !std::isfinite(t)) {
      throw FileError(path, "bad timestamp '" + stamp + "'", {}, n);
    }
    if (!out.empty() && t <= out.back().time) throw FileError(path, "timestamps must increase", {}, n);
    out.push_back({t, file});
  }
  return out;
}

TumRgbdFolder::TumRgbdFolder(const std::string& folder, const TumRgbdOptions& options)
    : folder_(folder), options_(options) {
  if (!(std::isfinite(options_.depth_factor) && options_.depth_factor > 0)) {
    throw std::invalid_argument("TumRgbdOptions: depth_factor must be a finite number > 0");
  }
  const fs::path dir(folder);
  depth_ = readIndex((dir / "depth.txt").string());
  if (options_.colour && fs::exists(dir / "rgb.txt")) rgb_ = readIndex((dir / "rgb.txt").string());
  const std::string name = fs::weakly_canonical(dir).filename().string();
  if (options_.camera) {
    camera_ = *options_.camera;
  } else if (auto published = publishedCamera(name)) {
    camera_ = *published;
  } else {
    throw FileError(folder, "cannot tell the camera: the folder name '" + name +
                                "' names no freiburg1/2/3 sequence; give the intrinsics (--intrinsics fx fy cx cy)");
  }
  if (!camera_.isValid()) throw FileError(folder, "the depth camera intrinsics are not valid (fx, fy must be non-zero and finite)");
}

std::shared_ptr<Observation3DRangeScan> TumRgbdFolder::load(std::size_t i) const {
  const Entry& e = depth_.at(i);
  const std::string path = (fs::path(folder_) / e.file).string();
  // The 16-bit depth image only lives until it is scaled into the range image: one per thread,
  // decoded into frame after frame (ImageFiles.h says why).
  thread_local cv::Mat raw;
  readImageFile(path, ImageMode::unchanged, raw);
  if (raw.type() != CV_16UC1) throw FileError(path, "expected a 16-bit single-channel depth image");
  auto obs = std::make_shared<Observation3DRangeScan>();
  obs->timestamp = timestampFromUnixSeconds(e.time);
  obs->sensorLabel = "TUM_RGBD";
  obs->cameraParams = camera_;
  obs->cameraParams.ncols = static_cast<std::uint32_t>(raw.cols);
  obs->cameraParams.nrows = static_cast<std::uint32_t>(raw.rows);
  obs->cameraParamsIntensity = obs->cameraParams;
  obs->range_is_depth = true;
  obs->sensorPose = opticalFrameInSensorFrame().inverse();
  obs->maxRange = 10.0f;
  obs->hasRangeImage = true;
  obs->rangeImage_setSize(raw.rows, raw.cols);
  const float scale = static_cast<float>(1.0 / options_.depth_factor);
  // The PNG's own unit, so that a rawlog written from this observation keeps every depth value.
  obs->rangeUnits = scale;
  for (int r = 0; r < raw.rows; ++r) {
    const std::uint16_t* src = raw.ptr<std::uint16_t>(r);
    float* dst = obs->rangeImage.row(r).data();
    for (int c = 0; c < raw.cols; ++c) dst[c] = static_cast<float>(src[c]) * scale;
  }
  if (!rgb_.empty()) {
    const auto it = std::min_element(rgb_.begin(), rgb_.end(), [&](const Entry& a, const Entry& b) {
      return std::abs(a.time - e.time) < std::abs(b.time - e.time);
    });
    if (std::abs(it->time - e.time) <= options_.max_colour_dt) {
      const std::string rgb_path = (fs::path(folder_) / it->file).string();
      obs->intensityImage = readImageFile(rgb_path, ImageMode::colour);
      obs->hasIntensityImage = true;
    }
  }
  return obs;
}

std::optional<Trajectory> TumRgbdFolder::groundTruth() const {
  const fs::path gt = fs::path(folder_) / "groundtruth.txt";
  if (!fs::exists(gt)) return std::nullopt;
  return Trajectory::load(gt.string(), TrajectoryFormat::tum);
}

}  // namespace rangemap::io

// A folder of point-cloud files (.pcd, .ply) as map-build input: each file one scan in the
// sensor frame, posed by its PCD VIEWPOINT (PCL's sensor origin and orientation) unless --poses
// is given, in the order of the files' names.
#include "Input.h"

#include <rangemap/core/Timestamp.h>
#include <rangemap/files/FileError.h>
#include <rangemap/maps/io/PcdFile.h>
#include <rangemap/maps/io/PlyFile.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>

namespace rangemap::app {
namespace fs = std::filesystem;
namespace {

std::string lowerExtension(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

bool isCloudFile(const fs::directory_entry& e) {
  std::error_code ec;
  if (!e.is_regular_file(ec)) return false;
  const std::string ext = lowerExtension(e.path());
  return ext == ".pcd" || ext == ".ply";
}

/// The file name's stem as a number of seconds ("1305031102.175304.pcd"), if it is one.
std::optional<double> stemTime(const fs::path& p) {
  const std::string stem = p.stem().string();
  double t = 0;
  const auto [end, ec] = std::from_chars(stem.data(), stem.data() + stem.size(), t);
  if (ec != std::errc() || end != stem.data() + stem.size() || !std::isfinite(t)) return std::nullopt;
  return t;
}

/// Names compared with their digit runs as numbers ("scan_2" before "scan_10"), as a file
/// manager sorts them.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      const std::string_view da = std::string_view(a).substr(i, ie - i), db = std::string_view(b).substr(j, je - j);
      const std::size_t za = da.find_first_not_of('0'), zb = db.find_first_not_of('0');
      const std::string_view na = za == std::string_view::npos ? "" : da.substr(za),
                             nb = zb == std::string_view::npos ? "" : db.substr(zb);
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie, j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j || (a.size() - i == b.size() - j && a < b);
}

struct CloudFile {
  fs::path path;
  double time;
};

/// The folder's cloud files in order: by the time their names give when every name is a number,
/// else by name (naturally), timed by their index.
std::vector<CloudFile> cloudFiles(const std::string& folder) {
  std::vector<CloudFile> files;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    if (isCloudFile(e)) files.push_back({e.path(), 0});
  }
  if (ec) throw FileError(folder, "cannot list the folder: " + ec.message());
  if (files.empty()) throw FileError(folder, "no .pcd or .ply files in the folder");
  const bool timed =
      std::all_of(files.begin(), files.end(), [](const CloudFile& f) { return stemTime(f.path).has_value(); });
  if (timed) {
    for (CloudFile& f : files) f.time = *stemTime(f.path);
    std::sort(files.begin(), files.end(), [](const CloudFile& a, const CloudFile& b) {
      return a.time < b.time || (a.time == b.time && a.path.filename() < b.path.filename());
    });
  } else {
    std::sort(files.begin(), files.end(), [](const CloudFile& a, const CloudFile& b) {
      return naturalLess(a.path.filename().string(), b.path.filename().string());
    });
    for (std::size_t k = 0; k < files.size(); ++k) files[k].time = double(k);
  }
  return files;
}

bool isPcd(const CloudFile& f) { return lowerExtension(f.path) == ".pcd"; }

/// The sensor pose a file's header gives: a PCD's VIEWPOINT, the identity for a PLY.
Pose3D viewpointOf(const CloudFile& f) { return isPcd(f) ? io::readPcdViewpoint(f.path.string()) : Pose3D(); }

/// One file's points as a scan in the sensor frame.
std::shared_ptr<const Observation3DRangeScan> loadCloud(const CloudFile& f) {
  const MapCloud cloud = isPcd(f) ? io::readPcd(f.path.string()) : io::readPly(f.path.string());
  const std::size_t n = cloud.points.size();
  // A cloud states no range limit.
  auto obs = std::make_shared<Observation3DRangeScan>(Observation3DRangeScan::ofSensorPoints(
      n, Pose3D(), timestampFromUnixSeconds(f.time), "POINT_CLOUD", std::numeric_limits<float>::max()));
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = cloud.worldPointInDouble(i);
    obs->points3D_x[i] = float(p.x()), obs->points3D_y[i] = float(p.y()), obs->points3D_z[i] = float(p.z());
  }
  if (cloud.colours.size() == n && n > 0) obs->points3D_rgb = cloud.colours;
  return obs;
}

class CloudFolderSource : public FrameSource {
 public:
  explicit CloudFolderSource(const MapBuildConfig& c) : config_(c), files_(cloudFiles(c.input)) {}

  std::optional<Frame> next() override {
    if (i_ >= files_.size()) return std::nullopt;
    const std::size_t k = i_++;
    // The header now, for the pose; the points on a worker thread (an ASCII file's parsing is slow).
    Frame frame{k, files_[k].time, nullptr, [f = files_[k]] { return loadCloud(f); }, viewpointOf(files_[k])};
    frame.place = files_[k].path.string();
    return frame;
  }
  // The files' viewpoints, unless --poses is given (then by time; a KITTI-format file line by line).
  bool framesCarryPoses() const override { return true; }
  std::optional<io::Trajectory> ownPoses() const override { return std::nullopt; }
  io::Trajectory loadPoses(const std::string& path) const override {
    std::vector<double> times;
    for (const CloudFile& f : files_) times.push_back(f.time);
    return io::Trajectory::load(path, io::TrajectoryFormat::detect, &times);
  }
  std::string kind() const override { return "clouds"; }
  std::optional<std::size_t> sizeHint() const override { return files_.size(); }
  nlohmann::json describe() override {
    std::size_t points = 0, with_viewpoint = 0;
    for (const CloudFile& f : files_) {
      const Pose3D viewpoint = viewpointOf(f);
      points += loadCloud(f)->points3D_x.size();
      with_viewpoint += !(viewpoint.translation().isZero() && viewpoint.rotation().isIdentity());
    }
    return {{"input", config_.input},
            {"format", "folder of point clouds"},
            {"observations", {{"Observation3DRangeScan", files_.size()}}},
            {"files", {files_.front().path.filename().string(), files_.back().path.filename().string()}},
            {"time_span_s", {files_.front().time, files_.back().time}},
            {"points", points},
            {"files_with_viewpoint", with_viewpoint}};
  }

 private:
  MapBuildConfig config_;
  std::vector<CloudFile> files_;
  std::size_t i_ = 0;
};

}  // namespace

bool looksLikeCloudFolder(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return false;
  for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
    if (isCloudFile(e)) return true;
  }
  return false;
}

std::unique_ptr<FrameSource> openCloudFolder(const MapBuildConfig& config) {
  return std::make_unique<CloudFolderSource>(config);
}

}  // namespace rangemap::app

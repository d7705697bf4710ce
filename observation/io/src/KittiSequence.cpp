#include <rangemap/observation/io/KittiSequence.h>

#include "TextLines.h"

#include <rangemap/files/CompressedInputFile.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace rangemap::io {
namespace fs = std::filesystem;

namespace {

// A Velodyne HDL-64E scan has about 120 000 points; anything over 10 million is not a scan.
constexpr std::uintmax_t kMaxScanBytes = 16ull * 10'000'000;

Pose3D readVeloToCam0(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open");
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.rfind("Tr:", 0) != 0) continue;
    std::istringstream ss(line.substr(3));
    double m[12];
    for (double& v : m) {
      if (!(ss >> v)) throw FileError(path, "Tr needs 12 numbers", {}, n);
    }
    Eigen::Matrix3d R;
    R << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
    return Pose3D::FromQuaternion(Eigen::Vector3d(m[3], m[7], m[11]), Eigen::Quaterniond(R));
  }
  throw FileError(path, "no 'Tr:' line (the Velodyne-to-cam0 calibration)");
}

}  // namespace

bool KittiSequence::looksLike(const std::string& folder) {
  std::error_code ec;
  return fs::is_directory(fs::path(folder) / "velodyne", ec) && fs::is_regular_file(fs::path(folder) / "times.txt", ec);
}

KittiSequence::KittiSequence(const std::string& folder) : folder_(folder) {
  const fs::path dir(folder);
  detail::NumberLines lines((dir / "times.txt").string());
  std::vector<double> v;
  while (lines.next(v)) {
    if (v.size() != 1 || !std::isfinite(v[0])) lines.fail("expected one timestamp a line");
    times_.push_back(v[0]);
  }
  velo_to_cam0_ = readVeloToCam0((dir / "calib.txt").string());
  for (const auto& e : fs::directory_iterator(dir / "velodyne")) {
    if (e.path().extension() != ".bin") continue;
    const std::string stem = e.path().stem().string();
    if (stem.empty() || !std::all_of(stem.begin(), stem.end(), ::isdigit)) continue;
    frames_.push_back({std::stoul(stem), e.path().string()});
  }
  std::sort(frames_.begin(), frames_.end(), [](const Frame& a, const Frame& b) { return a.index < b.index; });
  if (frames_.empty()) throw FileError((dir / "velodyne").string(), "no NNNNNN.bin scans");
  for (const Frame& f : frames_) {
    if (f.index >= times_.size()) {
      throw FileError(f.file, "frame " + std::to_string(f.index) + " has no timestamp in times.txt (" +
                                  std::to_string(times_.size()) + " lines)");
    }
  }
}

double KittiSequence::timestamp(std::size_t i) const { return times_.at(frames_.at(i).index); }

std::shared_ptr<Observation3DRangeScan> KittiSequence::load(std::size_t i) const {
  const Frame& f = frames_.at(i);
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(f.file, ec);
  if (ec) throw FileError(f.file, "cannot read: " + ec.message());
  if (bytes % 16 != 0) throw FileError(f.file, "size " + std::to_string(bytes) + " is not a multiple of 16 (x y z reflectance)");
  if (bytes > kMaxScanBytes) throw FileError(f.file, "implausibly large scan (" + std::to_string(bytes) + " bytes)");
  CompressedInputFile in(f.file);
  std::vector<float> raw;
  in.readArray(raw, bytes / 4, "x y z reflectance");
  const std::size_t n = raw.size() / 4;
  auto obs = std::make_shared<Observation3DRangeScan>(
      Observation3DRangeScan::ofSensorPoints(n, Pose3D(), timestampFromUnixSeconds(timestamp(i)), "KITTI_VELODYNE", 120.0f));
  obs->points3D_intensity.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    obs->points3D_x[k] = raw[4 * k];
    obs->points3D_y[k] = raw[4 * k + 1];
    obs->points3D_z[k] = raw[4 * k + 2];
    obs->points3D_intensity[k] = raw[4 * k + 3];
  }
  obs->stdError = 0.02f;
  return obs;
}

Trajectory KittiSequence::lidarPoses(const std::string& poses_file) const {
  const Trajectory cam0 = Trajectory::load(poses_file, TrajectoryFormat::kitti, &times_);
  const Pose3D tr_inv = velo_to_cam0_.inverse();
  std::vector<StampedPose> out;
  out.reserve(cam0.size());
  for (const StampedPose& p : cam0.poses()) out.push_back({p.time, tr_inv + p.pose + velo_to_cam0_});
  return Trajectory(std::move(out));
}

std::string KittiSequence::defaultPosesFile() const {
  const fs::path dir = fs::weakly_canonical(fs::path(folder_));
  return (dir.parent_path().parent_path() / "poses" / (dir.filename().string() + ".txt")).string();
}

}  // namespace rangemap::io

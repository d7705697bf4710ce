#include <rangemap/observation/io/Trajectory.h>

#include "TextLines.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rangemap::io {
namespace {

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

Pose3D tumPose(const std::vector<double>& v, detail::NumberLines& lines, std::vector<std::string>& warnings) {
  const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // file order qx qy qz qw
  const double n = q.norm();
  if (!(n > 1e-9)) lines.fail("zero quaternion");
  if (!std::isfinite(n)) lines.fail("quaternion too large to normalise");
  if (std::abs(n - 1.0) > 1e-3) {
    warnings.push_back(lines.path() + ":" + std::to_string(lines.line()) + ": quaternion norm " + std::to_string(n) +
                       " normalised");
  }
  try {
    return Pose3D::FromQuaternion(Eigen::Vector3d(v[1], v[2], v[3]), q);
  } catch (const std::invalid_argument& e) {
    lines.fail(e.what());
  }
}

Pose3D kittiPose(const double* m, detail::NumberLines& lines) {
  Eigen::Matrix3d R;
  R << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  // KITTI's ground truth is printed with 7 significant digits: re-orthonormalise so that the
  // small rounding does not fail Pose3D's rotation check, but reject anything that is not a
  // rotation to begin with.
  const double err = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3 || R.determinant() < 0) lines.fail("the 3x3 block is not a rotation (|R·Rᵀ − I| = " + std::to_string(err) + ")");
  try {
    return Pose3D::FromQuaternion(Eigen::Vector3d(m[3], m[7], m[11]), Eigen::Quaterniond(R));
  } catch (const std::invalid_argument& e) {
    lines.fail(e.what());
  }
}

}  // namespace

Trajectory::Trajectory(std::vector<StampedPose> poses) : poses_(std::move(poses)) {}

Trajectory Trajectory::load(const std::string& path, TrajectoryFormat format, const std::vector<double>* kitti_times) {
  detail::NumberLines lines(path);
  Trajectory out;
  std::vector<double> v;
  std::size_t index = 0;
  while (lines.next(v)) {
    if (format == TrajectoryFormat::detect) {
      if (v.size() == 8) format = TrajectoryFormat::tum;
      else if (v.size() == 12 || v.size() == 13) format = TrajectoryFormat::kitti;
      else lines.fail("expected 8 numbers (TUM) or 12 (KITTI) on a line, found " + std::to_string(v.size()));
    }
    if (!allFinite(v)) lines.fail("NaN or infinite value");
    StampedPose sp{0, Pose3D()};
    if (format == TrajectoryFormat::tum) {
      if (v.size() != 8) lines.fail("a TUM trajectory line has exactly 8 numbers, found " + std::to_string(v.size()));
      sp = {v[0], tumPose(v, lines, out.warnings_)};
    } else {
      if (v.size() != 12 && v.size() != 13) lines.fail("a KITTI pose line has 12 numbers, found " + std::to_string(v.size()));
      if (v.size() == 13 && !(v[0] >= 0 && v[0] < 1e9 && v[0] == std::floor(v[0]))) {
        lines.fail("the leading frame index is not a whole number >= 0");
      }
      const std::size_t frame = v.size() == 13 ? static_cast<std::size_t>(v[0]) : index;
      double t = static_cast<double>(frame);
      if (kitti_times) {
        if (frame >= kitti_times->size()) {
          lines.fail("pose of frame " + std::to_string(frame) + " but only " + std::to_string(kitti_times->size()) + " timestamps");
        }
        t = (*kitti_times)[frame];
      }
      sp = {t, kittiPose(v.data() + (v.size() - 12), lines)};
    }
    if (!out.poses_.empty() && !(sp.time > out.poses_.back().time)) {
      lines.fail("timestamp " + std::to_string(sp.time) + " does not increase");
    }
    out.poses_.push_back(sp);
    ++index;
  }
  if (out.poses_.empty()) throw FileError(path, "no poses in the file");
  out.format_ = format;
  return out;
}

Pose3D interpolatePose(const Pose3D& a, const Pose3D& b, double s) {
  const Eigen::Vector3d t = (1 - s) * a.translation() + s * b.translation();
  return Pose3D::FromQuaternion(t, a.quaternion().slerp(s, b.quaternion()));
}

std::optional<Pose3D> Trajectory::at(double t, double max_gap, PoseLookup* why) const {
  auto fail = [&](PoseLookup reason) -> std::optional<Pose3D> {
    if (why) *why = reason;
    return std::nullopt;
  };
  // A NaN would pass every comparison below and step before the first sample.
  if (!std::isfinite(t)) throw std::invalid_argument("Trajectory::at: the time must be finite");
  if (!(max_gap >= 0)) throw std::invalid_argument("Trajectory::at: max_gap must be a number >= 0");
  if (poses_.empty() || t < poses_.front().time) return fail(PoseLookup::before_start);
  if (t > poses_.back().time) return fail(PoseLookup::after_end);
  const auto hi = std::lower_bound(poses_.begin(), poses_.end(), t,
                                   [](const StampedPose& p, double time) { return p.time < time; });
  if (why) *why = PoseLookup::ok;
  if (hi->time == t) return hi->pose;
  const auto lo = hi - 1;
  if (hi->time - lo->time > max_gap) return fail(PoseLookup::gap_too_large);
  return interpolatePose(lo->pose, hi->pose, (t - lo->time) / (hi->time - lo->time));
}

Trajectory Trajectory::composedWith(const Pose3D& offset) const {
  Trajectory out = *this;
  for (auto& p : out.poses_) p.pose = p.pose + offset;
  return out;
}

}  // namespace rangemap::io

#pragma once

#include <rangemap/core/Pose3D.h>

#include <optional>
#include <string>
#include <vector>

namespace rangemap::io {

enum class TrajectoryFormat {
  detect,  ///< from the content: 8 numbers a line is TUM, 12 (or 13 with an index) KITTI
  tum,     ///< timestamp tx ty tz qx qy qz qw (seconds, metres, unit quaternion w last)
  kitti,   ///< a row-major 3×4 [R|t] per line, optionally after a frame index
};

struct StampedPose {
  double time;  ///< seconds
  Pose3D pose;
};

/// Why a pose could not be looked up.
enum class PoseLookup { ok, before_start, after_end, gap_too_large };

/// A trajectory: poses at increasing timestamps, looked up at any time in between by linear
/// interpolation of the translation and SLERP of the rotation.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<StampedPose> poses);

  /// Reads a TUM or KITTI trajectory file. '#' starts a comment; blank lines are skipped.
  /// KITTI lines carry no time: line i gets `kitti_times[i]` when given (e.g. times.txt), else
  /// its frame index (a leading index column, or i). A quaternion off unit length by more than
  /// 1e-3 is normalised and reported in warnings(); a zero, NaN or otherwise malformed line is a
  /// FileError naming the file and line, and so are timestamps that do not increase.
  static Trajectory load(const std::string& path, TrajectoryFormat format = TrajectoryFormat::detect,
                         const std::vector<double>* kitti_times = nullptr);

  /// The pose at time t, interpolated between the samples around it; nothing (with the reason
  /// in `why`) when t is outside the trajectory or the samples around it are more than
  /// `max_gap` seconds apart. A time equal to a sample's gives that sample. Throws
  /// std::invalid_argument for a time that is not finite or a max_gap that is not a number >= 0.
  std::optional<Pose3D> at(double t, double max_gap, PoseLookup* why = nullptr) const;

  const std::vector<StampedPose>& poses() const { return poses_; }
  std::size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  double startTime() const { return poses_.front().time; }
  double endTime() const { return poses_.back().time; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  TrajectoryFormat format() const { return format_; }

  /// Each pose composed on the right with `offset` (p ⊕ offset), e.g. a sensor-to-body change.
  Trajectory composedWith(const Pose3D& offset) const;

 private:
  std::vector<StampedPose> poses_;
  std::vector<std::string> warnings_;
  TrajectoryFormat format_ = TrajectoryFormat::tum;
};

/// Interpolates between two poses: translation linearly, rotation by SLERP; s in [0, 1].
Pose3D interpolatePose(const Pose3D& a, const Pose3D& b, double s);

}  // namespace rangemap::io

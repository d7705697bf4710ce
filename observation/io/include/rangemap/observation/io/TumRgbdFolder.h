#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/io/Trajectory.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rangemap::io {

struct TumRgbdOptions {
  /// Depth camera intrinsics; unset: TUM's published values for the freiburg1/2/3 camera named
  /// in the folder name (a folder without one is an error unless this is set).
  std::optional<TCamera> camera;
  double depth_factor = 5000.0;  ///< depth image units per metre (TUM: 5000)
  bool colour = true;            ///< attach the colour frame closest in time
  double max_colour_dt = 0.02;   ///< seconds; a colour frame farther away is not attached
};

/// A TUM RGB-D benchmark sequence folder: depth.txt, rgb.txt, groundtruth.txt and the PNGs.
/// Frames are the rows of depth.txt, in order; loading one reads its PNGs.
///
/// Frames: TUM's ground-truth poses are optical-frame camera poses (x right, y down, z
/// forward). Each observation's sensorPose is the inverse optical rotation, so with a TUM pose
/// as robotPose a point lands at T_world_cam · p_optical, TUM's own convention.
class TumRgbdFolder {
 public:
  /// Reads the index files; throws FileError naming the file and line on a malformed one, and
  /// std::invalid_argument for a depth_factor that is not a finite number > 0.
  explicit TumRgbdFolder(const std::string& folder, const TumRgbdOptions& options = {});

  /// True when the folder has a depth.txt (cheap; used to detect the input type).
  static bool looksLike(const std::string& folder);

  std::size_t size() const { return depth_.size(); }
  double timestamp(std::size_t i) const { return depth_.at(i).time; }
  const std::string& depthFile(std::size_t i) const { return depth_.at(i).file; }
  /// The depth frame i as an observation (range image in metres, colour if available).
  /// Throws FileError naming the image on a missing or unreadable file.
  std::shared_ptr<Observation3DRangeScan> load(std::size_t i) const;
  const TCamera& camera() const { return camera_; }
  /// groundtruth.txt as a trajectory, or nothing when the folder has none.
  std::optional<Trajectory> groundTruth() const;
  const std::string& folder() const { return folder_; }

  /// TUM's published colour-camera intrinsics (the depth images are registered to it) of
  /// freiburg1, 2 or 3, chosen from a name that contains "freiburgN"/"frN"; nothing otherwise.
  static std::optional<TCamera> publishedCamera(const std::string& name);

 private:
  struct Entry {
    double time;
    std::string file;
  };
  static std::vector<Entry> readIndex(const std::string& path);

  std::string folder_;
  TumRgbdOptions options_;
  TCamera camera_;
  std::vector<Entry> depth_, rgb_;
};

}  // namespace rangemap::io

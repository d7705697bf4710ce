#pragma once

#include "Config.h"

#include <rangemap/integration/ScanBuilder.h>
#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/io/Trajectory.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace rangemap::app {

/// One frame of the input: its position in the input, its time and the observation, or a
/// function that loads it (so that image decoding can run on worker threads).
struct Frame {
  std::size_t index;
  double time;  ///< seconds (Unix time for TUM and rawlogs, sequence time for KITTI)
  std::shared_ptr<const Observation3DRangeScan> observation;
  std::function<std::shared_ptr<const Observation3DRangeScan>()> load = {};
  /// The robot pose the input gives with this frame: a rawlog's odometry (dead reckoning), a
  /// simplemap keyframe's pose. Nothing when the input has none (yet).
  std::optional<Pose3D> pose = {};
  /// Instead of an observation: end points already in the world frame (OctoMap scan graphs,
  /// transformed as graph2tree transforms them), made on a worker thread.
  std::function<WorldPoints()> world_points = {};
  /// Where the frame is, for messages (its file, or the log and the frame's number there);
  /// empty: the input and the frame's index.
  std::string place = {};
};

/// A log of observations, read one frame at a time (memory stays bounded).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame, or nothing at the end. Throws FileError on bad data.
  virtual std::optional<Frame> next() = 0;
  /// Whether the robot poses of this input come with its frames (Frame::pose: simplemaps);
  /// map-build then uses them unless --poses is given.
  virtual bool framesCarryPoses() const { return false; }
  /// Poses that come with the input (TUM groundtruth.txt, KITTI poses/NN.txt), if any.
  virtual std::optional<io::Trajectory> ownPoses() const = 0;
  /// Reads poses from a user's file, in the convention of this input (e.g. KITTI cam0 poses
  /// become LiDAR poses).
  virtual io::Trajectory loadPoses(const std::string& path) const { return io::Trajectory::load(path); }
  /// What the input holds (for --info); may read the whole input.
  virtual nlohmann::json describe() = 0;
  /// Frames skipped by the reader itself, by reason (e.g. classes a rawlog reader steps over).
  virtual std::map<std::string, std::size_t> skipped() const { return {}; }
  /// Records of the input read past that hold no range data, by class (a rawlog's odometry,
  /// landmarks, images): what a log that gave no frame holds instead.
  virtual std::map<std::string, std::size_t> otherRecords() const { return {}; }
  virtual std::string kind() const = 0;
  /// How many frames the input holds, when that is known without reading it all.
  virtual std::optional<std::size_t> sizeHint() const { return std::nullopt; }
};

/// Opens the input as configured (--format, or detected from the content). Throws FileError.
std::unique_ptr<FrameSource> openInput(const MapBuildConfig& config);

}  // namespace rangemap::app

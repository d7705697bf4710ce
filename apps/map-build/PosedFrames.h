#pragma once

#include "Config.h"
#include "Input.h"
#include "Progress.h"

#include <rangemap/integration/BatchInsert.h>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <variant>

namespace rangemap::app {

/// What happened to the frames of the input.
struct FrameCounts {
  std::size_t read = 0, used = 0, not_selected = 0;
  std::map<std::string, std::size_t> skipped;
};

/// Where frames get their robot poses: a trajectory, the frames themselves (odometry, simplemap
/// keyframes), or nowhere (the identity).
struct RobotPoses {
  std::optional<io::Trajectory> trajectory;
  bool from_frames = false;

  /// The frame's robot pose, or the reason it has none.
  std::variant<Pose3D, const char*> of(const Frame& frame, double max_gap) const;
};

/// The robot poses the configuration asks for (--poses, or the input's own). Throws
/// std::invalid_argument for --poses odometry on an input without odometry.
RobotPoses robotPosesOf(FrameSource& source, const MapBuildConfig& config);

/// Whether --first/--count/--every select the frame at this index.
bool selectedFrame(const MapBuildConfig& config, std::size_t index);

/// The frames to insert, one at a time: read, selected by --first/--count/--every, posed by the
/// trajectory (frames it cannot pose are counted by reason and skipped). Stops when interrupted.
/// `used` (when given) hears of each frame handed out, in order.
std::function<std::optional<PosedObservation>()> posedFrames(FrameSource& source, const MapBuildConfig& config,
                                                             const RobotPoses& poses, FrameCounts& counts, Progress& progress,
                                                             std::function<void(const Frame&, const Pose3D&)> used = {});

/// Where a frame is, for messages: its place, or the input and its index.
std::string frameLabel(const Frame& frame, const std::string& input);

/// Why no frame of the input was used, for the error that ends such a run: how many were read and
/// what became of them (the reasons frames were skipped, with their counts, the input's records
/// that hold no range data, and the frames --first/--count/--every left out).
std::string noFrameUsed(const FrameCounts& counts, const FrameSource& source);

/// Threads, cancellation by interrupt, and the range noise model of the configuration.
BatchInsertOptions batchOptions(const MapBuildConfig& config);

}  // namespace rangemap::app

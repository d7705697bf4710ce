#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>
#include <rangemap/observation/io/Trajectory.h>

#include <memory>
#include <string>
#include <vector>

namespace rangemap::io {

/// A KITTI odometry sequence folder (…/sequences/NN): velodyne/*.bin scans (float32 x, y, z,
/// reflectance), times.txt and calib.txt. Frames are the .bin files in index order; a folder
/// may hold a subset of them (the index is the file name).
///
/// Observations carry 3D points in the Velodyne frame (+X forward, +Y left, +Z up) with
/// reflectance in points3D_intensity, no range image; sensorPose is the identity.
class KittiSequence {
 public:
  explicit KittiSequence(const std::string& folder);

  /// True when the folder has a velodyne/ subfolder and a times.txt.
  static bool looksLike(const std::string& folder);

  std::size_t size() const { return frames_.size(); }
  /// The KITTI frame index of the i-th scan here.
  std::size_t frameIndex(std::size_t i) const { return frames_.at(i).index; }
  double timestamp(std::size_t i) const;
  const std::vector<double>& times() const { return times_; }
  /// Throws FileError naming the file on a missing file or a size that is not a multiple of 16.
  std::shared_ptr<Observation3DRangeScan> load(std::size_t i) const;

  /// Tr, the Velodyne → cam0 transform from calib.txt.
  const Pose3D& veloToCam0() const { return velo_to_cam0_; }

  /// KITTI's ground-truth poses (cam0 poses P_i in the frame of cam0 at frame 0) as LiDAR
  /// poses Tr⁻¹·P_i·Tr, each at its times.txt timestamp.
  Trajectory lidarPoses(const std::string& poses_file) const;

  /// The sequence's own ground truth next to it: <folder>/../../poses/<NN>.txt, if present.
  std::string defaultPosesFile() const;

 private:
  struct Frame {
    std::size_t index;
    std::string file;
  };
  std::string folder_;
  std::vector<Frame> frames_;
  std::vector<double> times_;
  Pose3D velo_to_cam0_;
};

}  // namespace rangemap::io

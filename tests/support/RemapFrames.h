#pragma once

// Frames with poses for the re-mapping tests: the shipped TUM frames along a made-up trajectory,
// the shared KITTI scans as point observations, and the small pose corrections a loop closure
// makes.
#include <KittiScans.h>
#include <TumFrames.h>

#include <rangemap/core/Pose3D.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

namespace rangemap::test {

struct RemapFrames {
  std::vector<std::shared_ptr<const Observation3DRangeScan>> observations;
  std::vector<Pose3D> poses;
};

/// n shipped TUM frames (modulo 10), along a short turning path.
inline RemapFrames tumRemapFrames(int n = 10) {
  RemapFrames f;
  for (int i = 0; i < n; ++i) {
    f.observations.push_back(std::make_shared<const Observation3DRangeScan>(tumDepthObservation(i % 10)));
    f.poses.emplace_back(1.3 + 0.01 * i, 0.6, 1.5, 0.05 * i, 0.3, 0.02 * i);
  }
  return f;
}

/// One shipped frame eight times at one pose: its voxels saturate at the clamping bounds.
inline RemapFrames saturatingRemapFrames() {
  RemapFrames f;
  for (int i = 0; i < 8; ++i) {
    f.observations.push_back(std::make_shared<const Observation3DRangeScan>(tumDepthObservation(2)));
    f.poses.emplace_back(1.3, 0.6, 1.5, 0.1, 0.3, 0.0);
  }
  return f;
}

/// saturatingRemapFrames' pose moved by 5 cm and 0.05 rad.
inline Pose3D movedSaturatingPose() { return Pose3D(1.35, 0.6, 1.5, 0.15, 0.3, 0.0); }

/// The shared KITTI scans 000094, 000095 and 000198 as point observations 0.8 m apart; empty
/// when the shared data is not there.
inline RemapFrames kittiRemapFrames() {
  const std::vector<std::string> names{"000094", "000095", "000198"};
  RemapFrames f;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Scan scan = kittiVelodyneScan(names[i]);
    if (scan.points.empty()) return {};
    auto obs = std::make_shared<Observation3DRangeScan>();
    obs->hasPoints3D = true;
    obs->maxRange = 120.0f;
    for (const Eigen::Vector3f& p : scan.points) {
      obs->points3D_x.push_back(p.x()), obs->points3D_y.push_back(p.y()), obs->points3D_z.push_back(p.z());
    }
    f.observations.push_back(obs);
    f.poses.emplace_back(0.8 * double(i), 0.0, 1.7, 0.01 * double(i), 0.0, 0.0);
  }
  return f;
}

/// A small correction, as a loop closure makes: up to 3° and 8 cm.
inline Pose3D loopClosureCorrection(const Pose3D& pose, std::mt19937& random) {
  std::uniform_real_distribution<double> angle(-0.05, 0.05), shift(-0.08, 0.08);
  return Pose3D(shift(random), shift(random), shift(random), angle(random), angle(random), angle(random)) + pose;
}

}  // namespace rangemap::test

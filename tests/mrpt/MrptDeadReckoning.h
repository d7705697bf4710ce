#pragma once

// MRPT 2.5.8's own reading of a rawlog's 2D scans and odometry: the reference the planar tests
// compare rangemap with.
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CActionRobotMovement3D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/serialization/CArchive.h>

#include <string>
#include <vector>

namespace rangemap::test {

/// The robot pose MRPT's rawlog tools give each 2D scan of a rawlog: the odometry increments of
/// the actions so far composed from the origin (the raw increment for odometry, else the PDF's
/// mean), and the scan's points at that pose.
struct MrptDeadReckoning {
  std::vector<mrpt::poses::CPose3D> poses;
  std::vector<mrpt::obs::CObservation2DRangeScan::Ptr> scans;
  std::size_t actions = 0;
};

inline void applyActions(const mrpt::obs::CActionCollection& actions, mrpt::poses::CPose3D& pose, MrptDeadReckoning& out) {
  for (std::size_t i = 0; i < actions.size(); ++i) {
    ++out.actions;
    if (auto a2 = dynamic_cast<const mrpt::obs::CActionRobotMovement2D*>(&actions.get(i))) {
      const bool raw = a2->estimationMethod == mrpt::obs::CActionRobotMovement2D::emOdometry;
      pose = pose + mrpt::poses::CPose3D(raw ? a2->rawOdometryIncrementReading : a2->poseChange->getMeanVal());
    } else if (auto a3 = dynamic_cast<const mrpt::obs::CActionRobotMovement3D*>(&actions.get(i))) {
      pose = pose + a3->poseChange.mean;
    }
  }
}

// Object by object (CRawlog's pair reader drops a sensory frame that no action precedes).
inline MrptDeadReckoning readDeadReckoningWithMrpt(const std::string& path) {
  mrpt::io::CFileGZInputStream in(path);
  auto ar = mrpt::serialization::archiveFrom(in);
  MrptDeadReckoning out;
  mrpt::poses::CPose3D pose;
  while (true) {
    mrpt::serialization::CSerializable::Ptr o;
    try {
      o = ar.ReadObject();
    } catch (const mrpt::ExceptionWithCallBackBase&) {
      break;  // the end of the file
    } catch (const std::exception&) {
      break;
    }
    if (auto actions = std::dynamic_pointer_cast<mrpt::obs::CActionCollection>(o)) applyActions(*actions, pose, out);
    if (auto frame = std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(o)) {
      for (std::size_t i = 0; i < frame->size(); ++i) {
        if (auto s = std::dynamic_pointer_cast<mrpt::obs::CObservation2DRangeScan>(frame->getObservationByIndex(i))) {
          out.poses.push_back(pose);
          out.scans.push_back(s);
        }
      }
    }
  }
  return out;
}

}  // namespace rangemap::test

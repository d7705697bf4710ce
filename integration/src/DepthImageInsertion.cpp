#include <rangemap/integration/DepthImageInsertion.h>

#include <rangemap/observation/DepthProjection.h>

#include <stdexcept>
#include <string>

namespace rangemap {

DepthImageView depthImageViewOf(const Observation3DRangeScan& obs, const Pose3D& robotPose, const Eigen::Vector3d& mapOrigin,
                                const RangeNoiseModel& noise, bool sigma_needed) {
  obs.load();
  auto fail = [](const std::string& why) { throw std::invalid_argument("projective insertion: " + why); };
  if (!obs.hasRangeImage || obs.rangeImage.size() == 0) fail("the observation has no range image (use ray casting)");
  const TCamera& cam = obs.cameraParams;
  checkProjectable(cam, obs.rangeImage.cols(), obs.rangeImage.rows());
  if (cam.hasDistortion()) fail("the depth camera has lens distortion (use ray casting)");
  if (sigma_needed && noise.source != RangeNoiseModel::Source::std_error) fail("σ(z) = a + b·z² needs ray casting; the projection takes one σ");
  if (sigma_needed) checkRangeNoise(noise, obs.stdError);
  DepthImageView image;
  image.depth_m = obs.rangeImage.data();
  image.rows = int(obs.rangeImage.rows());
  image.cols = int(obs.rangeImage.cols());
  image.fx = cam.fx, image.fy = cam.fy, image.cx = cam.cx, image.cy = cam.cy;
  image.range_is_depth = obs.range_is_depth;
  image.T_map_sensor = Pose3D(mapOrigin.x(), mapOrigin.y(), mapOrigin.z()).inverse() + robotPose + obs.sensorPose;
  image.sigma_m = obs.stdError;
  return image;
}

ScanBuildStats depthImageStats(const DepthImageView& image, const InsertStats& inserted) {
  ScanBuildStats built;
  built.points = inserted.points;
  built.invalid = image.size() - inserted.points;
  return built;
}

}  // namespace rangemap

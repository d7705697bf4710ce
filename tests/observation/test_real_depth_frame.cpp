#include <TestData.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>

using namespace rangemap;

namespace {

/// TUM's ROS default depth intrinsics (the depth is registered to the colour camera).
TCamera tumDepthCamera() {
  TCamera cam;
  cam.fx = cam.fy = 525.0;
  cam.cx = 319.5;
  cam.cy = 239.5;
  return cam;
}

}  // namespace

// A real Kinect frame: every non-zero pixel becomes one point, and each point equals TUM's own
// formula p_optical = K⁻¹·[u v 1]ᵀ·d expressed in the sensor frame (X = z, Y = −x, Z = −y).
TEST(RealDepthFrame, TumFrameMatchesTumFormula) {
  const auto png = rangemap::test::projectData("tum_rgbd_fr1_rpy_10/depth/1305031229.528784.png");
  const cv::Mat raw = cv::imread(png.string(), cv::IMREAD_ANYDEPTH);
  ASSERT_EQ(raw.type(), CV_16UC1) << png;
  Observation3DRangeScan obs;
  obs.cameraParams = tumDepthCamera();
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(raw.rows, raw.cols);
  int nonzero = 0;
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) {
      const auto v = raw.at<std::uint16_t>(r, c);
      nonzero += v != 0;
      obs.rangeImage(r, c) = static_cast<float>(v) / 5000.0f;
    }
  }
  obs.project3DPointsFromDepthImage();
  ASSERT_EQ(obs.points3D_x.size(), static_cast<std::size_t>(nonzero));
  ASSERT_GT(nonzero, 200000);
  double worst = 0;
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    const int u = obs.points3D_idxs_x[i], v = obs.points3D_idxs_y[i];
    const double d = raw.at<std::uint16_t>(v, u) / 5000.0;
    const double xo = (u - 319.5) * d / 525.0, yo = (v - 239.5) * d / 525.0, zo = d;
    worst = std::max({worst, std::abs(obs.points3D_x[i] - zo), std::abs(obs.points3D_y[i] + xo),
                      std::abs(obs.points3D_z[i] + yo)});
  }
  EXPECT_LT(worst, 1e-6);
}

#include <TumFrames.h>
#include <TestData.h>
#include <rangemap/observation/Observation3DRangeScan.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>

using namespace rangemap;

// A real Kinect frame: every non-zero pixel becomes one point, and each point equals TUM's own
// formula p_optical = K⁻¹·[u v 1]ᵀ·d expressed in the sensor frame (X = z, Y = −x, Z = −y).
TEST(RealDepthFrame, TumFrameMatchesTumFormula) {
  const cv::Mat raw = rangemap::test::tumDepthImage(0);
  Observation3DRangeScan obs = rangemap::test::tumDepthObservation(0);
  const int nonzero = cv::countNonZero(raw);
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

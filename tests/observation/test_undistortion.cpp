#include <ObservationFixtures.h>

#include <rangemap/observation/DepthProjection.h>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

using namespace rangemap;

namespace {

TCamera distortedCamera() {
  TCamera cam = rangemap::test::makeCamera(640, 480, 517.3, 516.5, 318.6, 255.3);
  cam.distortion = DistortionModel::plumb_bob;
  cam.dist = {0.2624, -0.9531, -0.0054, 0.0026, 1.1633, 0, 0, 0};  // TUM freiburg1 colour camera
  return cam;
}

}  // namespace

// OpenCV's undistortPoints with default criteria runs the same five fixed-point iterations:
// an independent implementation of the same model must agree to rounding.
TEST(Undistortion, MatchesOpenCvUndistortPoints) {
  const TCamera cam = distortedCamera();
  std::vector<cv::Point2d> pixels;
  for (int r = 0; r < 480; r += 37) {
    for (int c = 0; c < 640; c += 41) pixels.emplace_back(c, r);
  }
  cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::Mat D = (cv::Mat_<double>(1, 5) << cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3], cam.dist[4]);
  std::vector<cv::Point2d> normalised;
  cv::undistortPoints(pixels, normalised, K, D);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3f k = pixelDirection(cam, static_cast<int>(pixels[i].y), static_cast<int>(pixels[i].x), true);
    EXPECT_NEAR(-k.y(), normalised[i].x, 2e-6) << "pixel " << pixels[i];
    EXPECT_NEAR(-k.z(), normalised[i].y, 2e-6) << "pixel " << pixels[i];
  }
}

// Forward check: a point projected with OpenCV's distortion model lands on the pixel whose
// undistorted ray passes through it (mild distortion, where five iterations converge).
TEST(Undistortion, InvertsOpenCvProjectPointsForMildDistortion) {
  TCamera cam = distortedCamera();
  cam.dist = {-0.05, 0.01, 0.0005, -0.0003, 0, 0, 0, 0};
  std::vector<cv::Point3d> rays;
  for (double x = -0.5; x <= 0.5; x += 0.1) {
    for (double y = -0.4; y <= 0.4; y += 0.1) rays.emplace_back(x, y, 1.0);
  }
  cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::Mat D = (cv::Mat_<double>(1, 5) << cam.dist[0], cam.dist[1], cam.dist[2], cam.dist[3], cam.dist[4]);
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, pixels);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const double xd = (pixels[i].x - cam.cx) / cam.fx, yd = (pixels[i].y - cam.cy) / cam.fy;
    const Eigen::Vector2d u = undistortPlumbBob(cam, xd, yd);
    EXPECT_NEAR(u.x(), rays[i].x, 1e-5);
    EXPECT_NEAR(u.y(), rays[i].y, 1e-5);
  }
}

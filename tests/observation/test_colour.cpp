#include <ObservationFixtures.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

using namespace rangemap;
using rangemap::test::makeCamera;

namespace {

// Every intensity pixel encodes its own position: B = column, G = row, R = 7.
cv::Mat positionImage(int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) img.at<cv::Vec3b>(r, c) = cv::Vec3b(uint8_t(c), uint8_t(r), 7);
  }
  return img;
}

}  // namespace

TEST(Colour, CoincidingCamerasSampleTheSamePixel) {
  const TCamera cam = makeCamera(40, 30, 50, 50, 19.5, 14.5);
  auto obs = rangemap::test::makeObservation(cam, true, [](int r, int c) { return (r + c) % 5 ? 1.5f : 0.0f; });
  obs.hasIntensityImage = true;
  obs.intensityImage = positionImage(40, 30);
  ProjectionOptions opt;
  opt.compute_colour = true;
  obs.project3DPointsFromDepthImage(opt);
  ASSERT_EQ(obs.points3D_rgb.size(), obs.points3D_x.size());
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    EXPECT_EQ(obs.points3D_rgb[i], (RGB8{7, uint8_t(obs.points3D_idxs_y[i]), uint8_t(obs.points3D_idxs_x[i])}));
  }
}

TEST(Colour, GreyImagesGiveGreyColours) {
  const TCamera cam = makeCamera(4, 4, 5, 5, 1.5, 1.5);
  auto obs = rangemap::test::makeObservation(cam, true, [](int, int) { return 1.0f; });
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(4, 4, CV_8UC1, cv::Scalar(90));
  obs.project3DPointsFromDepthImage();
  obs.computePointColours();
  for (const RGB8& c : obs.points3D_rgb) EXPECT_EQ(c, (RGB8{90, 90, 90}));
}

// A colour camera 10 cm to the left (+Y) of the depth camera with twice the focal length and its
// own principal point: each point must be coloured from where the colour camera sees it.
TEST(Colour, SeparateCamerasReprojectThroughTheRelativePose) {
  const TCamera depth = makeCamera(40, 30, 50, 50, 19.5, 14.5);
  auto obs = rangemap::test::makeObservation(depth, true, [](int, int) { return 2.0f; });
  obs.hasIntensityImage = true;
  obs.intensityImage = positionImage(80, 60);
  obs.cameraParamsIntensity = makeCamera(80, 60, 100, 100, 39.5, 29.5);
  obs.relativePoseIntensityWRTDepth = Pose3D(0, 0.10, 0) + opticalFrameInSensorFrame();
  ASSERT_FALSE(obs.doDepthAndIntensityCamerasCoincide());
  obs.project3DPointsFromDepthImage();
  obs.computePointColours();
  std::size_t white = 0;
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    // Optical frame of the colour camera: x right = −(Y − 0.10), y down = −Z, z forward = X.
    const double X = obs.points3D_x[i], Y = obs.points3D_y[i], Z = obs.points3D_z[i];
    const long c = std::lround(39.5 + 100 * (-(Y - 0.10)) / X);
    const long r = std::lround(29.5 + 100 * (-Z) / X);
    if (c < 0 || c >= 80 || r < 0 || r >= 60) {
      EXPECT_EQ(obs.points3D_rgb[i], (RGB8{255, 255, 255}));
      ++white;
    } else {
      EXPECT_EQ(obs.points3D_rgb[i], (RGB8{7, uint8_t(r), uint8_t(c)}));
    }
  }
  EXPECT_GT(white, 0u);  // the 10 cm shift pushes part of the cloud out of view
  const std::size_t all = obs.points3D_x.size();
  obs.computePointColours(/*only_points_with_colour=*/true);
  EXPECT_EQ(obs.points3D_x.size(), all - white);
  EXPECT_EQ(obs.points3D_idxs_x.size(), all - white);
  for (const RGB8& c : obs.points3D_rgb) EXPECT_EQ(c.r, 7);
}

TEST(Colour, CamerasCoincideWithinMrptsEpsilon) {
  Observation3DRangeScan obs;
  EXPECT_TRUE(obs.doDepthAndIntensityCamerasCoincide());
  obs.relativePoseIntensityWRTDepth = Pose3D(5e-8, 0, 0) + opticalFrameInSensorFrame();
  EXPECT_TRUE(obs.doDepthAndIntensityCamerasCoincide());
  obs.relativePoseIntensityWRTDepth = Pose3D(2e-7, 0, 0) + opticalFrameInSensorFrame();
  EXPECT_FALSE(obs.doDepthAndIntensityCamerasCoincide());
  obs.relativePoseIntensityWRTDepth = opticalFrameInSensorFrame() + Pose3D(0, 0, 0, 1e-6, 0, 0);
  EXPECT_FALSE(obs.doDepthAndIntensityCamerasCoincide());
  obs.relativePoseIntensityWRTDepth = Pose3D();  // identity (MRPT's default before v4): not coinciding
  EXPECT_FALSE(obs.doDepthAndIntensityCamerasCoincide());
}

#include <ObservationFixtures.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

using namespace rangemap;

namespace {

Observation3DRangeScan sceneWithHoles() {
  TCamera cam = rangemap::test::makeCamera(64, 48, 58, 59, 31.7, 23.2);
  auto obs = rangemap::test::makeRandomObservation(cam, true, 11);
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(48, 64, CV_8UC3);
  cv::randu(obs.intensityImage, 0, 255);
  obs.hasConfidenceImage = true;
  obs.confidenceImage = cv::Mat(48, 64, CV_8UC1);
  cv::randu(obs.confidenceImage, 0, 255);
  obs.sensorLabel = "KINECT";
  obs.timestamp = 1234567;
  obs.stdError = 0.02f;
  obs.maxRange = 7.0f;
  obs.sensorPose = Pose3D(0.1, 0.2, 1.0, 0.3, 0, 0);
  obs.project3DPointsFromDepthImage();
  return obs;
}

}  // namespace

// The zone of a compacted cloud must equal projecting the cropped range image with the shifted
// camera: an independent way to get the same points.
TEST(ZoneAsObs, CompactedCloudEqualsProjectionOfTheCroppedImage) {
  const auto obs = sceneWithHoles();
  ASSERT_LT(obs.points3D_x.size(), 64u * 48u);  // really compacted
  Observation3DRangeScan zone;
  obs.getZoneAsObs(zone, 10, 30, 5, 45);
  EXPECT_EQ(zone.rangeImage.rows(), 20);
  EXPECT_EQ(zone.rangeImage.cols(), 40);
  EXPECT_EQ(zone.cameraParams.ncols, 40u);
  EXPECT_EQ(zone.cameraParams.nrows, 20u);
  EXPECT_DOUBLE_EQ(zone.cameraParams.cx, 31.7 - 5);
  EXPECT_DOUBLE_EQ(zone.cameraParams.cy, 23.2 - 10);
  EXPECT_DOUBLE_EQ(zone.cameraParamsIntensity.cx, 31.7 - 5);
  EXPECT_EQ(zone.rangeImage, obs.rangeImage.block(10, 5, 20, 40));

  Observation3DRangeScan reprojected = zone;
  reprojected.project3DPointsFromDepthImage();
  ASSERT_EQ(zone.points3D_x.size(), reprojected.points3D_x.size());
  for (std::size_t i = 0; i < zone.points3D_x.size(); ++i) {
    EXPECT_EQ(zone.points3D_idxs_x[i], reprojected.points3D_idxs_x[i]);
    EXPECT_EQ(zone.points3D_idxs_y[i], reprojected.points3D_idxs_y[i]);
    EXPECT_NEAR(zone.points3D_x[i], reprojected.points3D_x[i], 1e-6);
    EXPECT_NEAR(zone.points3D_y[i], reprojected.points3D_y[i], 1e-6);
    EXPECT_NEAR(zone.points3D_z[i], reprojected.points3D_z[i], 1e-6);
  }
  // Images are the same patch; scalar fields are all copied (MRPT drops several).
  EXPECT_EQ(cv::norm(zone.intensityImage, obs.intensityImage(cv::Rect(5, 10, 40, 20)), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(zone.confidenceImage, obs.confidenceImage(cv::Rect(5, 10, 40, 20)), cv::NORM_INF), 0);
  EXPECT_EQ(zone.sensorLabel, "KINECT");
  EXPECT_EQ(zone.timestamp, 1234567u);
  EXPECT_EQ(zone.stdError, 0.02f);
  EXPECT_EQ(zone.maxRange, 7.0f);
  EXPECT_TRUE(zone.sensorPose.isApprox(obs.sensorPose, 0));
  EXPECT_EQ(zone.range_is_depth, obs.range_is_depth);
}

TEST(ZoneAsObs, OrganisedCloudAndHalfOpenBounds) {
  const TCamera cam = rangemap::test::makeCamera(6, 4, 5, 5, 2.5, 1.5);
  auto obs = rangemap::test::makeObservation(cam, true, [](int r, int c) { return float(1 + r * 6 + c); });
  obs.project3DPointsFromDepthImage();  // every pixel valid: organised and compacted coincide
  obs.points3D_idxs_x.assign(obs.points3D_x.size(), 0);  // indices unusable: the organised layout must be used
  Observation3DRangeScan zone;
  obs.getZoneAsObs(zone, 2, 4, 3, 6);  // r2 = rows and c2 = cols are allowed (half-open)
  ASSERT_EQ(zone.points3D_x.size(), 6u);
  EXPECT_EQ(zone.points3D_x.front(), float(1 + 2 * 6 + 3));
  EXPECT_EQ(zone.points3D_x.back(), float(1 + 3 * 6 + 5));
  EXPECT_EQ(zone.points3D_idxs_x.back(), 2);
  EXPECT_EQ(zone.points3D_idxs_y.back(), 1);
  EXPECT_THROW(obs.getZoneAsObs(zone, 2, 2, 0, 3), std::out_of_range);
  EXPECT_THROW(obs.getZoneAsObs(zone, 0, 5, 0, 3), std::out_of_range);
  EXPECT_THROW(obs.getZoneAsObs(zone, 0, 2, 4, 7), std::out_of_range);
}

TEST(ZoneAsObs, LabelsAndLayersAreCroppedWithTheImage) {
  const TCamera cam = rangemap::test::makeCamera(8, 6, 10, 10, 3.5, 2.5);
  Observation3DRangeScan obs =
      rangemap::test::makeObservation(cam, true, [](int r, int c) { return 1.0f + 0.1f * float(r * 8 + c); });
  obs.rangeImageOtherLayers["LAST"] = obs.rangeImage * 2.0f;
  obs.pixelLabels.emplace(1);
  obs.pixelLabels->setSize(6, 8);
  obs.pixelLabels->setLabel(3, 4, 2);
  obs.pixelLabels->setLabelName(2, "chair");
  Observation3DRangeScan zone;
  obs.getZoneAsObs(zone, 2, 5, 3, 7);
  ASSERT_EQ(zone.rangeImageOtherLayers.at("LAST").rows(), 3);
  ASSERT_EQ(zone.rangeImageOtherLayers.at("LAST").cols(), 4);
  EXPECT_FLOAT_EQ(zone.rangeImageOtherLayers.at("LAST")(0, 0), obs.rangeImageOtherLayers.at("LAST")(2, 3));
  ASSERT_TRUE(zone.hasPixelLabels());
  EXPECT_TRUE(zone.pixelLabels->checkLabel(1, 1, 2));
  EXPECT_EQ(zone.pixelLabels->names.at(2), "chair");
}

// MRPT 2.5.8 reads the rawlogs rangemap writes and rangemap reads the ones MRPT writes, field by
// field, pixel labels and extra range layers included; MRPT's own unprojectInto of a rangemap
// observation gives rangemap's points.
#include <TestData.h>
#include <TumFrames.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/RawlogWriter.h>

#include <mrpt/img/CImage.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationComment.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/serialization/CArchive.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace rangemap;
using rangemap::test::TempDir;

namespace {

using MrptScan = mrpt::obs::CObservation3DRangeScan;

/// Every object of an observations-only rawlog, read by MRPT.
std::vector<mrpt::obs::CObservation::Ptr> readWithMrpt(const std::string& path) {
  mrpt::io::CFileGZInputStream in(path);
  auto ar = mrpt::serialization::archiveFrom(in);
  std::vector<mrpt::obs::CObservation::Ptr> out;
  mrpt::obs::CActionCollection::Ptr actions;
  mrpt::obs::CSensoryFrame::Ptr frame;
  mrpt::obs::CObservation::Ptr obs;
  std::size_t entry = 0;
  while (mrpt::obs::CRawlog::getActionObservationPairOrObservation(ar, actions, frame, obs, entry)) {
    if (obs) out.push_back(obs);
    obs.reset();
  }
  return out;
}

void expectSamePose(const mrpt::poses::CPose3D& m, const Pose3D& p) {
  EXPECT_NEAR(m.x(), p.x(), 1e-12);
  EXPECT_NEAR(m.y(), p.y(), 1e-12);
  EXPECT_NEAR(m.z(), p.z(), 1e-12);
  EXPECT_NEAR(m.yaw(), p.yaw(), 1e-9);
  EXPECT_NEAR(m.pitch(), p.pitch(), 1e-9);
  EXPECT_NEAR(m.roll(), p.roll(), 1e-9);
}

void expectSameCamera(const mrpt::img::TCamera& m, const TCamera& c) {
  EXPECT_EQ(m.ncols, c.ncols);
  EXPECT_EQ(m.nrows, c.nrows);
  EXPECT_DOUBLE_EQ(m.fx(), c.fx);
  EXPECT_DOUBLE_EQ(m.fy(), c.fy);
  EXPECT_DOUBLE_EQ(m.cx(), c.cx);
  EXPECT_DOUBLE_EQ(m.cy(), c.cy);
  for (int k = 0; k < 8; ++k) EXPECT_DOUBLE_EQ(m.dist[std::size_t(k)], c.dist[std::size_t(k)]) << "dist " << k;
}

/// A TUM frame with a colour image, labels on a few pixels (2-byte bit fields) and a "LAST"
/// layer, at a sensor pose off the robot's origin.
Observation3DRangeScan labelledTumFrame() {
  Observation3DRangeScan obs = test::tumDepthObservation(0);
  obs.cameraParams.distortion = DistortionModel::plumb_bob;
  obs.cameraParams.dist = {0.02, -0.01, 0.001, 0.0005, 0.0, 0, 0, 0};
  obs.cameraParamsIntensity = obs.cameraParams;
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(480, 640, CV_8UC3);
  cv::randu(obs.intensityImage, 0, 255);
  obs.sensorPose = Pose3D(0.1, -0.05, 0.9, 0.2, -0.1, 0.05);
  obs.maxRange = 7.5f;
  obs.stdError = 0.02f;
  obs.sensorLabel = "KINECT";
  obs.timestamp = timestampFromUnixSeconds(1305031229.528784);
  obs.pixelLabels.emplace(2);
  obs.pixelLabels->setSize(480, 640);
  obs.pixelLabels->setLabel(0, 1, 0);
  obs.pixelLabels->setLabel(479, 639, 9);
  obs.pixelLabels->setLabel(200, 300, 15);
  obs.pixelLabels->setLabelName(0, "floor");
  obs.pixelLabels->setLabelName(9, "wall");
  RangeImage last = obs.rangeImage;
  for (Eigen::Index k = 0; k < last.size(); ++k) last.data()[k] = last.data()[k] > 0 ? last.data()[k] + 0.25f : 0.0f;
  obs.rangeImageOtherLayers["LAST"] = last;
  obs.project3DPointsFromDepthImage();
  return obs;
}

/// The observation with a rectified camera that still carries coefficients, named "depth".
Observation3DRangeScan rectifiedOf(const Observation3DRangeScan& obs) {
  Observation3DRangeScan out = *obs.clone();
  out.cameraParams.distortion = DistortionModel::none;
  out.cameraParams.cameraName = "depth";
  out.project3DPointsFromDepthImage();
  return out;
}

/// MRPT's unprojectInto (sensor frame) of `theirs` gives `ours`' points, in the same order.
void expectMrptUnprojectsTo(MrptScan& theirs, const Observation3DRangeScan& ours) {
  mrpt::maps::CSimplePointsMap cloud;
  theirs.unprojectInto(cloud);
  ASSERT_EQ(cloud.size(), ours.points3D_x.size());
  double worst = 0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    float x, y, z;
    cloud.getPoint(i, x, y, z);
    const double d = std::max({double(std::abs(x - ours.points3D_x[i])), double(std::abs(y - ours.points3D_y[i])),
                               double(std::abs(z - ours.points3D_z[i]))});
    if (d > worst) worst = d, at = i;
  }
  EXPECT_LT(worst, 1e-5) << "metres, at point " << at << " (pixel " << ours.points3D_idxs_x[at] << ", "
                         << ours.points3D_idxs_y[at] << ")";
}

}  // namespace

TEST(MrptInterop, Mrpt258ReadsRangemapRawlogsAndUnprojectsRangemapsPoints) {
  TempDir dir;
  const Observation3DRangeScan ours = labelledTumFrame();
  {
    io::RawlogWriter writer(dir.str("ours.rawlog"), "written by rangemap");
    writer.write(ours);
    writer.write(rectifiedOf(ours));
    writer.close();
  }
  const auto objects = readWithMrpt(dir.str("ours.rawlog"));
  ASSERT_EQ(objects.size(), 3u) << "MRPT stopped early: a class or version it cannot read";
  const auto comment = std::dynamic_pointer_cast<mrpt::obs::CObservationComment>(objects[0]);
  ASSERT_TRUE(comment);
  EXPECT_EQ(comment->text, "written by rangemap");

  const auto theirs = std::dynamic_pointer_cast<MrptScan>(objects[1]);
  ASSERT_TRUE(theirs);
  EXPECT_EQ(theirs->sensorLabel, "KINECT");
  EXPECT_EQ(std::uint64_t(theirs->timestamp.time_since_epoch().count()), ours.timestamp);
  EXPECT_FLOAT_EQ(theirs->maxRange, ours.maxRange);
  EXPECT_FLOAT_EQ(theirs->stdError, ours.stdError);
  EXPECT_TRUE(theirs->range_is_depth);
  expectSamePose(theirs->sensorPose, ours.sensorPose);
  expectSameCamera(theirs->cameraParams, ours.cameraParams);
  ASSERT_TRUE(theirs->hasRangeImage);
  ASSERT_EQ(theirs->rangeImage.rows(), 480);
  ASSERT_EQ(theirs->rangeImage.cols(), 640);
  for (int r = 0; r < 480; r += 7) {
    for (int c = 0; c < 640; c += 5) {
      ASSERT_NEAR(theirs->rangeImage(r, c) * theirs->rangeUnits, ours.rangeImage(r, c), 1e-6) << r << "," << c;
    }
  }
  ASSERT_TRUE(theirs->hasIntensityImage);
  EXPECT_EQ(theirs->intensityImage.getWidth(), 640u);
  EXPECT_EQ(theirs->intensityImage.getHeight(), 480u);

  // Labels and layers as MRPT sees them.
  ASSERT_TRUE(theirs->hasPixelLabels());
  EXPECT_EQ(theirs->pixelLabels->BITFIELD_BYTES, 2);
  EXPECT_TRUE(theirs->pixelLabels->checkLabel(0, 1, 0));
  EXPECT_TRUE(theirs->pixelLabels->checkLabel(479, 639, 9));
  EXPECT_TRUE(theirs->pixelLabels->checkLabel(200, 300, 15));
  EXPECT_FALSE(theirs->pixelLabels->checkLabel(1, 0, 0));
  EXPECT_EQ(theirs->pixelLabels->getLabelName(9), "wall");
  ASSERT_EQ(theirs->rangeImageOtherLayers.count("LAST"), 1u);
  const auto& last = theirs->rangeImageOtherLayers.at("LAST");
  ASSERT_EQ(std::int64_t(last.rows()) * last.cols(), 480 * 640);
  EXPECT_NEAR(last.data()[300 * 640 + 200] * theirs->rangeUnits, ours.rangeImageOtherLayers.at("LAST")(300, 200), 1e-6);

  // MRPT's own projection of the observation it read gives rangemap's points.
  expectMrptUnprojectsTo(*theirs, ours);

  // A rectified camera with coefficients left in (and a name) keeps its model: MRPT projects it
  // without undistortion, as rangemap does.
  const auto rectified = std::dynamic_pointer_cast<MrptScan>(objects[2]);
  ASSERT_TRUE(rectified);
  EXPECT_EQ(rectified->cameraParams.distortion, mrpt::img::DistortionModel::none);
  EXPECT_EQ(rectified->cameraParams.cameraName, "depth");
  expectMrptUnprojectsTo(*rectified, rectifiedOf(ours));
}

namespace {

/// An observation as MRPT's own users build one: range image in millimetres, a grey intensity
/// image stored beside the rawlog (external) or in it, labels with 1-byte bit fields, a layer.
MrptScan::Ptr mrptObservation(const std::string& images_dir, bool external_intensity) {
  auto o = MrptScan::Create();
  o->sensorLabel = "MRPT_SENSOR";
  o->timestamp = mrpt::Clock::fromDouble(1700000000.125);
  o->sensorPose = mrpt::poses::CPose3D(0.2, 0.1, 1.1, 0.3, -0.2, 0.1);
  o->maxRange = 8.0f;
  o->stdError = 0.03f;
  o->range_is_depth = true;
  o->cameraParams.ncols = 40;
  o->cameraParams.nrows = 30;
  o->cameraParams.fx(52.0), o->cameraParams.fy(51.0), o->cameraParams.cx(19.5), o->cameraParams.cy(14.5);
  o->cameraParamsIntensity = o->cameraParams;
  o->hasRangeImage = true;
  o->rangeImage.resize(30, 40);
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 40; ++c) o->rangeImage(r, c) = (r * 40 + c) % 9 ? std::uint16_t(800 + 13 * r + 7 * c) : 0;
  o->rangeImageOtherLayers["LAST"] = o->rangeImage;
  o->rangeImageOtherLayers["LAST"](3, 4) = 4321;
  auto labels = std::make_shared<mrpt::obs::TPixelLabelInfo<1>>();
  labels->setSize(30, 40);
  labels->setLabel(2, 5, 3);
  labels->setLabel(29, 39, 7);
  labels->setLabelName(3, "door");
  o->pixelLabels = labels;
  o->hasIntensityImage = true;
  cv::Mat grey(30, 40, CV_8UC1);
  cv::randu(grey, 0, 255);
  o->intensityImage = mrpt::img::CImage(grey, mrpt::img::DEEP_COPY);
  if (external_intensity) {
    o->intensityImage.saveToFile(images_dir + "/grey_0.png");
    o->intensityImage.setExternalStorage("grey_0.png");
  }
  return o;
}

void writeWithMrpt(const std::string& path, const std::vector<mrpt::serialization::CSerializable*>& objects) {
  mrpt::io::CFileGZOutputStream out(path);
  auto ar = mrpt::serialization::archiveFrom(out);
  for (const auto* o : objects) ar << *o;
}

}  // namespace

// MRPT writes, rangemap reads every field (labels and layers too), writes it back, and MRPT
// reads that as it wrote it.
TEST(MrptInterop, RangemapReadsAndWritesBackMrpt258Rawlogs) {
  TempDir dir;
  std::filesystem::create_directories(dir.str("mrpt_Images"));
  mrpt::img::CImage::setImagesPathBase(dir.str("mrpt_Images"));
  mrpt::obs::CObservationComment comment;
  comment.text = "written by MRPT";
  const auto embedded = mrptObservation(dir.str("mrpt_Images"), false);
  const auto external = mrptObservation(dir.str("mrpt_Images"), true);
  writeWithMrpt(dir.str("mrpt.rawlog"), {&comment, embedded.get(), external.get()});

  io::RawlogReader reader(dir.str("mrpt.rawlog"));
  std::vector<std::shared_ptr<Observation3DRangeScan>> ours;
  while (auto o = reader.next()) ours.push_back(o);
  ASSERT_FALSE(reader.stopped().has_value()) << reader.stopped()->message;
  ASSERT_EQ(ours.size(), 2u);
  EXPECT_EQ(reader.comment(), "written by MRPT");
  for (std::size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(k == 0 ? "embedded intensity" : "external intensity");
    Observation3DRangeScan& o = *ours[k];
    o.load();
    const MrptScan& m = k == 0 ? *embedded : *external;
    EXPECT_EQ(o.sensorLabel, "MRPT_SENSOR");
    EXPECT_EQ(o.timestamp, std::uint64_t(m.timestamp.time_since_epoch().count()));
    expectSamePose(m.sensorPose, o.sensorPose);
    expectSameCamera(m.cameraParams, o.cameraParams);
    ASSERT_EQ(o.rangeImage.rows(), 30);
    ASSERT_EQ(o.rangeImage.cols(), 40);
    for (int r = 0; r < 30; ++r)
      for (int c = 0; c < 40; ++c) ASSERT_NEAR(o.rangeImage(r, c), m.rangeImage(r, c) * 0.001, 1e-7) << r << "," << c;
    ASSERT_EQ(o.rangeImageOtherLayers.count("LAST"), 1u);
    EXPECT_NEAR(o.rangeImageOtherLayers.at("LAST")(3, 4), 4.321, 1e-6);
    EXPECT_NEAR(o.rangeImageOtherLayers.at("LAST")(5, 6), o.rangeImage(5, 6), 1e-7);
    ASSERT_TRUE(o.hasPixelLabels());
    EXPECT_EQ(o.pixelLabels->bitfield_bytes, 1);
    EXPECT_TRUE(o.pixelLabels->checkLabel(2, 5, 3));
    EXPECT_TRUE(o.pixelLabels->checkLabel(29, 39, 7));
    EXPECT_FALSE(o.pixelLabels->checkLabel(5, 2, 3));
    EXPECT_EQ(o.pixelLabels->names.at(3), "door");
    ASSERT_TRUE(o.hasIntensityImage);
    cv::Mat expected;
    m.intensityImage.asCvMat(expected, mrpt::img::SHALLOW_COPY);
    ASSERT_EQ(o.intensityImage.size(), expected.size());
    EXPECT_EQ(cv::norm(o.intensityImage, expected, cv::NORM_INF), 0);
  }

  // Written back by rangemap (embedded), read by MRPT: the same labels, layers and ranges.
  {
    io::RawlogWriter writer(dir.str("back.rawlog"));
    for (const auto& o : ours) writer.write(*o);
    writer.close();
  }
  const auto back = readWithMrpt(dir.str("back.rawlog"));
  ASSERT_EQ(back.size(), 2u);
  for (const auto& object : back) {
    const auto m = std::dynamic_pointer_cast<MrptScan>(object);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->rangeImage, embedded->rangeImage);
    ASSERT_EQ(m->rangeImageOtherLayers.count("LAST"), 1u);
    const auto& layer = m->rangeImageOtherLayers.at("LAST");
    const auto& original = embedded->rangeImageOtherLayers.at("LAST");
    ASSERT_EQ(std::int64_t(layer.rows()) * layer.cols(), std::int64_t(original.rows()) * original.cols());
    EXPECT_TRUE(std::equal(original.data(), original.data() + original.size(), layer.data()));
    ASSERT_TRUE(m->hasPixelLabels());
    EXPECT_EQ(m->pixelLabels->BITFIELD_BYTES, 1);
    EXPECT_TRUE(m->pixelLabels->checkLabel(2, 5, 3));
    EXPECT_TRUE(m->pixelLabels->checkLabel(29, 39, 7));
    EXPECT_EQ(m->pixelLabels->getLabelName(3), "door");
  }
}

#include <TestData.h>
#include <rangemap/files/FileError.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/RawlogWriter.h>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <algorithm>
#include <fstream>
#include <functional>
#include <zlib.h>
#include <zstd.h>

using namespace rangemap;
using namespace rangemap::io;
using rangemap::test::TempDir;

namespace {

Observation3DRangeScan sample() {
  Observation3DRangeScan obs;
  obs.cameraParams.fx = 520.1, obs.cameraParams.fy = 519.2, obs.cameraParams.cx = 31.5, obs.cameraParams.cy = 23.25;
  obs.cameraParams.ncols = 64, obs.cameraParams.nrows = 48;
  obs.cameraParams.dist = {0.01, -0.02, 0.001, 0.002, 0.003, 0, 0, 0};
  obs.cameraParamsIntensity = obs.cameraParams;
  obs.cameraParamsIntensity.fx = 600;
  obs.relativePoseIntensityWRTDepth = Pose3D(0.025, 0, 0.001) + opticalFrameInSensorFrame();
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(48, 64);
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 64; ++c) obs.rangeImage(r, c) = (r + c) % 7 ? 0.5f + 0.001f * float(r * 64 + c) : 0.0f;
  obs.project3DPointsFromDepthImage();
  obs.hasIntensityImage = true;
  obs.intensityImage = cv::Mat(48, 64, CV_8UC3);
  cv::randu(obs.intensityImage, 0, 255);
  obs.hasConfidenceImage = true;
  obs.confidenceImage = cv::Mat(48, 64, CV_8UC1);
  cv::randu(obs.confidenceImage, 0, 255);
  obs.sensorPose = Pose3D(0.1, -0.2, 1.3, 0.4, -0.1, 0.05);
  obs.maxRange = 6.5f;
  obs.stdError = 0.015f;
  obs.timestamp = timestampFromUnixSeconds(1700000000.25);
  obs.sensorLabel = "KINECT";
  obs.range_is_depth = true;
  return obs;
}

}  // namespace

TEST(RawlogWriter, RoundTripThroughTheReader) {
  TempDir dir;
  const Observation3DRangeScan a = sample();
  Observation3DRangeScan b = sample();
  b.range_is_depth = false;
  b.hasIntensityImage = false;
  b.intensityImage.release();
  {
    RawlogWriter w(dir.str("out.rawlog"), "written by a test");
    w.write(a);
    w.write(b);
    w.close();
  }
  RawlogReader reader(dir.str("out.rawlog"));
  const auto ra = reader.next(), rb = reader.next();
  ASSERT_TRUE(ra && rb);
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped().has_value());
  EXPECT_EQ(reader.comment(), "written by a test");
  EXPECT_EQ(ra->points3D_x, a.points3D_x);
  EXPECT_EQ(ra->points3D_z, a.points3D_z);
  EXPECT_EQ(ra->points3D_idxs_x, a.points3D_idxs_x);
  EXPECT_LE((ra->rangeImage - a.rangeImage).cwiseAbs().maxCoeff(), 1e-6f);  // whole millimetres
  EXPECT_EQ(cv::norm(ra->intensityImage, a.intensityImage, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ra->confidenceImage, a.confidenceImage, cv::NORM_INF), 0);
  EXPECT_TRUE(ra->sensorPose.isApprox(a.sensorPose, 1e-12));
  EXPECT_TRUE(ra->relativePoseIntensityWRTDepth.isApprox(a.relativePoseIntensityWRTDepth, 1e-12));
  EXPECT_EQ(ra->cameraParams.fx, a.cameraParams.fx);
  EXPECT_EQ(ra->cameraParams.dist, a.cameraParams.dist);
  EXPECT_EQ(ra->cameraParamsIntensity.fx, 600);
  EXPECT_EQ(ra->maxRange, a.maxRange);
  EXPECT_EQ(ra->stdError, a.stdError);
  EXPECT_EQ(ra->timestamp, a.timestamp);
  EXPECT_EQ(ra->sensorLabel, "KINECT");
  EXPECT_TRUE(ra->range_is_depth);
  EXPECT_FALSE(rb->range_is_depth);
  EXPECT_FALSE(rb->hasIntensityImage);
}

namespace {
/// A rawlog holding just this observation, as the writer writes it.
void writeOne(const Observation3DRangeScan& obs, const std::string& path) {
  RawlogWriter w(path);
  w.write(obs);
  w.close();
}
}  // namespace

// A real MRPT 2.x file read, written and read again gives the same observation.
TEST(RawlogWriter, PixelLabelsAndRangeLayersSurviveARoundTrip) {
  TempDir dir;
  Observation3DRangeScan a = sample();
  a.pixelLabels.emplace(4);
  a.pixelLabels->setSize(48, 64);
  a.pixelLabels->setLabel(0, 0, 31);
  a.pixelLabels->setLabel(47, 0, 1);
  a.pixelLabels->setLabel(0, 63, 2);
  a.pixelLabels->setLabel(20, 30, 0);
  a.pixelLabels->setLabelName(31, "sky");
  a.pixelLabels->setLabelName(0, "");
  RangeImage last = a.rangeImage;
  last(10, 11) = 9.876f;
  a.rangeImageOtherLayers["LAST"] = last;
  a.rangeImageOtherLayers["FIRST"] = a.rangeImage;
  {
    RawlogWriter w(dir.str("labels.rawlog"));
    w.write(a);
    w.close();
  }
  RawlogReader reader(dir.str("labels.rawlog"));
  const auto b = reader.next();
  ASSERT_TRUE(b);
  ASSERT_TRUE(b->hasPixelLabels());
  EXPECT_TRUE(*b->pixelLabels == *a.pixelLabels);
  EXPECT_TRUE(b->pixelLabels->checkLabel(0, 0, 31));
  EXPECT_FALSE(b->pixelLabels->checkLabel(0, 47, 1));  // column-major storage read back row by row
  ASSERT_EQ(b->rangeImageOtherLayers.size(), 2u);
  EXPECT_LE((b->rangeImageOtherLayers.at("LAST") - last).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_NEAR(b->rangeImageOtherLayers.at("LAST")(10, 11), 9.876f, 1e-6f);

  // A layer of another size than the range image would be read back wrong: refused, naming it.
  a.rangeImageOtherLayers["SMALL"] = RangeImage::Constant(4, 4, 1.0f);
  RawlogWriter w(dir.str("bad.rawlog"));
  try {
    w.write(a);
    FAIL() << "a layer of another size was written";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("SMALL"), std::string::npos) << e.what();
  }
}

TEST(RawlogWriter, LabelsBeyondTheBitFieldAreRefused) {
  PixelLabels labels(1);
  labels.setSize(2, 2);
  EXPECT_NO_THROW(labels.setLabel(1, 1, 7));
  EXPECT_THROW(labels.setLabel(1, 1, 8), std::out_of_range);
  EXPECT_THROW(PixelLabels(3), std::invalid_argument);
}

TEST(RawlogWriter, RealMrptFileSurvivesARoundTrip) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  TempDir dir;
  RawlogReader in(path.string());
  const auto original = in.next();
  ASSERT_TRUE(original);
  writeOne(*original, dir.str("copy.rawlog"));
  RawlogReader again(dir.str("copy.rawlog"));
  const auto copy = again.next();
  ASSERT_TRUE(copy);
  EXPECT_EQ(copy->points3D_x, original->points3D_x);
  EXPECT_EQ(copy->points3D_idxs_y, original->points3D_idxs_y);
  EXPECT_EQ(copy->rangeImage, original->rangeImage);
  EXPECT_EQ(cv::norm(copy->intensityImage, original->intensityImage, cv::NORM_INF), 0);
  EXPECT_EQ(copy->timestamp, original->timestamp);
  EXPECT_TRUE(copy->relativePoseIntensityWRTDepth.isApprox(original->relativePoseIntensityWRTDepth, 1e-15));
}

// No MRPT to open what the writer writes, so the nested objects are held to MRPT's own bytes:
// the sensor pose, both cameras, the colour image and the depth-to-colour pose of MRPT 2.x's
// tests_rgbd.rawlog (CPose3D v3, TCamera v4, CImage v9) come out of the writer byte for byte.
TEST(RawlogWriter, NestedObjectsAreByteIdenticalToMrpts) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/tests_rgbd.rawlog");
  const auto mrpt = rangemap::test::readGzipFile(path.string());
  TempDir dir;
  RawlogReader in(path.string());
  const auto original = in.next();
  ASSERT_TRUE(original);
  writeOne(*original, dir.str("copy.rawlog"));
  const auto ours = rangemap::test::readGzipFile(dir.str("copy.rawlog"));
  // (offset, length) of each framed object in MRPT's file, header to end marker.
  const std::vector<std::pair<std::size_t, std::size_t>> spans = {
      {40, 119}, {4986178, 921630}, {5907809, 133}, {5907942, 133}, {5908075, 119}};
  std::size_t from = 0;
  for (const auto& [at, length] : spans) {
    const auto first = mrpt.begin() + long(at), last = first + long(length);
    const auto found = std::search(ours.begin() + long(from), ours.end(), std::boyer_moore_horspool_searcher(first, last));
    ASSERT_NE(found, ours.end()) << "MRPT's object at byte " << at << " is not in the writer's output";
    from = std::size_t(found - ours.begin()) + length;  // and in MRPT's order
  }
}

TEST(RawlogWriter, UnfinishedWritesLeaveTheOldFile) {
  TempDir dir;
  const std::string path = dir.str("keep.rawlog");
  std::ofstream(path) << "old";
  {
    RawlogWriter w(path);
    Observation3DRangeScan bad = sample();
    bad.rangeImage(0, 1) = 100.0f;  // 100 m does not fit in uint16 millimetres
    EXPECT_THROW(w.write(bad), FileError);
  }  // destroyed without close()
  std::ifstream in(path);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), "old");
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(RawlogWriter(dir.str("no/such/dir/x.rawlog")), FileError);
}

namespace {

std::vector<std::uint8_t> plainObject(const Observation3DRangeScan& obs, const TempDir& dir) {
  {
    RawlogWriter w(dir.str("one.rawlog"));
    w.write(obs);
    w.close();
  }
  return rangemap::test::readGzipFile(dir.str("one.rawlog"));
}

void save(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void framed(std::vector<std::uint8_t>& out, const std::string& cls, std::uint8_t version) {
  out.push_back(std::uint8_t(0x80 | cls.size()));
  out.insert(out.end(), cls.begin(), cls.end());
  out.push_back(version);
}

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

}  // namespace

// The same observation stored plain, gzip, zstd, inside a 1.x sensory frame and inside the rare
// single-CRawlog layout: the reader gives the same observation every time.
TEST(RawlogWriter, CompressionsAndContainersAllRead) {
  TempDir dir;
  const Observation3DRangeScan obs = sample();
  const std::vector<std::uint8_t> object = plainObject(obs, dir);
  save(dir.str("plain.rawlog"), object);
  std::vector<std::uint8_t> z(ZSTD_compressBound(object.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), object.data(), object.size(), 3));
  save(dir.str("zstd.rawlog"), z);
  std::vector<std::uint8_t> sf;
  framed(sf, "CSensoryFrame", 2);
  put<std::uint32_t>(sf, 1);
  sf.insert(sf.end(), object.begin(), object.end());
  sf.push_back(0x88);
  save(dir.str("sf.rawlog"), sf);
  std::vector<std::uint8_t> rl;
  framed(rl, "mrpt::obs::CRawlog", 1);
  put<std::uint32_t>(rl, 1);
  rl.insert(rl.end(), object.begin(), object.end());
  framed(rl, "CObservationComment", 1);
  put<std::uint32_t>(rl, 5);
  for (char c : std::string("hello")) rl.push_back(std::uint8_t(c));
  put<std::uint64_t>(rl, 0);
  put<std::uint32_t>(rl, 0);
  rl.push_back(0x88);
  rl.push_back(0x88);
  save(dir.str("crawlog.rawlog"), rl);
  // The same CRawlog with the comment as MRPT up to 2.11.11 writes it (v0: no sensor label).
  std::vector<std::uint8_t> rl0;
  framed(rl0, "mrpt::obs::CRawlog", 1);
  put<std::uint32_t>(rl0, 1);
  rl0.insert(rl0.end(), object.begin(), object.end());
  framed(rl0, "CObservationComment", 0);
  put<std::uint32_t>(rl0, 5);
  for (char c : std::string("hello")) rl0.push_back(std::uint8_t(c));
  put<std::uint64_t>(rl0, 0);
  rl0.push_back(0x88);
  rl0.push_back(0x88);
  save(dir.str("crawlog0.rawlog"), rl0);
  // An odometry observation (v2: pose, label, time, encoders, velocities) before the scan.
  std::vector<std::uint8_t> odo;
  framed(odo, "mrpt::obs::CObservationOdometry", 2);
  framed(odo, "mrpt::poses::CPose2D", 1);
  for (double v : {1.0, 2.0, 0.5}) put(odo, v);
  odo.push_back(0x88);
  put<std::uint32_t>(odo, 0);
  put<std::uint64_t>(odo, 123);
  odo.push_back(1);
  put<std::int32_t>(odo, 10);
  put<std::int32_t>(odo, 11);
  odo.push_back(1);
  for (double v : {0.1, 0.0, 0.2}) put(odo, v);
  odo.push_back(0x88);
  odo.insert(odo.end(), object.begin(), object.end());
  save(dir.str("odo.rawlog"), odo);
  // An MRPT 2.x action collection with one odometry action (CActionRobotMovement2D v7), then the scan.
  std::vector<std::uint8_t> act;
  framed(act, "mrpt::obs::CActionCollection", 0);
  put<std::uint32_t>(act, 1);
  framed(act, "mrpt::obs::CActionRobotMovement2D", 7);
  put<std::int32_t>(act, 0);  // emOdometry
  framed(act, "mrpt::poses::CPose2D", 1);
  for (double v : {0.1, 0.0, 0.01}) put(act, v);
  act.push_back(0x88);
  put<std::int32_t>(act, 0);                       // Gaussian model
  for (int k = 0; k < 6; ++k) put(act, 0.01f);     // a1..a4, minStdXY, minStdPHI
  put<std::uint32_t>(act, 300);                    // particles
  for (int k = 0; k < 6; ++k) put(act, 0.001f);    // Thrun alfas and additional std
  act.push_back(1);                                // hasVelocities
  for (double v : {0.5, 0.0, 0.1}) put(act, v);
  act.push_back(0);                                // no encoders: no ticks in v7
  put<std::uint64_t>(act, 42);
  act.push_back(0x88);
  act.push_back(0x88);
  act.insert(act.end(), object.begin(), object.end());
  save(dir.str("act.rawlog"), act);
  for (const char* name : {"one.rawlog", "plain.rawlog", "zstd.rawlog", "sf.rawlog", "crawlog.rawlog", "crawlog0.rawlog", "odo.rawlog",
                           "act.rawlog"}) {
    RawlogReader reader(dir.str(name));
    const auto read = reader.next();
    ASSERT_TRUE(read) << name;
    EXPECT_EQ(read->points3D_x, obs.points3D_x) << name;
    EXPECT_EQ(read->sensorLabel, "KINECT") << name;
    EXPECT_FALSE(reader.next()) << name;
    EXPECT_FALSE(reader.stopped().has_value()) << name;
  }
  for (const char* name : {"crawlog.rawlog", "crawlog0.rawlog"}) {
    RawlogReader r(dir.str(name));
    while (r.next()) {
    }
    EXPECT_EQ(r.comment(), "hello") << name;
  }
  RawlogReader o(dir.str("odo.rawlog"));
  while (o.next()) {
  }
  EXPECT_EQ(o.skipped().at("CObservationOdometry"), 1u);
}

// MRPT 2.5.8 as the reference for planar logs and LiDAR packets: the simplemaps and the 2D laser
// rawlogs with odometry it reads and writes, and its Velodyne packets-to-points geometry. Pose means, scans, their points and dead-reckoned odometry
// from rangemap's readers are compared with what MRPT itself makes of the same bytes.
#include "MrptDeadReckoning.h"

#include <TestData.h>
#include <rangemap/observation/io/RawlogReader.h>
#include <rangemap/observation/io/SimplemapReader.h>

#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CActionRobotMovement3D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/maps/CColouredPointsMap.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CWeightedPointsMap.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/poses/CPose3DPDFGaussianInf.h>
#include <mrpt/poses/CPose3DPDFParticles.h>
#include <mrpt/poses/CPose3DPDFSOG.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/serialization/CArchive.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <type_traits>
#include <string>
#include <vector>

using namespace rangemap;
using rangemap::test::TempDir;

namespace {

using Scan2D = std::shared_ptr<Observation2DRangeScan>;

void expectSamePose(const mrpt::poses::CPose3D& m, const Pose3D& p, double tol) {
  EXPECT_NEAR(m.x(), p.x(), tol);
  EXPECT_NEAR(m.y(), p.y(), tol);
  EXPECT_NEAR(m.z(), p.z(), tol);
  const Eigen::Matrix3d R = m.getRotationMatrix().asEigen();
  EXPECT_LT((R - p.rotation()).cwiseAbs().maxCoeff(), tol);
}

void expectSameScan(const mrpt::obs::CObservation2DRangeScan& m, const Observation2DRangeScan& s) {
  ASSERT_EQ(m.getScanSize(), s.getScanSize());
  EXPECT_FLOAT_EQ(m.aperture, s.aperture);
  EXPECT_EQ(m.rightToLeft, s.rightToLeft);
  EXPECT_FLOAT_EQ(m.maxRange, s.maxRange);
  EXPECT_FLOAT_EQ(m.stdError, s.stdError);
  EXPECT_FLOAT_EQ(m.beamAperture, s.beamAperture);
  EXPECT_EQ(m.timestamp.time_since_epoch().count(), std::int64_t(s.timestamp));
  EXPECT_EQ(m.sensorLabel, s.sensorLabel);
  expectSamePose(m.sensorPose, s.sensorPose, 1e-6);
  for (std::size_t i = 0; i < s.getScanSize(); ++i) {
    EXPECT_EQ(m.getScanRange(i), s.scan[i]) << "ray " << i;
    EXPECT_EQ(m.getScanRangeValidity(i), s.validRange[i] != 0) << "ray " << i;
  }
  ASSERT_EQ(m.hasIntensity(), s.hasIntensity());
  for (std::size_t i = 0; m.hasIntensity() && i < s.getScanSize(); ++i) EXPECT_EQ(m.getScanIntensity(i), s.intensity[i]);
}

/// MRPT's points of a scan at a robot pose (CSimplePointsMap without its 2 cm decimation)
/// against rangemap's: robotPose ⊕ sensorPose ⊕ p of toRangeScan3D's valid points.
void expectSamePoints(const mrpt::obs::CObservation2DRangeScan& m, const mrpt::poses::CPose3D& robot,
                      const Observation2DRangeScan& s, const Pose3D& robotPose) {
  mrpt::maps::CSimplePointsMap points;
  points.insertionOptions.minDistBetweenLaserPoints = 0;
  points.loadFromRangeScan(m, robot);
  const Observation3DRangeScan s3 = s.toRangeScan3D();
  const Pose3D T = robotPose + s.sensorPose;
  std::size_t k = 0;
  for (std::size_t i = 0; i < s3.points3D_x.size(); ++i) {
    const Eigen::Vector3d p(s3.points3D_x[i], s3.points3D_y[i], s3.points3D_z[i]);
    if (p.isZero()) continue;
    ASSERT_LT(k, points.size());
    const Eigen::Vector3d w = T.composePoint(p);
    float x, y, z;
    points.getPoint(k++, x, y, z);
    EXPECT_NEAR(w.x(), x, 1e-5);
    EXPECT_NEAR(w.y(), y, 1e-5);
    EXPECT_NEAR(w.z(), z, 1e-5);
  }
  EXPECT_EQ(k, points.size());
}

Scan2D only2DScan(const std::vector<io::RawlogObservation>& observations) {
  EXPECT_EQ(observations.size(), 1u);
  return observations.empty() ? nullptr : std::get<Scan2D>(observations[0]);
}

}  // namespace

// The legacy-framed simplemap of MRPT's localization demo (pre-0.9 classes, 2D pose PDFs).
TEST(MrptPlanar, SimplemapKeyframesPosesScansAndPointsMatchMrpt258) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/localization_demo.simplemap.gz");
  mrpt::maps::CSimpleMap reference;
  ASSERT_TRUE(reference.loadFromFile(path.string()));
  io::SimplemapReader reader(path.string());
  ASSERT_EQ(reader.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    const auto kf = reader.next();
    ASSERT_TRUE(kf) << "keyframe " << k;
    const auto& [pdf, sf] = reference.getAsPair(k);
    const mrpt::poses::CPose3D mean = pdf->getMeanVal();
    expectSamePose(mean, kf->robotPose, 1e-6);
    const Scan2D scan = only2DScan(kf->observations);
    const auto ref = sf->getObservationByClass<mrpt::obs::CObservation2DRangeScan>();
    ASSERT_TRUE(scan && ref);
    expectSameScan(*ref, *scan);
    expectSamePoints(*ref, mean, *scan, kf->robotPose);
  }
  EXPECT_FALSE(reader.next());
  EXPECT_FALSE(reader.stopped());
}

// A simplemap MRPT 2.5.8 writes (v1, gzip, namespaced classes) with every 3D pose PDF class its
// SLAM tools use; rangemap's means are MRPT's getMean, particles and sums of Gaussians included.
TEST(MrptPlanar, SimplemapPosePdfMeansMatchMrpt258) {
  TempDir dir;
  mrpt::maps::CSimpleMap written;
  auto scanSF = [](int seed) {
    auto scan = mrpt::obs::CObservation2DRangeScan::Create();
    scan->aperture = 1.5f;
    scan->rightToLeft = seed % 2 == 0;
    scan->maxRange = 30;
    scan->sensorPose = mrpt::poses::CPose3D(0.1, -0.2, 0.3, 0.05, 0.0, 0.0);
    scan->resizeScan(11);
    scan->setScanHasIntensity(true);
    for (int i = 0; i < 11; ++i) {
      scan->setScanRange(i, 1.0f + 0.1f * float(i + seed));
      scan->setScanRangeValidity(i, i != 3);
      scan->setScanIntensity(i, 100 + i);
    }
    auto sf = mrpt::obs::CSensoryFrame::Create();
    sf->insert(scan);
    return sf;
  };
  const mrpt::poses::CPose3D a(1, 2, 3, 0.1, 0.2, 0.3), b(4, 5, 6, 0.4, 0.5, 0.6);
  mrpt::poses::CPose3DPDFParticles particles(2);
  particles.m_particles[0].d = a.asTPose();
  particles.m_particles[0].log_w = -0.5;
  particles.m_particles[1].d = b.asTPose();
  particles.m_particles[1].log_w = -1.5;
  mrpt::poses::CPose3DPDFSOG sog(2);
  auto mode = sog.begin();
  mode->val.mean = a;
  mode->log_w = -2.0;
  (++mode)->val.mean = b;
  mode->log_w = -0.25;
  written.insert(mrpt::poses::CPose3DPDFGaussian(a), *scanSF(0));
  written.insert(particles, *scanSF(1));
  written.insert(sog, *scanSF(2));
  written.insert(mrpt::poses::CPose3DPDFGaussianInf(b), *scanSF(3));
  ASSERT_TRUE(written.saveToFile(dir.str("probe.simplemap")));
  io::SimplemapReader reader(dir.str("probe.simplemap"));
  ASSERT_EQ(reader.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const auto kf = reader.next();
    ASSERT_TRUE(kf);
    const auto& [pdf, sf] = written.getAsPair(k);
    expectSamePose(pdf->getMeanVal(), kf->robotPose, 1e-9);
    const Scan2D scan = only2DScan(kf->observations);
    ASSERT_TRUE(scan);
    expectSameScan(*sf->getObservationByClass<mrpt::obs::CObservation2DRangeScan>(), *scan);
  }
  // MRPT's probe values for the particles (mrpt-reference-2 §9.3).
  io::SimplemapReader again(dir.str("probe.simplemap"));
  again.next();
  const Pose3D p = again.next()->robotPose;
  EXPECT_NEAR(p.x(), 1.8068, 1e-4);
  EXPECT_NEAR(p.yaw() * 180 / M_PI, 9.60, 0.01);
  EXPECT_NEAR(p.roll() * 180 / M_PI, 21.06, 0.01);
}

namespace {

void expectSameDeadReckoning(const std::string& path) {
  const test::MrptDeadReckoning reference = test::readDeadReckoningWithMrpt(path);
  ASSERT_GT(reference.scans.size(), 0u);
  io::RawlogReader reader(path);
  for (std::size_t k = 0; k < reference.scans.size(); ++k) {
    const auto e = reader.nextEntry();
    ASSERT_TRUE(e) << "scan " << k;
    const Scan2D scan = std::get<Scan2D>(e->observation);
    expectSameScan(*reference.scans[k], *scan);
    const Pose3D odometry = e->odometry.value_or(Pose3D());
    expectSamePose(reference.poses[k], odometry, 1e-9);
    expectSamePoints(*reference.scans[k], reference.poses[k], *scan, odometry);
  }
  EXPECT_FALSE(reader.nextEntry());
  EXPECT_FALSE(reader.stopped());
  EXPECT_EQ(reader.skipped().at("CActionRobotMovement2D"), reference.actions);
}

}  // namespace

// 225 real 2D scans of a university building with 224 odometry actions (MRPT 1.x classes).
TEST(MrptPlanar, SenaRawlogScansAndOdometryMatchMrpt258) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/2006-01ENE-21-SENA_Telecom_Faculty_one_loop_only.rawlog");
  expectSameDeadReckoning(path.string());
}

TEST(MrptPlanar, LocalizationDemoRawlogScansAndOdometryMatchMrpt258) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/localization_demo.rawlog");
  expectSameDeadReckoning(path.string());
}

// A rawlog MRPT 2.5.8 writes with 3D and 2D (v7, velocities and encoders) actions, a
// scan-matching action carrying its PDF, and absolute odometry observations.
TEST(MrptPlanar, OdometryClassesMrpt258WritesAreComposed) {
  TempDir dir;
  const std::string path = dir.str("odometry.rawlog");
  const mrpt::poses::CPose3D inc3d(0.5, 0.1, 0.05, 0.2, 0.01, -0.02);
  const mrpt::poses::CPose2D inc2d(0.3, -0.1, 0.4), matched(0.2, 0.05, -0.1);
  const mrpt::poses::CPose2D odo1(10, 5, 1.0), odo2(10.5, 5.2, 1.3);
  auto scan = mrpt::obs::CObservation2DRangeScan::Create();
  scan->resizeScan(5);
  for (int i = 0; i < 5; ++i) scan->setScanRange(i, 2.0f), scan->setScanRangeValidity(i, true);
  {
    mrpt::io::CFileGZOutputStream out(path);
    auto ar = mrpt::serialization::archiveFrom(out);
    mrpt::obs::CActionCollection ac1;
    mrpt::obs::CActionRobotMovement3D m3;
    m3.poseChange.mean = inc3d;
    ac1.insert(m3);
    mrpt::obs::CActionRobotMovement2D m2;
    mrpt::obs::CActionRobotMovement2D::TMotionModelOptions opts;
    m2.computeFromOdometry(inc2d, opts);
    m2.hasVelocities = true;
    m2.velocityLocal = mrpt::math::TTwist2D(0.3, 0, 0.1);
    m2.hasEncodersInfo = true;
    m2.encoderLeftTicks = 11;
    m2.encoderRightTicks = -12;
    ac1.insert(m2);
    mrpt::obs::CSensoryFrame sf;
    sf.insert(scan);
    ar << ac1 << sf;
    mrpt::obs::CActionCollection ac2;
    mrpt::obs::CActionRobotMovement2D sm;
    sm.estimationMethod = mrpt::obs::CActionRobotMovement2D::emScan2DMatching;
    sm.poseChange = mrpt::poses::CPosePDFGaussian::Create(matched);
    ac2.insert(sm);
    ar << ac2 << sf;
    // Observations-only part: absolute odometry between the scans.
    auto o1 = mrpt::obs::CObservationOdometry::Create();
    o1->odometry = odo1;
    auto o2 = mrpt::obs::CObservationOdometry::Create();
    o2->odometry = odo2;
    ar << *o1 << *scan << *o2 << *scan;
  }
  io::RawlogReader reader(path);
  const mrpt::poses::CPose3D after1 = inc3d + mrpt::poses::CPose3D(inc2d);
  const mrpt::poses::CPose3D after2 = after1 + mrpt::poses::CPose3D(matched);
  const mrpt::poses::CPose3D after3 = after2 + mrpt::poses::CPose3D(odo2 - odo1);
  for (const auto& expected : {after1, after2, after2, after3}) {
    const auto e = reader.nextEntry();
    ASSERT_TRUE(e && e->odometry);
    expectSamePose(expected, *e->odometry, 1e-9);
  }
  EXPECT_FALSE(reader.nextEntry());
  EXPECT_FALSE(reader.stopped()) << reader.stopped()->message;
}

// The VLP-16 scan MRPT ships: with MRPT's first-16-slots rule rangemap's points are MRPT's, point
// for point; with every return (the default) there are about twice as many, and the points MRPT
// keeps are among them in the same order.
TEST(MrptPlanar, VelodynePointsMatchMrpt258OnTheReturnsItKeeps) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test_velodyne_VLP16.rawlog");
  mrpt::io::CFileGZInputStream in(path.string());
  auto ar = mrpt::serialization::archiveFrom(in);
  auto reference = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(ar.ReadObject());
  ASSERT_TRUE(reference);
  reference->generatePointCloud();
  const auto& ref = reference->point_cloud;
  ASSERT_EQ(ref.size(), 11305u);

  io::RawlogReader reader(path.string());
  const auto e = reader.nextEntry();
  ASSERT_TRUE(e);
  const auto scan = std::get<std::shared_ptr<ObservationVelodyneScan>>(e->observation);
  EXPECT_EQ(scan->scan_packets.size(), 75u);
  EXPECT_EQ(scan->calibration.size(), 16u);
  EXPECT_TRUE(scan->has_satellite_timestamp);
  EXPECT_EQ(scan->sensorLabel, "Velodyne1_SCAN");
  expectSamePose(reference->sensorPose, scan->sensorPose, 1e-12);
  VelodynePointCloudOptions mrpt_rule;
  mrpt_rule.every_return = false;
  const VelodynePoints ours = scan->generatePointCloud(mrpt_rule);
  ASSERT_EQ(ours.size(), ref.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    differing += ours.x[i] != ref.x[i] || ours.y[i] != ref.y[i] || ours.z[i] != ref.z[i] ||
                 ours.intensity[i] != ref.intensity[i] || ours.laser_id[i] != ref.laser_id[i];
  }
  EXPECT_EQ(differing, 0u) << "of " << ref.size() << " points";

  const VelodynePoints all = scan->generatePointCloud();
  EXPECT_EQ(all.size(), 22591u);
  std::size_t k = 0;  // MRPT's points are a subsequence of every return's
  for (std::size_t i = 0; i < all.size() && k < ref.size(); ++i) {
    k += all.x[i] == ref.x[k] && all.y[i] == ref.y[k] && all.z[i] == ref.z[k] && all.laser_id[i] == ref.laser_id[k];
  }
  EXPECT_EQ(k, ref.size());
  EXPECT_EQ(scan->toRangeScan3D().points3D_x.size(), all.size());
}

namespace {

template <class Map>
mrpt::obs::CObservationPointCloud::Ptr cloudObservation(const std::string& label) {
  auto obs = mrpt::obs::CObservationPointCloud::Create();
  obs->sensorLabel = label;
  obs->timestamp = mrpt::Clock::fromDouble(1700000000.25);
  obs->sensorPose = mrpt::poses::CPose3D(0.1, 0.2, 1.0, 0.3, 0.0, 0.0);
  auto map = Map::Create();
  for (int i = 0; i < 5; ++i) {
    if constexpr (std::is_same_v<Map, mrpt::maps::CColouredPointsMap>) {
      map->insertPointRGB(float(i), 2.0f * float(i), -1.0f, 0.1f * float(i), 0.5f, 1.0f);
    } else {
      map->insertPoint(float(i), 2.0f * float(i), -1.0f);
    }
    if constexpr (std::is_same_v<Map, mrpt::maps::CPointsMapXYZI>) map->setPointIntensity(std::size_t(i), 0.2f * float(i));
  }
  obs->pointcloud = map;
  return obs;
}

void expectSameCloud(const mrpt::obs::CObservationPointCloud& m, const Observation3DRangeScan& o) {
  EXPECT_EQ(m.sensorLabel, o.sensorLabel);
  EXPECT_EQ(m.timestamp.time_since_epoch().count(), std::int64_t(o.timestamp));
  expectSamePose(m.sensorPose, o.sensorPose, 1e-12);
  ASSERT_EQ(m.pointcloud->size(), o.points3D_x.size());
  for (std::size_t i = 0; i < o.points3D_x.size(); ++i) {
    float x, y, z;
    m.pointcloud->getPoint(i, x, y, z);
    EXPECT_EQ(x, o.points3D_x[i]);
    EXPECT_EQ(y, o.points3D_y[i]);
    EXPECT_EQ(z, o.points3D_z[i]);
  }
}

}  // namespace

// CObservationPointCloud as MRPT 2.5.8 writes it, with each points-map class it embeds and with
// a KITTI .bin beside the rawlog: the points, intensities, colours and sensor pose arrive.
TEST(MrptPlanar, PointCloudObservationsMrpt258WritesAreRead) {
  TempDir dir;
  const std::string path = dir.str("clouds.rawlog");
  auto simple = cloudObservation<mrpt::maps::CSimplePointsMap>("simple");
  auto xyzi = cloudObservation<mrpt::maps::CPointsMapXYZI>("xyzi");
  auto colour = cloudObservation<mrpt::maps::CColouredPointsMap>("colour");
  auto weighted = cloudObservation<mrpt::maps::CWeightedPointsMap>("weighted");
  std::filesystem::create_directories(dir.str("clouds_Images"));
  {
    // A KITTI .bin file of 3 points beside the rawlog, in its images folder.
    std::ofstream bin(dir.str("clouds_Images/scan.bin"), std::ios::binary);
    const float v[12] = {1, 2, 3, 0.5f, 4, 5, 6, 0.25f, 7, 8, 9, 1.0f};
    bin.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  auto external = mrpt::obs::CObservationPointCloud::Create();
  external->sensorLabel = "kitti";
  external->setAsExternalStorage("scan.bin", mrpt::obs::CObservationPointCloud::ExternalStorageFormat::KittiBinFile);
  {
    mrpt::io::CFileGZOutputStream out(path);
    auto ar = mrpt::serialization::archiveFrom(out);
    ar << *simple << *xyzi << *colour << *weighted << *external;
  }
  io::RawlogReader reader(path);
  std::vector<std::shared_ptr<Observation3DRangeScan>> read;
  while (auto e = reader.nextEntry()) read.push_back(std::get<std::shared_ptr<Observation3DRangeScan>>(e->observation));
  ASSERT_FALSE(reader.stopped()) << reader.stopped()->message;
  ASSERT_EQ(read.size(), 5u);
  expectSameCloud(*simple, *read[0]);
  expectSameCloud(*xyzi, *read[1]);
  expectSameCloud(*colour, *read[2]);
  expectSameCloud(*weighted, *read[3]);
  ASSERT_EQ(read[1]->points3D_intensity.size(), 5u);
  EXPECT_FLOAT_EQ(read[1]->points3D_intensity[3], 0.6f);
  ASSERT_EQ(read[2]->points3D_rgb.size(), 5u);
  EXPECT_EQ(read[2]->points3D_rgb[2].r, 51);  // 0.2 of 255
  EXPECT_EQ(read[2]->points3D_rgb[2].b, 255);
  ASSERT_EQ(read[4]->points3D_x.size(), 3u);
  EXPECT_EQ(read[4]->points3D_z[2], 9.0f);
  EXPECT_EQ(read[4]->points3D_intensity[1], 0.25f);
}

namespace {

void expectSameRotatingScan(const mrpt::obs::CObservationRotatingScan& m, const ObservationRotatingScan& o) {
  EXPECT_EQ(m.rowCount, o.rowCount);
  EXPECT_EQ(m.columnCount, o.columnCount);
  EXPECT_EQ(m.rangeResolution, o.rangeResolution);
  EXPECT_EQ(m.startAzimuth, o.startAzimuth);
  EXPECT_EQ(m.azimuthSpan, o.azimuthSpan);
  EXPECT_EQ(m.lidarModel, o.lidarModel);
  EXPECT_EQ(m.maxRange, o.maxRange);
  EXPECT_EQ(m.timestamp.time_since_epoch().count(), std::int64_t(o.timestamp));
  expectSamePose(m.sensorPose, o.sensorPose, 1e-12);
  ASSERT_EQ(m.rangeImage.rows(), o.rangeImage.rows());
  ASSERT_EQ(m.rangeImage.cols(), o.rangeImage.cols());
  std::size_t differing = 0;
  for (int r = 0; r < int(o.rangeImage.rows()); ++r) {
    for (int c = 0; c < int(o.rangeImage.cols()); ++c) differing += m.rangeImage(r, c) != o.rangeImage(r, c);
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(std::size_t(m.intensityImage.size()), std::size_t(o.intensityImage.size()));
}

std::shared_ptr<ObservationRotatingScan> firstRotatingScan(const std::string& path) {
  io::RawlogReader reader(path);
  const auto e = reader.nextEntry();
  EXPECT_TRUE(e) << (reader.stopped() ? reader.stopped()->message : "");
  return e ? std::get<std::shared_ptr<ObservationRotatingScan>>(e->observation) : nullptr;
}

}  // namespace

// MRPT's planar rotating scan (layout A, what 2.5.8 writes): MRPT's own reading of it, and
// MRPT's fromScan2D of the 2D scan it was made from, are rangemap's reading of it.
TEST(MrptPlanar, RotatingScanOfAPlanarScanMatchesMrpt258) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/rot_scan_2d.rawlog");
  RANGEMAP_REQUIRE_SHARED_DATA(laser, "mrpt/localization_demo.rawlog");
  mrpt::io::CFileGZInputStream in(path.string());
  auto ar = mrpt::serialization::archiveFrom(in);
  const auto reference = std::dynamic_pointer_cast<mrpt::obs::CObservationRotatingScan>(ar.ReadObject());
  ASSERT_TRUE(reference);
  const auto ours = firstRotatingScan(path.string());
  ASSERT_TRUE(ours);
  expectSameRotatingScan(*reference, *ours);
  const test::MrptDeadReckoning log = test::readDeadReckoningWithMrpt(laser.string());
  mrpt::obs::CObservationRotatingScan from_scan;
  from_scan.fromScan2D(*log.scans.at(0));
  expectSameRotatingScan(from_scan, *ours);
  // Its points are the 2D scan's, up to the centimetre range units and fromScan2D's column step
  // (aperture/N against the scan's aperture/(N−1): up to aperture/N at the last column).
  ASSERT_TRUE(ours->canProject());
  const Observation3DRangeScan points = ours->toRangeScan3D();
  const auto& scan = *log.scans[0];
  std::size_t compared = 0;
  for (std::size_t i = 0; i < scan.getScanSize(); ++i) {
    if (ours->rangeImage(0, Eigen::Index(i)) == 0) continue;
    const double a = scan.getScanAngle(i), r = scan.getScanRange(i);
    const Eigen::Vector2d p(points.points3D_x[i], points.points3D_y[i]), q(r * std::cos(a), r * std::sin(a));
    EXPECT_LT((p - q).norm(), 0.005 + r * scan.aperture / double(scan.getScanSize())) << "column " << i;
    ++compared;
  }
  EXPECT_EQ(compared, 359u);
}

// Layout B (MRPT >= 2.11.4: a storage byte, organised points at the end; the same version number)
// made from the sample's bytes: its organised points are what it projects to.
TEST(MrptPlanar, RotatingScanLayoutBIsToldApartAndProjectsItsOrganisedPoints) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/rot_scan_2d.rawlog");
  std::vector<std::uint8_t> bytes = test::readGzipFile(path.string());
  ASSERT_EQ(bytes.size(), 1271u);
  bytes.insert(bytes.begin() + 177, std::uint8_t{0});  // in-memory storage
  std::vector<std::uint8_t> points = {0x69, 0x01, 0x01, 0x00};  // 361 x 1
  for (int c = 0; c < 361; ++c) {
    const float xyz[3] = {float(c), -float(c), 0.5f};
    const auto* b = reinterpret_cast<const std::uint8_t*>(xyz);
    points.insert(points.end(), b, b + 12);
  }
  bytes.insert(bytes.end() - 1, points.begin(), points.end());  // before the end marker
  TempDir dir;
  test::writeFileBytes(dir.str("layout_b.rawlog"), bytes);
  const auto b = firstRotatingScan(dir.str("layout_b.rawlog"));
  ASSERT_TRUE(b);
  ASSERT_EQ(b->organizedPoints.rows(), 361);
  const Observation3DRangeScan projected = b->toRangeScan3D();
  EXPECT_EQ(projected.points3D_x[5], 5.0f);
  EXPECT_EQ(projected.points3D_y[5], -5.0f);
  EXPECT_EQ(projected.points3D_z[5], 0.5f);
}

// A multi-ring sweep without organised points (MRPT 2.5.8's fromVelodyne) is read but cannot
// be placed: its rings' elevations are not stored.
TEST(MrptPlanar, RotatingScanOfSeveralRingsWithoutPointsCannotBeProjected) {
  RANGEMAP_REQUIRE_SHARED_DATA(path, "mrpt/test_velodyne_VLP16.rawlog");
  mrpt::io::CFileGZInputStream in(path.string());
  auto ar = mrpt::serialization::archiveFrom(in);
  const auto velodyne = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(ar.ReadObject());
  ASSERT_TRUE(velodyne);
  mrpt::obs::CObservationRotatingScan sweep;
  sweep.fromVelodyne(*velodyne);
  TempDir dir;
  {
    mrpt::io::CFileGZOutputStream out(dir.str("sweep.rawlog"));
    auto oar = mrpt::serialization::archiveFrom(out);
    oar << sweep;
  }
  const auto ours = firstRotatingScan(dir.str("sweep.rawlog"));
  ASSERT_TRUE(ours);
  expectSameRotatingScan(sweep, *ours);
  EXPECT_EQ(ours->rowCount, 16);
  EXPECT_FALSE(ours->canProject());
  EXPECT_THROW(ours->toRangeScan3D(), std::logic_error);
}

// Rays without a return as free space: MRPT 2.5.8's COccupancyGridMap2D (considerInvalidRangesAsFreeSpace,
// its default) clears each of them out to half the range of the last valid ray before it, or
// to maxDistanceInsertion. Along the middle ray of each run of invalid rays (far enough from the
// valid ones that their beams do not reach it) the grid's free cells end where rangemap's free
// ray does, to within the cells MRPT's end-exclusive walk and its rounding take. (MRPT's grid
// only checks the lengths: it is a 2D map with a walk of its own, not a tree to compare.)
TEST(MrptPlanar, FreeRaysOfInvalidRaysEndWhereMrptsGridStopsClearing) {
  struct Case {
    bool right_to_left;
    float max_distance;
    std::vector<std::pair<int, int>> invalid;  // runs of rays without a return, inclusive
  };
  const std::vector<Case> cases = {{true, 15.0f, {{0, 20}, {60, 80}, {120, 150}}},
                                   {false, 15.0f, {{30, 50}, {100, 130}}},
                                   {true, 4.0f, {{0, 25}, {70, 95}}},
                                   {true, 10.0f, {{0, 180}}}};
  constexpr double kResolution = 0.05;
  std::size_t rays_checked = 0;
  for (const Case& c : cases) {
    mrpt::obs::CObservation2DRangeScan m;
    m.aperture = float(M_PI);
    m.rightToLeft = c.right_to_left;
    m.maxRange = 80.0f;
    m.resizeScan(181);
    for (int i = 0; i < 181; ++i) {
      m.setScanRange(std::size_t(i), 2.0f + 0.045f * float((i * 37) % 100));  // 2 to 6.5 m
      bool valid = true;
      for (const auto& [a, b] : c.invalid) valid = valid && !(i >= a && i <= b);
      m.setScanRangeValidity(std::size_t(i), valid);
    }
    mrpt::maps::COccupancyGridMap2D grid(-35, 35, -35, 35, float(kResolution));
    grid.insertionOptions.maxDistanceInsertion = c.max_distance;
    ASSERT_TRUE(grid.insertObservation(m, mrpt::poses::CPose3D()));

    Observation2DRangeScan ours;
    ours.aperture = m.aperture;
    ours.rightToLeft = m.rightToLeft;
    ours.maxRange = m.maxRange;
    ours.resizeScan(181);
    for (std::size_t i = 0; i < 181; ++i) ours.scan[i] = m.getScanRange(i), ours.validRange[i] = m.getScanRangeValidity(i);
    const std::vector<float> lengths = ours.freeRayLengths({true, c.max_distance});
    for (const auto& [a, b] : c.invalid) {
      const std::size_t mid = std::size_t(a + b) / 2;
      const double angle = ours.getScanAngle(mid);
      // MRPT walks a ray in fixed point, drifting up to a cell off the line on long rays: a
      // cell beside the line counts too.
      const double nx = -std::sin(angle) * kResolution, ny = std::cos(angle) * kResolution;
      double last_free = 0;
      for (double r = 0.01; r < 34.0; r += 0.01) {
        const double x = r * std::cos(angle), y = r * std::sin(angle);
        for (const double side : {-1.0, 0.0, 1.0}) {
          if (grid.getPos(float(x + side * nx), float(y + side * ny)) > 0.5f) last_free = r;
        }
      }
      EXPECT_NEAR(last_free, lengths[mid], 2.5 * kResolution) << "ray " << mid << ", runs from ray " << a;
      EXPECT_GT(lengths[mid], 0.5f);
      ++rays_checked;
    }
  }
  EXPECT_EQ(rays_checked, 8u);
}

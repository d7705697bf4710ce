#include <ObservationFixtures.h>

#include <KernelLevelGuard.h>

#include <rangemap/observation/DepthProjection.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <thread>

using namespace rangemap;
using rangemap::test::makeCamera;
using rangemap::test::makeObservation;

namespace {

const TCamera kCam = makeCamera(8, 6, 500.0, 400.0, 3.5, 2.25);

float handRange(int r, int c) { return 1.0f + 0.25f * static_cast<float>(r) + 0.125f * static_cast<float>(c); }

}  // namespace

// Seed formula 1 (range_is_depth = true): x = D, y = (cx − c)·x/fx, z = (cy − r)·x/fy.
TEST(Projection, DepthModeMatchesSeedFormula) {
  auto obs = makeObservation(kCam, true, handRange);
  obs.project3DPointsFromDepthImage(false);
  ASSERT_TRUE(obs.hasPoints3D);
  ASSERT_EQ(obs.points3D_x.size(), 48u);
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    const int r = obs.points3D_idxs_y[i], c = obs.points3D_idxs_x[i];
    const double D = handRange(r, c);
    EXPECT_FLOAT_EQ(obs.points3D_x[i], static_cast<float>(D));
    EXPECT_NEAR(obs.points3D_y[i], (kCam.cx - c) * D / kCam.fx, 1e-6);
    EXPECT_NEAR(obs.points3D_z[i], (kCam.cy - r) * D / kCam.fy, 1e-6);
  }
  // A hand-checked pixel: (r, c) = (5, 7), D = 1 + 1.25 + 0.875 = 3.125.
  EXPECT_FLOAT_EQ(obs.points3D_x.back(), 3.125f);
  EXPECT_NEAR(obs.points3D_y.back(), (3.5 - 7) * 3.125 / 500.0, 1e-7);   // −0.021875
  EXPECT_NEAR(obs.points3D_z.back(), (2.25 - 5) * 3.125 / 400.0, 1e-7);  // −0.021484375
}

// Seed formula 2 (range_is_depth = false): Ky = (cx − c)/fx, Kz = (cy − r)/fy,
// x = D/√(1 + Ky² + Kz²), y = Ky·x, z = Kz·x.
TEST(Projection, RangeModeMatchesSeedFormula) {
  auto obs = makeObservation(kCam, false, handRange);
  obs.project3DPointsFromDepthImage(true);
  ASSERT_EQ(obs.points3D_x.size(), 48u);
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    const int r = obs.points3D_idxs_y[i], c = obs.points3D_idxs_x[i];
    const double D = handRange(r, c);
    const double Ky = (kCam.cx - c) / kCam.fx, Kz = (kCam.cy - r) / kCam.fy;
    const double x = D / std::sqrt(1 + Ky * Ky + Kz * Kz);
    EXPECT_NEAR(obs.points3D_x[i], x, 1e-6);
    EXPECT_NEAR(obs.points3D_y[i], Ky * x, 1e-6);
    EXPECT_NEAR(obs.points3D_z[i], Kz * x, 1e-6);
  }
}

TEST(Projection, FlatWallGivesConstantXInDepthMode) {
  const TCamera cam = makeCamera(640, 480, 525, 525, 319.5, 239.5);
  auto obs = makeObservation(cam, true, [](int, int) { return 2.5f; });
  obs.project3DPointsFromDepthImage();
  ASSERT_EQ(obs.points3D_x.size(), 640u * 480u);
  for (float x : obs.points3D_x) ASSERT_EQ(x, 2.5f);
  // The wall spans the field of view: y from +cx/fx·D to −(W−1−cx)/fx·D.
  EXPECT_NEAR(obs.points3D_y.front(), 319.5 / 525 * 2.5, 1e-5);
  EXPECT_NEAR(obs.points3D_y.back(), -319.5 / 525 * 2.5, 1e-5);
}

TEST(Projection, SphereGivesConstantRangeInRangeMode) {
  const TCamera cam = makeCamera(176, 144, 220, 220, 87.5, 71.5);
  auto obs = makeObservation(cam, false, [](int, int) { return 3.0f; });
  obs.project3DPointsFromDepthImage();
  ASSERT_EQ(obs.points3D_x.size(), 176u * 144u);
  for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
    const double n = std::sqrt(double(obs.points3D_x[i]) * obs.points3D_x[i] +
                               double(obs.points3D_y[i]) * obs.points3D_y[i] +
                               double(obs.points3D_z[i]) * obs.points3D_z[i]);
    ASSERT_NEAR(n, 3.0, 2e-6) << "point " << i;
  }
}

TEST(Projection, InvalidPixelsAreSkippedAndTheCloudIsCompactedRowMajor) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const TCamera cam = makeCamera(4, 3, 100, 100, 1.5, 1);
  const float values[3][4] = {{1, 0, -1, nan}, {inf, 2, -inf, 0}, {3, 0.5f, 0, 4}};
  auto obs = makeObservation(cam, true, [&](int r, int c) { return values[r][c]; });
  for (bool lut : {true, false}) {
    obs.project3DPointsFromDepthImage(lut);
    ASSERT_EQ(obs.points3D_x.size(), 5u);
    const std::uint16_t cols[] = {0, 1, 0, 1, 3}, rows[] = {0, 1, 2, 2, 2};
    const float xs[] = {1, 2, 3, 0.5f, 4};
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(obs.points3D_idxs_x[i], cols[i]);
      EXPECT_EQ(obs.points3D_idxs_y[i], rows[i]);
      EXPECT_EQ(obs.points3D_x[i], xs[i]);
    }
  }
}

TEST(Projection, LutAndDirectComputationAreIdentical) {
  TCamera cam = makeCamera(320, 240, 300.2, 301.7, 160.3, 119.8);
  cam.distortion = DistortionModel::plumb_bob;
  cam.dist = {0.12, -0.25, 0.001, -0.002, 0.05, 0, 0, 0};
  for (bool depth : {true, false}) {
    for (bool distorted : {false, true}) {
      TCamera c = cam;
      if (!distorted) c.distortion = DistortionModel::none;
      auto a = rangemap::test::makeRandomObservation(c, depth, 7);
      auto b = a;
      a.project3DPointsFromDepthImage(true);
      b.project3DPointsFromDepthImage(false);
      ASSERT_GT(a.points3D_x.size(), 60000u);
      EXPECT_EQ(a.points3D_x, b.points3D_x);
      EXPECT_EQ(a.points3D_y, b.points3D_y);
      EXPECT_EQ(a.points3D_z, b.points3D_z);
      EXPECT_EQ(a.points3D_idxs_x, b.points3D_idxs_x);
      EXPECT_EQ(a.points3D_idxs_y, b.points3D_idxs_y);
    }
  }
}

TEST(Projection, TransformIsAppliedOnTheWayOut) {
  const TCamera cam = makeCamera(64, 48, 60, 60, 31.5, 23.5);
  auto obs = rangemap::test::makeRandomObservation(cam, true, 3);
  obs.project3DPointsFromDepthImage();
  const Pose3D T(1.0, -2.0, 0.5, 0.4, 0.2, -0.1);
  const Eigen::Isometry3f Tf = T.asIsometry().cast<float>();
  std::vector<float> x(obs.rangeImage.size()), y(x.size()), z(x.size());
  for (bool lut : {true, false}) {
    const std::size_t n = projectRangeImage(obs.rangeImage, cam, true, lut,
                                            PointArrays{x.data(), y.data(), z.data()}, &Tf);
    ASSERT_EQ(n, obs.points3D_x.size());
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d w = T.composePoint(Eigen::Vector3d(obs.points3D_x[i], obs.points3D_y[i], obs.points3D_z[i]));
      ASSERT_NEAR(x[i], w.x(), 1e-5);
      ASSERT_NEAR(y[i], w.y(), 1e-5);
      ASSERT_NEAR(z[i], w.z(), 1e-5);
    }
  }
}

TEST(Projection, RejectsUnusableCameras) {
  TCamera cam = makeCamera(4, 4, 0, 0, 2, 2);  // MRPT 2.x default: fx = fy = 0
  auto obs = makeObservation(cam, true, [](int, int) { return 1.0f; });
  EXPECT_THROW(obs.project3DPointsFromDepthImage(), std::invalid_argument);
  obs.cameraParams.fx = obs.cameraParams.fy = 100;
  obs.cameraParams.cx = NAN;
  EXPECT_THROW(obs.project3DPointsFromDepthImage(), std::invalid_argument);
  obs.cameraParams.cx = 2;
  obs.cameraParams.distortion = DistortionModel::kannala_brandt;
  EXPECT_THROW(obs.project3DPointsFromDepthImage(), std::invalid_argument);
  Observation3DRangeScan empty;
  EXPECT_THROW(empty.project3DPointsFromDepthImage(), std::logic_error);
}

TEST(Projection, LutCacheIsKeyedByCameraAndSize) {
  ProjectionLUT::clearCache();
  const TCamera a = makeCamera(16, 12, 20, 20, 7.5, 5.5);
  TCamera b = a;
  b.cx = 8.0;
  const auto la = ProjectionLUT::get(a, 16, 12, true);
  EXPECT_EQ(ProjectionLUT::get(a, 16, 12, true), la);  // same key → same table
  EXPECT_NE(ProjectionLUT::get(b, 16, 12, true), la);
  EXPECT_NE(ProjectionLUT::get(a, 16, 12, false), la);
  EXPECT_NE(ProjectionLUT::get(a, 8, 12, true), la);
  EXPECT_EQ(ProjectionLUT::cacheSize(), 4u);
  // A flushed cache does not invalidate a table still in use.
  ProjectionLUT::clearCache();
  EXPECT_EQ(la->direction(0, 0), pixelDirection(a, 0, 0, true));
  EXPECT_EQ(la->width(), 16);
}

TEST(Projection, VectorAndScalarKernelsAreBitIdentical) {
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
  // 37 columns: exercises the masked tail of every row.
  TCamera cam = makeCamera(37, 29, 40, 41, 18.2, 14.1);
  cam.distortion = DistortionModel::plumb_bob;
  cam.dist[0] = 0.05;
  const Pose3D pose(0.5, -1, 2, 0.3, 0.1, -0.2);
  const Eigen::Isometry3f T = pose.asIsometry().cast<float>();
  for (int variant = 0; variant < 4; ++variant) {
    const bool depth = variant % 2 == 0;  // depth mode without distortion takes the separable path
    cam.distortion = variant < 2 ? DistortionModel::none : DistortionModel::plumb_bob;
    auto obs = rangemap::test::makeRandomObservation(cam, depth, 5);
    obs.rangeImage(3, 3) = std::numeric_limits<float>::infinity();
    obs.rangeImage(4, 4) = std::numeric_limits<float>::quiet_NaN();
    for (const Eigen::Isometry3f* transform : {static_cast<const Eigen::Isometry3f*>(nullptr), &T}) {
      std::vector<float> x[2], y[2], z[2];
      std::vector<std::uint16_t> col[2], row[2];
      std::size_t n[2];
      for (int k = 0; k < 2; ++k) {
        const rangemap::test::ScopedKernelLevel forced(k == 0 ? KernelLevel::scalar : KernelLevel::avx512);
        const auto size = static_cast<std::size_t>(obs.rangeImage.size());
        x[k].resize(size), y[k].resize(size), z[k].resize(size), col[k].resize(size), row[k].resize(size);
        n[k] = projectRangeImage(obs.rangeImage, cam, depth, true,
                                 PointArrays{x[k].data(), y[k].data(), z[k].data(), col[k].data(), row[k].data()},
                                 transform);
      }
      ASSERT_EQ(n[0], n[1]);
      EXPECT_EQ(x[0], x[1]);
      EXPECT_EQ(y[0], y[1]);
      EXPECT_EQ(z[0], z[1]);
      EXPECT_EQ(col[0], col[1]);
      EXPECT_EQ(row[0], row[1]);
    }
  }
}

TEST(Projection, InterleavedOutputHoldsThePlanesPoints) {
  // 37 columns and scattered invalid pixels: rows end in partial vectors and compaction leaves
  // runs of every length, so each of the three interleaved stores meets a partial mask.
  const TCamera cam = makeCamera(37, 29, 40, 41, 18.2, 14.1);
  const Pose3D pose(0.5, -1, 2, 0.3, 0.1, -0.2);
  const Eigen::Isometry3f T = pose.asIsometry().cast<float>();
  for (bool depth : {true, false}) {
    auto obs = rangemap::test::makeRandomObservation(cam, depth, 9);
    for (int r = 0; r < 29; ++r) {
      for (int c = 0; c < 37; ++c) {
        if ((r * 37 + c) % 7 == 3 || (r * 37 + c) % 11 == 5) obs.rangeImage(r, c) = 0.0f;
      }
    }
    const auto size = static_cast<std::size_t>(obs.rangeImage.size());
    for (const KernelLevel level : rangemap::test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
      const rangemap::test::ScopedKernelLevel forced(level);
      for (const Eigen::Isometry3f* transform : {static_cast<const Eigen::Isometry3f*>(nullptr), &T}) {
        std::vector<float> x(size), y(size), z(size);
        const std::size_t n = projectRangeImage(obs.rangeImage, cam, depth, true, PointArrays{x.data(), y.data(), z.data()},
                                                transform);
        // A guard value just past the last point's triple: nothing may be written beyond it.
        std::vector<float> xyz(3 * n + 1, -7.0f);
        PointArrays interleaved;
        interleaved.xyz = xyz.data();
        ASSERT_EQ(projectRangeImage(obs.rangeImage, cam, depth, true, interleaved, transform), n);
        ASSERT_GT(n, size / 2);
        ASSERT_LT(n, size);
        for (std::size_t i = 0; i < n; ++i) {
          ASSERT_EQ(xyz[3 * i], x[i]) << i;
          ASSERT_EQ(xyz[3 * i + 1], y[i]) << i;
          ASSERT_EQ(xyz[3 * i + 2], z[i]) << i;
        }
        EXPECT_EQ(xyz[3 * n], -7.0f);
      }
    }
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

TEST(Projection, LutHoldsEveryPixelDirectionInEitherForm) {
  TCamera cam = makeCamera(23, 17, 30, 31, 11.3, 8.6);
  for (int variant = 0; variant < 3; ++variant) {
    const bool depth = variant != 1;
    cam.distortion = variant == 2 ? DistortionModel::plumb_bob : DistortionModel::none;
    cam.dist[0] = variant == 2 ? -0.08 : 0.0;
    const ProjectionLUT lut(cam, 23, 17, depth);
    EXPECT_EQ(lut.separable(), variant == 0);
    EXPECT_EQ(lut.kx() == nullptr, variant == 0);  // the separable form keeps no planes
    for (int r = 0; r < 17; ++r) {
      for (int c = 0; c < 23; ++c) ASSERT_EQ(lut.direction(r, c), pixelDirection(cam, r, c, depth)) << r << "," << c;
    }
  }
}

TEST(Projection, ThreadsAskingForOneLutAtOnceGetTheSameTable) {
  ProjectionLUT::clearCache();
  TCamera cam = makeCamera(320, 240, 300, 300, 160.2, 120.7);
  cam.distortion = DistortionModel::plumb_bob;  // a full table, slow enough for the threads to meet
  cam.dist[0] = 0.03;
  std::vector<std::shared_ptr<const ProjectionLUT>> got(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < got.size(); ++i) threads.emplace_back([&, i] { got[i] = ProjectionLUT::get(cam, 320, 240, true); });
  for (std::thread& t : threads) t.join();
  for (const auto& lut : got) EXPECT_EQ(lut, got[0]);
  EXPECT_EQ(ProjectionLUT::cacheSize(), 1u);
}

// Negative focal lengths (an image axis pointing the other way) project by the same formula,
// with and without the LUT, in depth and range mode; only zero is refused.
TEST(Projection, NegativeFocalLengthsFollowTheFormula) {
  for (const bool depth : {true, false}) {
    for (const bool lut : {true, false}) {
      const TCamera cam = makeCamera(9, 7, -40, -38, 4.25, 3.0);
      auto obs = rangemap::test::makeObservation(cam, depth, [](int r, int c) { return 1.0f + 0.1f * float(r) + 0.05f * float(c); });
      obs.project3DPointsFromDepthImage(lut);
      ASSERT_EQ(obs.points3D_x.size(), 63u);
      for (std::size_t i = 0; i < 63; ++i) {
        const int c = obs.points3D_idxs_x[i], r = obs.points3D_idxs_y[i];
        const Eigen::Vector3d k(1, -(c - 4.25) / -40.0, -(r - 3.0) / -38.0);
        const double D = obs.rangeImage(r, c);
        const Eigen::Vector3d p = depth ? Eigen::Vector3d(D * k) : Eigen::Vector3d(D * k.normalized());
        EXPECT_NEAR(obs.points3D_x[i], p.x(), 1e-5);
        EXPECT_NEAR(obs.points3D_y[i], p.y(), 1e-5);
        EXPECT_NEAR(obs.points3D_z[i], p.z(), 1e-5);
      }
    }
  }
  auto zero = rangemap::test::makeObservation(makeCamera(9, 7, 0, 38, 4.25, 3.0), true, [](int, int) { return 1.0f; });
  EXPECT_THROW(zero.project3DPointsFromDepthImage(), std::invalid_argument);
}

// Bands of rows (projectRangeImageRows), projected one after another through the image's table,
// give the whole image's points, pixel indices included, in either LUT form and kernel, with
// bands that split the image unevenly, reach past its end and are empty; a table of another
// size is refused.
TEST(Projection, RowBandsConcatenateToTheWholeImage) {
  TCamera cam = makeCamera(37, 29, 40, 41, 18.2, 14.1);
  const Eigen::Isometry3f T = Pose3D(0.5, -1, 2, 0.3, 0.1, -0.2).asIsometry().cast<float>();
  for (int variant = 0; variant < 3; ++variant) {
    const bool depth = variant != 1;
    cam.distortion = variant == 2 ? DistortionModel::plumb_bob : DistortionModel::none;
    cam.dist[0] = variant == 2 ? 0.05 : 0.0;
    auto obs = rangemap::test::makeRandomObservation(cam, depth, 11);
    obs.rangeImage(3, 3) = std::numeric_limits<float>::quiet_NaN();
    obs.rangeImage(20, 0) = 0.0f;
    const auto size = static_cast<std::size_t>(obs.rangeImage.size());
    for (const KernelLevel level : rangemap::test::levelsThisCpuRuns({KernelLevel::scalar, KernelLevel::avx512})) {
      SCOPED_TRACE(std::string(kernelLevelName(level)) + " variant " + std::to_string(variant));
      const rangemap::test::ScopedKernelLevel forced(level);
      std::vector<float> x(size), y(size), z(size);
      std::vector<std::uint16_t> col(size), row(size);
      const std::size_t n = projectRangeImage(obs.rangeImage, cam, depth, true,
                                              PointArrays{x.data(), y.data(), z.data(), col.data(), row.data()}, &T);
      const std::shared_ptr<const ProjectionLUT> lut = ProjectionLUT::get(cam, 37, 29, depth);
      for (int band : {1, 5, 16, 29, 40}) {
        std::vector<float> bx(size), by(size), bz(size);
        std::vector<std::uint16_t> bcol(size), brow(size);
        std::size_t m = 0;
        for (int r = -band; r < 29 + band; r += band) {
          m += projectRangeImageRows(obs.rangeImage, *lut, r, r + band,
                                     PointArrays{bx.data() + m, by.data() + m, bz.data() + m, bcol.data() + m, brow.data() + m}, &T);
        }
        ASSERT_EQ(m, n) << "band " << band;
        EXPECT_EQ(bx, x) << "band " << band;
        EXPECT_EQ(by, y) << "band " << band;
        EXPECT_EQ(bz, z) << "band " << band;
        EXPECT_EQ(bcol, col) << "band " << band;
        EXPECT_EQ(brow, row) << "band " << band;
      }
      EXPECT_EQ(projectRangeImageRows(obs.rangeImage, *lut, 12, 12, PointArrays{x.data(), y.data(), z.data()}), 0u);
      EXPECT_EQ(projectRangeImageRows(obs.rangeImage, *lut, 30, 90, PointArrays{x.data(), y.data(), z.data()}), 0u);
      // A table of another image's size is refused.
      EXPECT_THROW(projectRangeImageRows(obs.rangeImage, *ProjectionLUT::get(cam, 37, 28, depth), 0, 29,
                                         PointArrays{x.data(), y.data(), z.data()}),
                   std::invalid_argument);
    }
  }
  RANGEMAP_SKIP_UNLESS_CPU_RUNS(KernelLevel::avx512);
}

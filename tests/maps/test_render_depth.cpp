// renderDepth: a map built from one TUM frame, rendered from that frame's pose, gives back the
// frame's depths within a voxel where the map is occupied, and agrees with per-pixel castRay.
#include <TumFrames.h>

#include <rangemap/maps/RenderDepth.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace rangemap;

namespace {

OctreeOptions octreeOptions(double res) {
  OctreeOptions o;
  o.occupancy.resolution = res;
  return o;
}

/// The fraction of pixels where the image and per-pixel castRay into the same map agree: both
/// see nothing, or the image's depth is within half a voxel diagonal of castRay's voxel centre.
template <class Map>
double castRayAgreement(const Map& map, const DepthImage& image, const TCamera& cam, const Pose3D& pose, std::size_t& hits) {
  std::size_t agree = 0;
  hits = 0;
  for (int r = 0; r < int(cam.nrows); ++r) {
    for (int c = 0; c < int(cam.ncols); ++c) {
      const Eigen::Vector3d ray(1.0, -(c - cam.cx) / cam.fx, -(r - cam.cy) / cam.fy);
      const auto hit = map.castRay(pose.translation(), pose.rotation() * ray, -1);
      hits += hit.has_value();
      if (!hit) {
        agree += image(r, c) == 0;
        continue;
      }
      const double centre_depth = pose.inverseComposePoint(*hit).x();
      agree += image(r, c) > 0 && std::abs(centre_depth - image(r, c)) <= std::sqrt(3.0) * map.resolution();
    }
  }
  return double(agree) / double(cam.nrows * cam.ncols);
}

TEST(RenderDepth, GivesBackTheFramesDepthsWithinAVoxel) {
  constexpr double res = 0.05;
  VoxelMapOptions o;
  o.occupancy.resolution = res;
  VoxelMap map(o);
  map.insertScan(test::tumScan(3));
  const cv::Mat measured = test::tumDepthImage(3);
  const DepthImage rendered = renderDepth(map, test::tumDepthCamera(), test::tumScanSensorPose(3));
  ASSERT_EQ(rendered.rows(), 480);
  ASSERT_EQ(rendered.cols(), 640);
  std::vector<double> errors;
  std::size_t measured_pixels = 0, rendered_pixels = 0;
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) {
      const double d = measured.at<std::uint16_t>(r, c) / test::kTumDepthPerMetre;
      measured_pixels += d > 0;
      if (d <= 0 || rendered(r, c) <= 0) continue;
      ++rendered_pixels;
      errors.push_back(double(rendered(r, c)) - d);
    }
  }
  // Nearly every measured pixel sees its surface voxel again ...
  EXPECT_GT(double(rendered_pixels), 0.98 * double(measured_pixels));
  std::sort(errors.begin(), errors.end());
  // ... never behind the measured surface (the ray reaches the surface's own occupied voxel) ...
  EXPECT_LE(errors.back(), 1e-4);
  // ... and entering it within a voxel of the measured depth at the median pixel, within three
  // voxels at nine pixels in ten; the rest see a nearer voxel first (silhouettes, grazing rays,
  // voxels wider than a pixel's footprint).
  EXPECT_GE(errors[errors.size() / 2], -res);
  EXPECT_GE(errors[errors.size() / 10], -3 * res);
}

TEST(RenderDepth, AgreesWithPerPixelCastRay) {
  constexpr double res = 0.05;
  VoxelMapOptions o;
  o.occupancy.resolution = res;
  VoxelMap map(o);
  for (const Scan& s : test::tumScans()) map.insertScan(s);
  TCamera cam = test::tumDepthCamera();
  cam.ncols = 160, cam.nrows = 120, cam.fx = cam.fy = 130, cam.cx = 79.5, cam.cy = 59.5;
  const Pose3D pose = test::tumScanSensorPose(5);
  const DepthImage fast = renderDepth(map, cam, pose, -1, 1);
  EXPECT_EQ(fast, renderDepth(map, cam, pose, -1, 2)) << "the same image for any thread count";
  std::size_t hits = 0;
  EXPECT_GT(castRayAgreement(map, fast, cam, pose, hits), 0.995);
  EXPECT_GT(hits, 10000u);
}

TEST(RenderDepth, MaxRangeAndEmptyMaps) {
  VoxelMapOptions o;
  o.occupancy.resolution = 0.1;
  VoxelMap map(o);
  TCamera cam = test::tumDepthCamera();
  EXPECT_EQ(renderDepth(map, cam, Pose3D()).maxCoeff(), 0.0f);
  Scan wall;
  for (double y = -2; y <= 2; y += 0.05)
    for (double z = -2; z <= 2; z += 0.05) wall.points.emplace_back(3.0f, float(y), float(z));
  map.insertScan(wall);
  const DepthImage far = renderDepth(map, cam, Pose3D());
  EXPECT_NEAR(far(240, 320), 3.0, 0.1 + 1e-6);
  EXPECT_EQ(renderDepth(map, cam, Pose3D(), 2.0)(240, 320), 0.0f);
  cam.fx = 0;
  EXPECT_THROW(renderDepth(map, cam, Pose3D()), std::invalid_argument);
}

}  // namespace

TEST(RenderDepthOctree, GivesBackTheFramesDepthsWithinAVoxel) {
  constexpr double res = 0.05;
  OccupancyOctree map(octreeOptions(res));
  map.insertScan(test::tumScan(3));
  const cv::Mat measured = test::tumDepthImage(3);
  const DepthImage rendered = renderDepth(map, test::tumDepthCamera(), test::tumScanSensorPose(3));
  std::vector<double> errors;
  std::size_t measured_pixels = 0;
  for (int r = 0; r < 480; ++r) {
    for (int c = 0; c < 640; ++c) {
      const double d = measured.at<std::uint16_t>(r, c) / test::kTumDepthPerMetre;
      measured_pixels += d > 0;
      if (d > 0 && rendered(r, c) > 0) errors.push_back(double(rendered(r, c)) - d);
    }
  }
  EXPECT_GT(double(errors.size()), 0.98 * double(measured_pixels));
  std::sort(errors.begin(), errors.end());
  EXPECT_LE(errors.back(), 1e-4) << "a ray went past the occupied voxel of its own end point";
  EXPECT_GE(errors[errors.size() / 2], -res);
  EXPECT_GE(errors[errors.size() / 10], -3 * res);
}

TEST(RenderDepthOctree, AgreesWithPerPixelCastRayAndAcrossOctreeTypes) {
  constexpr double res = 0.05;
  OccupancyOctree map(octreeOptions(res));
  ColourOctree coloured(octreeOptions(res));
  for (const Scan& s : test::tumScans()) {
    map.insertScan(s);
    coloured.insertScan(s);
  }
  TCamera cam = test::tumDepthCamera();
  cam.ncols = 160, cam.nrows = 120, cam.fx = cam.fy = 130, cam.cx = 79.5, cam.cy = 59.5;
  const Pose3D pose = test::tumScanSensorPose(5);
  const DepthImage fast = renderDepth(map, cam, pose, -1, 1);
  EXPECT_EQ(fast, renderDepth(map, cam, pose, -1, 2)) << "the same image for any thread count";
  EXPECT_EQ(fast, renderDepth(coloured, cam, pose, -1, 1)) << "the colour octree holds the same occupancy";
  std::size_t hits = 0;
  EXPECT_GT(castRayAgreement(map, fast, cam, pose, hits), 0.995);
  EXPECT_GT(hits, 10000u);
}

TEST(RenderDepthOctree, SeesThroughPrunedFreeSpaceToAWallAndHonoursMaxRange) {
  OccupancyOctree map(octreeOptions(0.1));
  const TCamera cam = test::tumDepthCamera();
  EXPECT_EQ(renderDepth(map, cam, Pose3D()).maxCoeff(), 0.0f) << "an empty tree";
  Scan wall;
  for (double y = -2; y <= 2; y += 0.05)
    for (double z = -2; z <= 2; z += 0.05) wall.points.emplace_back(6.0f, float(y), float(z));
  for (int k = 0; k < 3; ++k) map.insertScan(wall);  // free space in front prunes into large leaves
  std::size_t pruned_free = 0;
  for (auto it = map.octree().begin_leafs(), end = map.octree().end_leafs(); it != end; ++it) {
    pruned_free += it.getDepth() < map.octree().getTreeDepth() && !map.octree().isNodeOccupied(*it);
  }
  ASSERT_GT(pruned_free, 10u) << "the free space should have pruned into larger leaves";
  const DepthImage far = renderDepth(map, cam, Pose3D());
  EXPECT_NEAR(far(240, 320), 6.0, 0.1 + 1e-6);
  EXPECT_EQ(renderDepth(map, cam, Pose3D(), 5.0)(240, 320), 0.0f);
  std::size_t hits = 0;
  TCamera small = cam;
  small.ncols = 80, small.nrows = 60, small.fx = small.fy = 65, small.cx = 39.5, small.cy = 29.5;
  EXPECT_GT(castRayAgreement(map, renderDepth(map, small, Pose3D()), small, Pose3D(), hits), 0.995);
  EXPECT_GT(hits, 1000u);
}

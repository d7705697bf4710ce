#include <ObservationFixtures.h>

#include <rangemap/observation/DepthProjection.h>

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

using namespace rangemap;

// MRPT's LUT is a single table reused whatever the camera, so threads with different cameras
// corrupt each other's projections. Here 8 threads with 3 cameras (two differing only in cx,
// one in size) must all reproduce the single-threaded clouds.
TEST(ProjectionThreads, EightThreadsThreeCamerasGiveSingleThreadedResults) {
  ProjectionLUT::clearCache();
  std::vector<TCamera> cams = {rangemap::test::makeCamera(320, 240, 280, 280, 159.5, 119.5),
                               rangemap::test::makeCamera(320, 240, 280, 280, 150.0, 119.5),
                               rangemap::test::makeCamera(160, 120, 140, 141, 80.2, 60.1)};
  cams[2].distortion = DistortionModel::plumb_bob;
  cams[2].dist[0] = 0.1;
  std::vector<Observation3DRangeScan> inputs, expected;
  for (std::size_t k = 0; k < cams.size(); ++k) {
    inputs.push_back(rangemap::test::makeRandomObservation(cams[k], k != 1, 100 + unsigned(k)));
    expected.push_back(inputs.back());
    expected.back().project3DPointsFromDepthImage(false);
  }
  ProjectionLUT::clearCache();
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int iter = 0; iter < 20; ++iter) {
        const std::size_t k = static_cast<std::size_t>(t + iter) % cams.size();
        Observation3DRangeScan obs = inputs[k];
        obs.project3DPointsFromDepthImage(true);
        if (iter % 7 == 0) ProjectionLUT::clearCache();  // flushing under load is safe too
        if (obs.points3D_x != expected[k].points3D_x || obs.points3D_y != expected[k].points3D_y ||
            obs.points3D_z != expected[k].points3D_z || obs.points3D_idxs_x != expected[k].points3D_idxs_x) {
          ++mismatches;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
}

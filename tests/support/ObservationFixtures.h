#pragma once

#include <rangemap/observation/Observation3DRangeScan.h>

#include <functional>
#include <random>

namespace rangemap::test {

inline TCamera makeCamera(std::uint32_t w, std::uint32_t h, double fx, double fy, double cx, double cy) {
  TCamera cam;
  cam.ncols = w;
  cam.nrows = h;
  cam.fx = fx;
  cam.fy = fy;
  cam.cx = cx;
  cam.cy = cy;
  return cam;
}

/// An observation whose range image is filled by range(r, c).
inline Observation3DRangeScan makeObservation(const TCamera& cam, bool range_is_depth,
                                              const std::function<float(int, int)>& range) {
  Observation3DRangeScan obs;
  obs.cameraParams = cam;
  obs.cameraParamsIntensity = cam;
  obs.range_is_depth = range_is_depth;
  obs.hasRangeImage = true;
  obs.rangeImage_setSize(static_cast<int>(cam.nrows), static_cast<int>(cam.ncols));
  for (int r = 0; r < static_cast<int>(cam.nrows); ++r) {
    for (int c = 0; c < static_cast<int>(cam.ncols); ++c) obs.rangeImage(r, c) = range(r, c);
  }
  return obs;
}

/// A range image of uniform random ranges in [0.3, 6] m with about 10 % invalid pixels.
inline Observation3DRangeScan makeRandomObservation(const TCamera& cam, bool range_is_depth,
                                                    unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> depth(0.3f, 6.0f);
  std::uniform_int_distribution<int> invalid(0, 9);
  return makeObservation(cam, range_is_depth, [&](int, int) {
    return invalid(rng) == 0 ? 0.0f : depth(rng);
  });
}

}  // namespace rangemap::test

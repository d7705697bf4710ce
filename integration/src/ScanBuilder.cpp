#include <rangemap/integration/ScanBuilder.h>

#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/IntensityColourSampler.h>

#include <optional>

#include <cmath>
#include <stdexcept>

namespace rangemap {
namespace {

/// Projected points of a range image, kept per thread so repeated insertion does not allocate.
struct ProjectionScratch {
  std::vector<float> x, y, z;
  std::vector<std::uint16_t> col, row;
  void reserve(std::size_t n) {
    if (x.size() >= n) return;
    x.resize(n), y.resize(n), z.resize(n), col.resize(n), row.resize(n);
  }
};

bool isValidPoint(float x, float y, float z) {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && !(x == 0 && y == 0 && z == 0);
}

float sigmaOf(const RangeNoiseModel& noise, float std_error, float depth) {
  if (noise.source == RangeNoiseModel::Source::std_error) return std_error;
  return static_cast<float>(noise.a + noise.b * double(depth) * double(depth));
}

}  // namespace

ScanBuildStats buildScan(const Observation3DRangeScan& obs, const Pose3D& robotPose, const Eigen::Vector3d& mapOrigin,
                         const ScanFields& fields, const RangeNoiseModel& noise, Scan& out) {
  obs.load();
  const Pose3D T = Pose3D(mapOrigin.x(), mapOrigin.y(), mapOrigin.z()).inverse() + robotPose + obs.sensorPose;
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  out.clear();
  out.origin = t;
  ScanBuildStats stats;

  const float *px, *py, *pz;
  const std::uint16_t *pcol = nullptr, *prow = nullptr;
  std::size_t n;
  thread_local ProjectionScratch scratch;
  if (obs.hasPoints3D) {
    px = obs.points3D_x.data(), py = obs.points3D_y.data(), pz = obs.points3D_z.data();
    n = obs.points3D_x.size();
    if (obs.points3D_idxs_x.size() == n) pcol = obs.points3D_idxs_x.data(), prow = obs.points3D_idxs_y.data();
  } else if (obs.hasRangeImage) {
    if (!fields.colours && !fields.sigmas) {
      // Nothing below needs sensor-frame points: the projection kernel (vectorised where the CPU
      // allows) places the valid points in the map frame, straight into the scan's storage.
      // Sized for every pixel, so a reused scan never regrows into fresh (page-faulting) memory.
      static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
      Eigen::Isometry3f Tf = Eigen::Isometry3f::Identity();
      Tf.linear() = R;
      Tf.translation() = t;
      out.points.resize(static_cast<std::size_t>(obs.rangeImage.size()));
      PointArrays dst;
      dst.xyz = out.points.empty() ? nullptr : out.points.front().data();
      n = projectRangeImage(obs.rangeImage, obs.cameraParams, obs.range_is_depth, true, dst, &Tf);
      out.points.resize(n);
      stats.projected = true;
      stats.points = n;
      return stats;
    }
    scratch.reserve(static_cast<std::size_t>(obs.rangeImage.size()));
    n = projectRangeImage(obs.rangeImage, obs.cameraParams, obs.range_is_depth, true,
                          PointArrays{scratch.x.data(), scratch.y.data(), scratch.z.data(), scratch.col.data(),
                                      scratch.row.data()});
    px = scratch.x.data(), py = scratch.y.data(), pz = scratch.z.data();
    pcol = scratch.col.data(), prow = scratch.row.data();
    stats.projected = true;
  } else {
    throw std::invalid_argument("insertObservationInto: the observation has neither 3D points nor a range image");
  }

  const bool colours = fields.colours && obs.hasIntensityImage && !obs.intensityImage.empty();
  const bool precomputed_colours = colours && obs.hasPoints3D && obs.points3D_rgb.size() == n;
  std::optional<IntensityColourSampler> sample;
  if (colours && !precomputed_colours) sample.emplace(obs);
  out.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!isValidPoint(px[i], py[i], pz[i])) {
      ++stats.invalid;
      continue;
    }
    const Eigen::Vector3f p(px[i], py[i], pz[i]);
    out.points.emplace_back(R * p + t);
    if (fields.sigmas) out.sigmas.push_back(sigmaOf(noise, obs.stdError, px[i]));
    if (precomputed_colours) {
      out.colours.push_back(obs.points3D_rgb[i]);
    } else if (sample) {
      out.colours.push_back((*sample)(p, prow ? prow[i] : -1, pcol ? pcol[i] : -1).value_or(RGB8{255, 255, 255}));
    }
  }
  stats.points = out.points.size();
  return stats;
}

}  // namespace rangemap

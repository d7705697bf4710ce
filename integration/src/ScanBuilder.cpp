#include <rangemap/integration/ScanBuilder.h>

#include <rangemap/observation/DepthProjection.h>
#include <rangemap/observation/IntensityColourSampler.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <optional>

#include <cmath>
#include <stdexcept>
#include <string>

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
  // A float cannot hold every double: a + b·z² past its range is its largest value.
  return static_cast<float>(std::min(noise.a + noise.b * double(depth) * double(depth), double(std::numeric_limits<float>::max())));
}

/// Sensor-frame points to build a scan from, with their pixels where known.
struct SensorPoints {
  const float *x = nullptr, *y = nullptr, *z = nullptr;
  const std::uint16_t *col = nullptr, *row = nullptr;
  std::size_t n = 0;
};

/// The observation's own points, or its range image projected into per-thread scratch.
SensorPoints sensorPointsOf(const Observation3DRangeScan& obs, ScanBuildStats& stats) {
  SensorPoints p;
  if (obs.hasPoints3D) {
    p.x = obs.points3D_x.data(), p.y = obs.points3D_y.data(), p.z = obs.points3D_z.data();
    p.n = obs.points3D_x.size();
    if (obs.points3D_idxs_x.size() == p.n) p.col = obs.points3D_idxs_x.data(), p.row = obs.points3D_idxs_y.data();
    return p;
  }
  thread_local ProjectionScratch scratch;
  scratch.reserve(static_cast<std::size_t>(obs.rangeImage.size()));
  p.n = projectRangeImage(obs.rangeImage, obs.cameraParams, obs.range_is_depth, true,
                          PointArrays{scratch.x.data(), scratch.y.data(), scratch.z.data(), scratch.col.data(), scratch.row.data()});
  p.x = scratch.x.data(), p.y = scratch.y.data(), p.z = scratch.z.data();
  p.col = scratch.col.data(), p.row = scratch.row.data();
  stats.projected = true;
  stats.invalid = static_cast<std::size_t>(obs.rangeImage.size()) - p.n;  // pixels without a return
  return p;
}

/// Rows of a range image projected together when the scan's end voxels are found on the way:
/// a band's points (up to 16 rows of 640 pixels: 120 KB) are still in cache when they are keyed.
constexpr int kBandRows = 16;

/// A range image straight into the scan's storage, in the map frame: nothing needs
/// sensor-frame points (no colours, no σ), so the projection kernel (vectorised where the CPU
/// allows) places the valid points itself. Sized for every pixel, so a reused scan never regrows
/// into fresh (page-faulting) memory. With `end_voxels`, the end voxels of each band of rows are
/// found right after the band is projected.
ScanBuildStats projectIntoScan(const Observation3DRangeScan& obs, const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                               const std::optional<EndVoxelGrid>& end_voxels, Scan& out) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  Eigen::Isometry3f Tf = Eigen::Isometry3f::Identity();
  Tf.linear() = R;
  Tf.translation() = t;
  out.points.resize(static_cast<std::size_t>(obs.rangeImage.size()));
  const auto at = [&](std::size_t i) {
    PointArrays dst;
    dst.xyz = out.points.empty() ? nullptr : (out.points.data() + i)->data();
    return dst;
  };
  std::size_t n = 0;
  if (!end_voxels) {
    n = projectRangeImage(obs.rangeImage, obs.cameraParams, obs.range_is_depth, true, at(0), &Tf);
  } else {
    out.end_voxels.start(*end_voxels, out.origin, out.points.size());
    // The table checks the camera, as projectRangeImage would.
    const std::shared_ptr<const ProjectionLUT> lut = ProjectionLUT::get(
        obs.cameraParams, static_cast<int>(obs.rangeImage.cols()), static_cast<int>(obs.rangeImage.rows()), obs.range_is_depth);
    for (int r = 0; r < obs.rangeImage.rows(); r += kBandRows) {
      const std::size_t band = projectRangeImageRows(obs.rangeImage, *lut, r, r + kBandRows, at(n), &Tf);
      out.end_voxels.add(out.points.data() + n, band);
      n += band;
    }
  }
  out.points.resize(n);
  ScanBuildStats stats;
  stats.projected = true;
  stats.points = n;
  stats.invalid = static_cast<std::size_t>(obs.rangeImage.size()) - n;  // pixels without a return
  return stats;
}

/// A range image value in double precision: the integer count of `unit` it was made from (a
/// depth PNG's or a rawlog's units) when it lies within float rounding of one, else the float.
/// The count is divided by the units per metre when that is a whole number (TUM's 5000, 1000),
/// as a user's raw / 5000.0 does, so the depth is the correctly rounded double of the quotient.
double exactRange(float d, double unit) {
  const double units = double(d) / unit;
  const double whole = std::nearbyint(units);
  // d = float(count · float(unit)): two float roundings, within 2^-23 of the count, relatively.
  if (!(std::abs(units - whole) <= std::max(1e-3, std::abs(whole) * 0x1p-22))) return double(d);
  const double per_metre = std::nearbyint(1.0 / unit);
  return per_metre >= 1.0 && std::abs(per_metre * unit - 1.0) < 1e-12 ? whole / per_metre : whole * unit;
}

/// Map-frame end points computed in double and rounded to float once (ScanFields::exact_points):
/// the observation's own points, or every valid pixel of its range image.
ScanBuildStats exactPointsIntoScan(const Observation3DRangeScan& obs, const Pose3D& T, Scan& out) {
  ScanBuildStats stats;
  if (obs.hasPoints3D) {
    for (std::size_t i = 0; i < obs.points3D_x.size(); ++i) {
      const float x = obs.points3D_x[i], y = obs.points3D_y[i], z = obs.points3D_z[i];
      if (!isValidPoint(x, y, z)) {
        ++stats.invalid;
        continue;
      }
      out.points.push_back(T.composePoint(Eigen::Vector3d(x, y, z)).cast<float>());
    }
  } else {
    checkProjectable(obs.cameraParams, obs.rangeImage.cols(), obs.rangeImage.rows());
    stats.projected = true;
    const double unit = decimalRangeUnits(obs.rangeUnits);
    out.points.reserve(static_cast<std::size_t>(obs.rangeImage.size()));
    for (int r = 0; r < obs.rangeImage.rows(); ++r) {
      for (int c = 0; c < obs.rangeImage.cols(); ++c) {
        const float d = obs.rangeImage(r, c);
        if (!(d > 0 && std::isfinite(d))) {
          ++stats.invalid;
          continue;
        }
        const Eigen::Vector3d p = exactRange(d, unit) * pixelDirectionInDouble(obs.cameraParams, r, c, obs.range_is_depth);
        out.points.push_back(T.composePoint(p).cast<float>());
      }
    }
  }
  stats.points = out.points.size();
  return stats;
}

/// The observation's free ray ends in the map frame, through T in double precision.
void freeRaysIntoScan(const Observation3DRangeScan& obs, const Pose3D& T, Scan& out, ScanBuildStats& stats) {
  out.free_ends.reserve(obs.freeRayEnds.size());
  for (const Eigen::Vector3f& e : obs.freeRayEnds) {
    if (!isValidPoint(e.x(), e.y(), e.z())) {
      ++stats.invalid;
      continue;
    }
    out.free_ends.push_back(T.composePoint(e.cast<double>()).cast<float>());
  }
  stats.free_rays = out.free_ends.size();
}

/// The scan's distinct end voxels, when the map takes them found with the scan: those of the
/// points not yet added (projection adds each band as it goes).
void finishEndVoxels(const ScanFields& fields, Scan& out) {
  if (!fields.end_voxels) return;
  if (!out.end_voxels.started()) {
    out.end_voxels.start(*fields.end_voxels, out.origin, out.points.size());
    out.end_voxels.add(out.points.data(), out.points.size());
  }
  out.end_voxels.finish(out);
}

ScanBuildStats pointsIntoScan(const Observation3DRangeScan& obs, const Pose3D& T, const ScanFields& fields,
                              const RangeNoiseModel& noise, Scan& out) {
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  if (fields.exact_points && !fields.colours && !fields.sigmas) return exactPointsIntoScan(obs, T, out);
  if (!obs.hasPoints3D && !fields.colours && !fields.sigmas) return projectIntoScan(obs, R, t, fields.end_voxels, out);
  if (fields.sigmas) checkRangeNoise(noise, obs.stdError);
  ScanBuildStats stats;
  const SensorPoints p = sensorPointsOf(obs, stats);
  const bool colours = fields.colours && obs.hasIntensityImage && !obs.intensityImage.empty();
  const bool precomputed_colours = colours && obs.hasPoints3D && obs.points3D_rgb.size() == p.n;
  std::optional<IntensityColourSampler> sample;
  if (colours && !precomputed_colours) sample.emplace(obs);
  out.points.reserve(p.n);
  for (std::size_t i = 0; i < p.n; ++i) {
    if (!isValidPoint(p.x[i], p.y[i], p.z[i])) {
      ++stats.invalid;
      continue;
    }
    const Eigen::Vector3f q(p.x[i], p.y[i], p.z[i]);
    out.points.emplace_back(R * q + t);
    if (fields.sigmas) out.sigmas.push_back(sigmaOf(noise, obs.stdError, p.x[i]));
    if (precomputed_colours) {
      out.colours.push_back(obs.points3D_rgb[i]);
    } else if (sample) {
      out.colours.push_back((*sample)(q, p.row ? p.row[i] : -1, p.col ? p.col[i] : -1).value_or(RGB8{255, 255, 255}));
    }
  }
  stats.points = out.points.size();
  return stats;
}

}  // namespace

void checkRangeNoise(const RangeNoiseModel& noise, float std_error) {
  auto usable = [](double sigma) { return std::isfinite(sigma) && sigma >= 0; };
  if (noise.source == RangeNoiseModel::Source::std_error && !usable(std_error)) {
    throw std::invalid_argument("range sensor model: the observation's stdError is " + std::to_string(std_error) +
                                " (σ must be a finite number >= 0)");
  }
  if (noise.source == RangeNoiseModel::Source::depth_quadratic && !(usable(noise.a) && usable(noise.b))) {
    throw std::invalid_argument("range sensor model: σ(z) = a + b·z² with a = " + std::to_string(noise.a) + ", b = " +
                                std::to_string(noise.b) + " (both must be finite numbers >= 0)");
  }
}

ScanBuildStats buildScan(const Observation3DRangeScan& obs, const Pose3D& robotPose, const Eigen::Vector3d& mapOrigin,
                         const ScanFields& fields, const RangeNoiseModel& noise, Scan& out) {
  obs.load();
  const Pose3D T = Pose3D(mapOrigin.x(), mapOrigin.y(), mapOrigin.z()).inverse() + robotPose + obs.sensorPose;
  out.clear();
  out.origin = T.translation().cast<float>();
  if (!obs.hasPoints3D && !obs.hasRangeImage) {
    throw std::invalid_argument("insertObservationInto: the observation has neither 3D points nor a range image");
  }
  ScanBuildStats stats = pointsIntoScan(obs, T, fields, noise, out);
  freeRaysIntoScan(obs, T, out, stats);
  finishEndVoxels(fields, out);
  return stats;
}

ScanBuildStats buildScan(const WorldPoints& world, const Eigen::Vector3d& mapOrigin, const ScanFields& fields, Scan& out) {
  out.clear();
  const auto inMapFrame = [&](const Eigen::Vector3f& p) { return (p.cast<double>() - mapOrigin).cast<float>(); };
  out.origin = inMapFrame(world.origin);
  out.points.reserve(world.points.size());
  ScanBuildStats stats;
  for (const Eigen::Vector3f& p : world.points) {
    if (!p.allFinite()) {
      ++stats.invalid;
      continue;
    }
    out.points.push_back(inMapFrame(p));
  }
  stats.points = out.points.size();
  if (fields.sigmas) out.sigmas.assign(out.points.size(), 0.0f);
  finishEndVoxels(fields, out);
  return stats;
}

}  // namespace rangemap

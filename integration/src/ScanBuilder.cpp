#include <rangemap/integration/ScanBuilder.h>

#include <rangemap/observation/DepthProjection.h>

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

RGB8 colourOf(const cv::Mat& img, int r, int c) {
  if (r < 0 || c < 0 || r >= img.rows || c >= img.cols) return {255, 255, 255};
  if (img.type() == CV_8UC3) {
    const auto& p = img.at<cv::Vec3b>(r, c);
    return {p[2], p[1], p[0]};
  }
  if (img.type() == CV_8UC1) {
    const auto g = img.at<std::uint8_t>(r, c);
    return {g, g, g};
  }
  return {255, 255, 255};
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
  const bool precomputed_colours = colours && obs.points3D_rgb.size() == n && obs.hasPoints3D;
  const bool same_pixel = colours && obs.doDepthAndIntensityCamerasCoincide() && pcol;
  out.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!isValidPoint(px[i], py[i], pz[i])) {
      ++stats.invalid;
      continue;
    }
    out.points.emplace_back(R * Eigen::Vector3f(px[i], py[i], pz[i]) + t);
    if (fields.sigmas) out.sigmas.push_back(sigmaOf(noise, obs.stdError, px[i]));
    if (precomputed_colours) {
      out.colours.push_back(obs.points3D_rgb[i]);
    } else if (same_pixel) {
      out.colours.push_back(colourOf(obs.intensityImage, prow[i], pcol[i]));
    } else if (colours) {
      // Separate cameras: project into the intensity camera (as computePointColours does).
      const Eigen::Vector3d q = obs.relativePoseIntensityWRTDepth.inverseComposePoint(Eigen::Vector3d(px[i], py[i], pz[i]));
      const TCamera& ci = obs.cameraParamsIntensity;
      const int c = q.z() > 0 ? static_cast<int>(std::lround(ci.cx + ci.fx * q.x() / q.z())) : -1;
      const int r = q.z() > 0 ? static_cast<int>(std::lround(ci.cy + ci.fy * q.y() / q.z())) : -1;
      out.colours.push_back(colourOf(obs.intensityImage, r, c));
    }
  }
  stats.points = out.points.size();
  return stats;
}

}  // namespace rangemap

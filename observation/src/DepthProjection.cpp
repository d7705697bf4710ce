#include <rangemap/observation/DepthProjection.h>

#include "ProjectionKernels.h"

#include <algorithm>
#include <atomic>

#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace rangemap {
namespace {

/// Everything that changes a pixel direction; distortion coefficients only when they are used.
struct LutKey {
  int width = 0, height = 0;
  bool range_is_depth = true;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 8> dist{};

  LutKey(const TCamera& cam, int w, int h, bool depth)
      : width(w), height(h), range_is_depth(depth), fx(cam.fx), fy(cam.fy), cx(cam.cx), cy(cam.cy) {
    if (cam.hasDistortion()) dist = cam.dist;
  }
  bool operator==(const LutKey& o) const {
    return width == o.width && height == o.height && range_is_depth == o.range_is_depth &&
           std::memcmp(&fx, &o.fx, sizeof(double) * 4) == 0 && dist == o.dist;
  }
};

struct LutKeyHash {
  std::size_t operator()(const LutKey& k) const {
    std::size_t h = std::hash<int>()(k.width) * 31 + std::hash<int>()(k.height);
    h = h * 31 + (k.range_is_depth ? 1 : 0);
    for (double v : {k.fx, k.fy, k.cx, k.cy}) h = h * 1000003u ^ std::hash<double>()(v);
    for (double v : k.dist) h = h * 1000003u ^ std::hash<double>()(v);
    return h;
  }
};

// Bounded so a process cycling through many cameras does not grow without limit; a 640×480
// table is 3.7 MB.
constexpr std::size_t kMaxCachedLuts = 16;

std::atomic<ProjectionKernel> g_kernel{ProjectionKernel::automatic};

struct LutCache {
  std::mutex mutex;
  std::unordered_map<LutKey, std::shared_ptr<const ProjectionLUT>, LutKeyHash> tables;
};

LutCache& lutCache() {
  static LutCache cache;
  return cache;
}

template <bool kTransform>
inline void emitPoint(float px, float py, float pz, int r, int c, const Eigen::Matrix3f& R,
                      const Eigen::Vector3f& t, const PointArrays& out, std::size_t n) {
  if constexpr (kTransform) {
    const float wx = R(0, 0) * px + R(0, 1) * py + R(0, 2) * pz + t.x();
    const float wy = R(1, 0) * px + R(1, 1) * py + R(1, 2) * pz + t.y();
    const float wz = R(2, 0) * px + R(2, 1) * py + R(2, 2) * pz + t.z();
    px = wx, py = wy, pz = wz;
  }
  out.x[n] = px;
  out.y[n] = py;
  out.z[n] = pz;
  if (out.col) {
    out.col[n] = static_cast<std::uint16_t>(c);
    out.row[n] = static_cast<std::uint16_t>(r);
  }
}

inline bool isValidRange(float d) { return d > 0.0f && d < std::numeric_limits<float>::infinity(); }

template <bool kTransform>
std::size_t projectWithoutLut(const RangeImage& range, const TCamera& cam, bool range_is_depth,
                              const PointArrays& out, const Eigen::Matrix3f& R,
                              const Eigen::Vector3f& t) {
  std::size_t n = 0;
  for (int r = 0; r < range.rows(); ++r) {
    for (int c = 0; c < range.cols(); ++c) {
      const float d = range(r, c);
      if (!isValidRange(d)) continue;
      const Eigen::Vector3f k = pixelDirection(cam, r, c, range_is_depth);
      emitPoint<kTransform>(d * k.x(), d * k.y(), d * k.z(), r, c, R, t, out, n++);
    }
  }
  return n;
}

}  // namespace

Eigen::Vector3f pixelDirection(const TCamera& cam, int r, int c, bool range_is_depth) {
  if (!cam.hasDistortion()) {
    // MRPT computes these in float; doing the same reproduces its stored clouds to one float ulp.
    const float ky = (static_cast<float>(cam.cx) - static_cast<float>(c)) / static_cast<float>(cam.fx);
    const float kz = (static_cast<float>(cam.cy) - static_cast<float>(r)) / static_cast<float>(cam.fy);
    if (range_is_depth) return {1.0f, ky, kz};
    const Eigen::Vector3d k(1.0, ky, kz);
    return (k / k.norm()).cast<float>();
  }
  const Eigen::Vector2d u = undistortPlumbBob(cam, (c - cam.cx) / cam.fx, (r - cam.cy) / cam.fy);
  Eigen::Vector3d k(1.0, -u.x(), -u.y());
  if (!range_is_depth) k /= k.norm();
  return k.cast<float>();
}

void checkProjectable(const TCamera& cam, Eigen::Index width, Eigen::Index height) {
  if (!cam.isValid()) {
    throw std::invalid_argument("cameraParams cannot project: fx=" + std::to_string(cam.fx) +
                                " fy=" + std::to_string(cam.fy) +
                                " (fx and fy must be > 0, every parameter finite)");
  }
  if (cam.distortion == DistortionModel::kannala_brandt) {
    throw std::invalid_argument("cameraParams: the kannala_brandt distortion model is not supported");
  }
  if (width > 65535 || height > 65535) {
    throw std::invalid_argument("range image of " + std::to_string(width) + "x" +
                                std::to_string(height) + " exceeds 65535 pixels a side");
  }
}

ProjectionLUT::ProjectionLUT(const TCamera& cam, int width, int height, bool range_is_depth)
    : width_(width), height_(height) {
  checkProjectable(cam, width, height);
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  kx_.resize(n);
  ky_.resize(n);
  kz_.resize(n);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const Eigen::Vector3f k = pixelDirection(cam, r, c, range_is_depth);
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(c);
      kx_[i] = k.x();
      ky_[i] = k.y();
      kz_[i] = k.z();
    }
  }
  unit_x_ = std::all_of(kx_.begin(), kx_.end(), [](float v) { return v == 1.0f; });
  if (range_is_depth && !cam.hasDistortion()) {
    ky_col_.assign(ky_.begin(), ky_.begin() + width);
    kz_row_.resize(static_cast<std::size_t>(height));
    for (int r = 0; r < height; ++r) kz_row_[static_cast<std::size_t>(r)] = kz_[static_cast<std::size_t>(r) * static_cast<std::size_t>(width)];
  }
}

std::shared_ptr<const ProjectionLUT> ProjectionLUT::get(const TCamera& cam, int width, int height,
                                                        bool range_is_depth) {
  checkProjectable(cam, width, height);
  const LutKey key(cam, width, height, range_is_depth);
  LutCache& cache = lutCache();
  {
    std::lock_guard lock(cache.mutex);
    if (auto it = cache.tables.find(key); it != cache.tables.end()) return it->second;
  }
  // Built outside the lock: a 640×480 table takes milliseconds and other cameras need not wait.
  auto lut = std::make_shared<const ProjectionLUT>(cam, width, height, range_is_depth);
  std::lock_guard lock(cache.mutex);
  if (cache.tables.size() >= kMaxCachedLuts) cache.tables.clear();
  return cache.tables.emplace(key, std::move(lut)).first->second;
}

void ProjectionLUT::clearCache() {
  std::lock_guard lock(lutCache().mutex);
  lutCache().tables.clear();
}

std::size_t ProjectionLUT::cacheSize() {
  std::lock_guard lock(lutCache().mutex);
  return lutCache().tables.size();
}

std::size_t projectRangeImage(const RangeImage& range, const TCamera& cam, bool range_is_depth,
                              bool use_lut, const PointArrays& out, const Eigen::Isometry3f* T) {
  checkProjectable(cam, range.cols(), range.rows());
  if (range.size() == 0) return 0;
  const Eigen::Matrix3f R = T ? Eigen::Matrix3f(T->linear()) : Eigen::Matrix3f::Identity();
  const Eigen::Vector3f t = T ? Eigen::Vector3f(T->translation()) : Eigen::Vector3f::Zero();
  if (!use_lut) {
    return T ? projectWithoutLut<true>(range, cam, range_is_depth, out, R, t)
             : projectWithoutLut<false>(range, cam, range_is_depth, out, R, t);
  }
  const auto lut = ProjectionLUT::get(cam, static_cast<int>(range.cols()),
                                      static_cast<int>(range.rows()), range_is_depth);
  Eigen::Matrix<float, 3, 3, Eigen::RowMajor> R_rows = R;
  const detail::LutKernelInput in{range.data(), static_cast<int>(range.cols()),
                                  static_cast<int>(range.rows()), lut->unitX() ? nullptr : lut->kx(),
                                  lut->ky(), lut->kz(), lut->separable() ? lut->kyColumn() : nullptr,
                                  lut->separable() ? lut->kzRow() : nullptr,
                                  T ? R_rows.data() : nullptr, T ? t.data() : nullptr};
  return activeProjectionKernel() == ProjectionKernel::avx512 ? detail::projectLutAvx512(in, out)
                                                              : detail::projectLutScalar(in, out);
}

void setProjectionKernel(ProjectionKernel kernel) {
  if (kernel == ProjectionKernel::avx512 && !detail::cpuHasAvx512()) {
    throw std::invalid_argument("setProjectionKernel: this CPU has no AVX-512");
  }
  g_kernel = kernel;
}

ProjectionKernel activeProjectionKernel() {
  const ProjectionKernel k = g_kernel;
  if (k != ProjectionKernel::automatic) return k;
  static const bool avx512 = detail::cpuHasAvx512();
  return avx512 ? ProjectionKernel::avx512 : ProjectionKernel::scalar;
}

}  // namespace rangemap

#include <rangemap/observation/DepthProjection.h>

#include "ProjectionKernels.h"

#include <rangemap/core/KernelLevel.h>

#include <algorithm>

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

/// A table is built once, by the first thread that asks for it, outside the cache's lock (a
/// distorted camera's table takes milliseconds; other cameras need not wait); threads asking for
/// the same one meanwhile wait for it instead of building copies.
struct LutEntry {
  std::once_flag built;
  std::shared_ptr<const ProjectionLUT> table;
};

struct LutCache {
  std::mutex mutex;
  std::unordered_map<LutKey, std::shared_ptr<LutEntry>, LutKeyHash> tables;
};

LutCache& lutCache() {
  static LutCache cache;
  return cache;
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
  return pixelDirectionInDouble(cam, r, c, range_is_depth).cast<float>();
}

Eigen::Vector3d pixelDirectionInDouble(const TCamera& cam, int r, int c, bool range_is_depth) {
  Eigen::Vector3d k;
  if (cam.hasDistortion()) {
    const Eigen::Vector2d u = undistortPlumbBob(cam, (c - cam.cx) / cam.fx, (r - cam.cy) / cam.fy);
    k = Eigen::Vector3d(1.0, -u.x(), -u.y());
  } else {
    k = Eigen::Vector3d(1.0, (cam.cx - c) / cam.fx, (cam.cy - r) / cam.fy);
  }
  if (!range_is_depth) k /= k.norm();
  return k;
}

void checkProjectable(const TCamera& cam, Eigen::Index width, Eigen::Index height) {
  if (!cam.isValid()) {
    throw std::invalid_argument("cameraParams cannot project: fx=" + std::to_string(cam.fx) +
                                " fy=" + std::to_string(cam.fy) +
                                " (fx and fy must be non-zero, every parameter finite)");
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
  if (range_is_depth && !cam.hasDistortion()) {
    // ky depends on the column only and kz on the row only, and kx is 1: a row and a column
    // hold the whole table.
    unit_x_ = true;
    ky_col_.resize(static_cast<std::size_t>(width));
    kz_row_.resize(static_cast<std::size_t>(height));
    for (int c = 0; c < width; ++c) ky_col_[static_cast<std::size_t>(c)] = pixelDirection(cam, 0, c, true).y();
    for (int r = 0; r < height; ++r) kz_row_[static_cast<std::size_t>(r)] = pixelDirection(cam, r, 0, true).z();
    return;
  }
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
}

Eigen::Vector3f ProjectionLUT::direction(int r, int c) const {
  if (separable()) return {1.0f, ky_col_[static_cast<std::size_t>(c)], kz_row_[static_cast<std::size_t>(r)]};
  const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(c);
  return {kx_[i], ky_[i], kz_[i]};
}

std::shared_ptr<const ProjectionLUT> ProjectionLUT::get(const TCamera& cam, int width, int height,
                                                        bool range_is_depth) {
  checkProjectable(cam, width, height);
  const LutKey key(cam, width, height, range_is_depth);
  LutCache& cache = lutCache();
  std::shared_ptr<LutEntry> entry;
  {
    std::lock_guard lock(cache.mutex);
    auto it = cache.tables.find(key);
    if (it == cache.tables.end()) {
      if (cache.tables.size() >= kMaxCachedLuts) cache.tables.clear();
      it = cache.tables.emplace(key, std::make_shared<LutEntry>()).first;
    }
    entry = it->second;
  }
  std::call_once(entry->built, [&] { entry->table = std::make_shared<const ProjectionLUT>(cam, width, height, range_is_depth); });
  return entry->table;
}

void ProjectionLUT::clearCache() {
  std::lock_guard lock(lutCache().mutex);
  lutCache().tables.clear();
}

std::size_t ProjectionLUT::cacheSize() {
  std::lock_guard lock(lutCache().mutex);
  return lutCache().tables.size();
}

namespace {

/// Rows [row_begin, row_end) (inside the image) through the table's kernels: the inputs of those
/// rows alone, as if they were an image of their own.
std::size_t projectRows(const RangeImage& range, const ProjectionLUT& lut, int row_begin, int row_end, const PointArrays& out,
                        const Eigen::Isometry3f* T) {
  const int W = static_cast<int>(range.cols());
  const std::size_t skip = std::size_t(row_begin) * std::size_t(W);
  Eigen::Matrix<float, 3, 3, Eigen::RowMajor> R;
  Eigen::Vector3f t;
  if (T) R = T->linear(), t = T->translation();
  // The separable form has no planes (null): only pointers to something are moved.
  const auto rows = [](const float* plane, std::size_t offset) { return plane ? plane + offset : nullptr; };
  const detail::LutKernelInput in{range.data() + skip, W, row_end - row_begin, lut.unitX() ? nullptr : rows(lut.kx(), skip),
                                  rows(lut.ky(), skip), rows(lut.kz(), skip), lut.separable() ? lut.kyColumn() : nullptr,
                                  lut.separable() ? lut.kzRow() + row_begin : nullptr, T ? R.data() : nullptr,
                                  T ? t.data() : nullptr};
  const std::size_t n = kernelsMayUse(KernelLevel::avx512) ? detail::projectLutAvx512(in, out) : detail::projectLutScalar(in, out);
  if (out.row && row_begin > 0) {
    for (std::size_t i = 0; i < n; ++i) out.row[i] = static_cast<std::uint16_t>(out.row[i] + row_begin);
  }
  return n;
}

}  // namespace

std::size_t projectRangeImage(const RangeImage& range, const TCamera& cam, bool range_is_depth,
                              bool use_lut, const PointArrays& out, const Eigen::Isometry3f* T) {
  checkProjectable(cam, range.cols(), range.rows());
  if (range.size() == 0) return 0;
  const int W = static_cast<int>(range.cols()), H = static_cast<int>(range.rows());
  // Without the cache the table is built for this call alone: each direction is still computed
  // once, by the same function, so both ways give the same bits through the same kernels.
  const std::shared_ptr<const ProjectionLUT> lut =
      use_lut ? ProjectionLUT::get(cam, W, H, range_is_depth) : std::make_shared<const ProjectionLUT>(cam, W, H, range_is_depth);
  return projectRows(range, *lut, 0, H, out, T);
}

std::size_t projectRangeImageRows(const RangeImage& range, const ProjectionLUT& lut, int row_begin, int row_end,
                                  const PointArrays& out, const Eigen::Isometry3f* T) {
  const int H = static_cast<int>(range.rows());
  if (lut.width() != range.cols() || lut.height() != H) {
    throw std::invalid_argument("projectRangeImageRows: a " + std::to_string(lut.width()) + "x" + std::to_string(lut.height()) +
                                " table for a " + std::to_string(range.cols()) + "x" + std::to_string(H) + " image");
  }
  row_begin = std::clamp(row_begin, 0, H);
  row_end = std::clamp(row_end, row_begin, H);
  if (range.size() == 0 || row_begin == row_end) return 0;
  return projectRows(range, lut, row_begin, row_end, out, T);
}

}  // namespace rangemap

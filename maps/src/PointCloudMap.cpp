#include <rangemap/maps/PointCloudMap.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rangemap {
namespace {

constexpr RGB8 kWhite{255, 255, 255};

std::uint64_t packCell(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kOffset = 1 << 20, kMask = (1 << 21) - 1;
  return (std::uint64_t((z + kOffset) & kMask) << 42) | (std::uint64_t((y + kOffset) & kMask) << 21) |
         std::uint64_t((x + kOffset) & kMask);
}

}  // namespace

PointCloudMap::PointCloudMap(const PointCloudMapOptions& options, const Eigen::Vector3d& map_origin)
    : options_(options), map_origin_(map_origin) {
  if (options_.fuseWithExisting && !(options_.minDistBetweenLaserPoints > 0)) {
    throw std::invalid_argument("PointCloudMap: fuseWithExisting needs minDistBetweenLaserPoints > 0");
  }
}

void PointCloudMap::clear() {
  points_.clear();
  colours_.clear();
  fused_counts_.clear();
  cells_.clear();
}

std::uint64_t PointCloudMap::cellOf(const Eigen::Vector3f& p) const {
  const double inv = 1.0 / options_.minDistBetweenLaserPoints;
  return packCell(std::int64_t(std::floor(p.x() * inv)), std::int64_t(std::floor(p.y() * inv)),
                  std::int64_t(std::floor(p.z() * inv)));
}

void PointCloudMap::append(const Eigen::Vector3f& p, const RGB8& c) {
  if (options_.fuseWithExisting) cells_[cellOf(p)].push_back(static_cast<std::uint32_t>(points_.size()));
  points_.push_back(p);
  if (options_.colour) colours_.push_back(c);
  if (options_.fuseWithExisting && options_.fusion == PointFusion::count_weighted_mean) fused_counts_.push_back(1);
}

namespace {

/// The mean colour of n points from that of the first n − 1 and the n-th, rounded per channel.
RGB8 runningMean(const RGB8& mean, const RGB8& c, std::uint32_t n) {
  auto channel = [n](std::uint8_t m, std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(double(m) + (double(v) - double(m)) / double(n)));
  };
  return RGB8{channel(mean.r, c.r), channel(mean.g, c.g), channel(mean.b, c.b)};
}

}  // namespace

void PointCloudMap::fuse(const Eigen::Vector3f& p, const RGB8& c) {
  const float d = options_.minDistBetweenLaserPoints;
  const double inv = 1.0 / d;
  const std::int64_t cx = std::int64_t(std::floor(p.x() * inv)), cy = std::int64_t(std::floor(p.y() * inv)),
                     cz = std::int64_t(std::floor(p.z() * inv));
  std::uint32_t best = 0;
  float best_d2 = d * d;
  bool found = false;
  for (std::int64_t dz = -1; dz <= 1; ++dz) {
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = cells_.find(packCell(cx + dx, cy + dy, cz + dz));
        if (it == cells_.end()) continue;
        for (std::uint32_t i : it->second) {
          const float d2 = (points_[i] - p).squaredNorm();
          if (d2 <= best_d2) best = i, best_d2 = d2, found = true;
        }
      }
    }
  }
  if (!found) return append(p, c);
  // The fused point may move to another cell.
  const std::uint64_t old_cell = cellOf(points_[best]);
  if (options_.fusion == PointFusion::pairwise_mean) {
    points_[best] = 0.5f * (points_[best] + p);
    if (options_.colour) {
      RGB8& o = colours_[best];
      o = RGB8{std::uint8_t((o.r + c.r + 1) / 2), std::uint8_t((o.g + c.g + 1) / 2), std::uint8_t((o.b + c.b + 1) / 2)};
    }
  } else {
    const std::uint32_t n = ++fused_counts_[best];
    points_[best] += (p - points_[best]) / float(n);
    if (options_.colour) colours_[best] = runningMean(colours_[best], c, n);
  }
  const std::uint64_t new_cell = cellOf(points_[best]);
  if (new_cell != old_cell) {
    std::erase(cells_[old_cell], best);
    cells_[new_cell].push_back(best);
  }
}

bool PointCloudMap::insertScan(const Scan& scan, InsertStats* stats) {
  if (options_.isPlanarMap || scan.points.empty()) return false;
  const float min_d2 = options_.minDistBetweenLaserPoints > 0
                           ? options_.minDistBetweenLaserPoints * options_.minDistBetweenLaserPoints
                           : -1.0f;
  const std::size_t before = points_.size();
  std::size_t kept = 0;
  Eigen::Vector3f last = scan.points.front();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3f& p = scan.points[i];
    const RGB8 c = scan.hasColours() ? scan.colours[i] : kWhite;
    // Decimation by distance to the last point kept; the scan's last point is always kept.
    const bool keep = i == 0 || (p - last).squaredNorm() > min_d2 || i + 1 == scan.size();
    if (!keep) continue;
    last = p;
    ++kept;
    options_.fuseWithExisting ? fuse(p, c) : append(p, c);
  }
  if (stats) {
    stats->points += scan.size();
    stats->occupied_updates += kept;
  }
  return points_.size() != before || kept > 0;
}

void PointCloudMap::voxelDownsample(double leaf) {
  if (!(leaf > 0)) throw std::invalid_argument("voxelDownsample: leaf must be > 0");
  const double inv = 1.0 / leaf;
  // Sum per cell in a hash map (cells are few next to points), then emit cells in key order.
  struct Sum {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    std::uint32_t n = 0;
  };
  std::unordered_map<std::uint64_t, Sum> cells;
  cells.reserve(points_.size() / 16 + 16);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3f& p = points_[i];
    Sum& s = cells[packCell(std::int64_t(std::floor(p.x() * inv)), std::int64_t(std::floor(p.y() * inv)),
                            std::int64_t(std::floor(p.z() * inv)))];
    s.p += p.cast<double>();
    if (options_.colour) s.c += Eigen::Vector3d(colours_[i].r, colours_[i].g, colours_[i].b);
    ++s.n;
  }
  std::vector<std::pair<std::uint64_t, const Sum*>> order;
  order.reserve(cells.size());
  for (const auto& [key, sum] : cells) order.emplace_back(key, &sum);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Eigen::Vector3f> out;
  std::vector<RGB8> out_colours;
  out.reserve(order.size());
  for (const auto& [key, sum] : order) {
    const double n = double(sum->n);
    out.push_back((sum->p / n).cast<float>());
    if (options_.colour) {
      out_colours.push_back(RGB8{std::uint8_t(std::lround(sum->c.x() / n)), std::uint8_t(std::lround(sum->c.y() / n)),
                                 std::uint8_t(std::lround(sum->c.z() / n))});
    }
  }
  points_.swap(out);
  colours_.swap(out_colours);
  if (options_.fuseWithExisting) {
    cells_.clear();
    for (std::size_t i = 0; i < points_.size(); ++i) cells_[cellOf(points_[i])].push_back(static_cast<std::uint32_t>(i));
    // A centroid counts as one point for later fusion: the cells' counts are not kept.
    if (options_.fusion == PointFusion::count_weighted_mean) fused_counts_.assign(points_.size(), 1);
  }
}

}  // namespace rangemap

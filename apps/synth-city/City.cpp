#include "City.h"

#include <algorithm>

namespace rangemap::synth {
namespace {

constexpr double kSidewalk = 3.0;

/// Buildings on a grid of lots inside the block's sidewalk; some lots stay empty (yards).
void addBuildings(City& city, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, Random& rng) {
  const int nx = 1 + rng.below(3), ny = 1 + rng.below(3);
  const Eigen::Vector2d inner_lo = lo.array() + kSidewalk, inner_hi = hi.array() - kSidewalk;
  const Eigen::Vector2d lot = (inner_hi - inner_lo).cwiseQuotient(Eigen::Vector2d(nx, ny));
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      if (rng.chance(0.1)) continue;
      const Eigen::Vector2d a = inner_lo + lot.cwiseProduct(Eigen::Vector2d(i, j));
      const double setback = rng.uniform(0.0, 2.0), height = rng.uniform(6.0, 40.0);
      city.boxes.push_back({Eigen::Vector3d(a.x() + setback, a.y() + setback, 0.0),
                            Eigen::Vector3d(a.x() + lot.x() - setback, a.y() + lot.y() - setback, height), Material::building});
    }
  }
}

/// Trees on the sidewalk and cars at the kerb along one edge of a block, from `from` to `to`
/// (the kerb line); `out` points from the block into the street.
void addStreetside(City& city, const Eigen::Vector2d& from, const Eigen::Vector2d& to, const Eigen::Vector2d& out, Random& rng) {
  const double length = (to - from).norm();
  const Eigen::Vector2d along = (to - from) / length;
  for (double s = rng.uniform(2.0, 6.0); s < length - 2.0; s += rng.uniform(8.0, 12.0)) {
    if (!rng.chance(0.7)) continue;
    const Eigen::Vector2d at = from + s * along - out * (kSidewalk / 2);
    const double trunk = rng.uniform(2.0, 3.5), crown = rng.uniform(1.5, 3.0);
    city.trees.push_back({at, rng.uniform(0.15, 0.3), trunk, crown, trunk + crown * 0.8});
  }
  for (double s = rng.uniform(1.0, 4.0); s < length - 5.0; s += rng.uniform(5.5, 8.0)) {
    if (!rng.chance(0.5)) continue;
    const Eigen::Vector2d a = from + s * along + out * 0.3, b = from + (s + 4.4) * along + out * 2.1;
    const Eigen::Vector2d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    city.boxes.push_back({Eigen::Vector3d(lo.x(), lo.y(), 0.15), Eigen::Vector3d(hi.x(), hi.y(), rng.uniform(1.4, 1.8)), Material::car});
  }
}

}  // namespace

City makeCity(const CityOptions& options) {
  City city{options, {}, {}};
  Random rng(options.seed);
  const double p = options.pitch(), half = options.street_width / 2;
  for (int i = 0; i < options.blocks_x; ++i) {
    for (int j = 0; j < options.blocks_y; ++j) {
      const Eigen::Vector2d lo(i * p + half, j * p + half), hi = lo.array() + options.block_size;
      addBuildings(city, lo, hi, rng);
      addStreetside(city, lo, {hi.x(), lo.y()}, {0, -1}, rng);
      addStreetside(city, {hi.x(), lo.y()}, hi, {1, 0}, rng);
      addStreetside(city, hi, {lo.x(), hi.y()}, {0, 1}, rng);
      addStreetside(city, {lo.x(), hi.y()}, lo, {-1, 0}, rng);
    }
  }
  return city;
}

}  // namespace rangemap::synth

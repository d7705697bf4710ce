#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace rangemap {

/// How an end point updates the map.
enum class SensorModel {
  /// OctoMap's: the end point's voxel gets one hit, every voxel the ray crosses before it one
  /// miss.
  point_hit,
  /// The end point's range is uncertain by σ (the scan's per-point sigmas): voxels along the
  /// ray within `sigma_extent`·σ of the measured range get a hit weighted by the Gaussian of
  /// their distance to it, and free space stops `sigma_extent`·σ short of the surface.
  range_uncertainty,
};

/// Occupancy update parameters, with OctoMap's defaults. Probabilities are turned into
/// log-odds l = log(p / (1 − p)); a voxel's log-odds is clamped to [l(clamp_min), l(clamp_max)].
struct OccupancyOptions {
  double resolution = 0.1;       ///< voxel edge, metres
  double max_range_m = -1.0;     ///< rays longer than this are cut and free only; < 0: no limit
  double prob_hit = 0.7;         ///< update of an occupied measurement
  double prob_miss = 0.4;        ///< update of a free measurement
  double clamp_min = 0.1192;     ///< lower clamping probability
  double clamp_max = 0.971;      ///< upper clamping probability
  double occupancy_threshold = 0.5;  ///< p ≥ this is occupied
  SensorModel sensor_model = SensorModel::point_hit;
  double sigma_extent = 2.0;     ///< range_uncertainty: half-width of the hit band, in σ

  bool operator==(const OccupancyOptions&) const = default;

  /// Throws std::invalid_argument naming the first parameter out of range.
  void validate() const {
    auto check = [](bool ok, const char* what) {
      if (!ok) throw std::invalid_argument(std::string("OccupancyOptions: ") + what);
    };
    check(std::isfinite(resolution) && resolution > 0, "resolution must be > 0");
    check(std::isfinite(max_range_m), "max_range_m must be finite (negative for no limit)");
    check(prob_hit > 0.5 && prob_hit < 1, "prob_hit must be in (0.5, 1)");
    check(prob_miss > 0 && prob_miss < 0.5, "prob_miss must be in (0, 0.5)");
    check(clamp_min > 0 && clamp_min < 0.5 && clamp_max > 0.5 && clamp_max < 1,
          "clamping must satisfy 0 < clamp_min < 0.5 < clamp_max < 1");
    check(occupancy_threshold > 0 && occupancy_threshold < 1, "occupancy_threshold must be in (0, 1)");
    check(sigma_extent > 0 && std::isfinite(sigma_extent), "sigma_extent must be > 0");
  }
};

/// log(p / (1 − p)).
inline float logOdds(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }
/// 1 / (1 + exp(−l)).
inline double probability(float log_odds) { return 1.0 / (1.0 + std::exp(-static_cast<double>(log_odds))); }

/// What a voxel is known to be.
enum class Occupancy { unknown, free, occupied };

}  // namespace rangemap

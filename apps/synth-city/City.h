#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace rangemap::synth {

/// The layout of a synthetic city: a grid of blocks between streets.
struct CityOptions {
  int blocks_x = 4, blocks_y = 4;
  double block_size = 60.0;    ///< metres, kerb to kerb
  double street_width = 14.0;  ///< metres between the kerbs of facing blocks
  std::uint64_t seed = 1;

  double pitch() const { return block_size + street_width; }
};

/// What a LiDAR return reflects (KITTI's fourth number).
enum class Material : std::uint8_t { ground, building, tree, car };

/// An axis-aligned box: a building or a parked car.
struct Box {
  Eigen::Vector3d lo, hi;
  Material material;
};

/// A tree: a vertical trunk and a round crown.
struct Tree {
  Eigen::Vector2d at;
  double trunk_radius, trunk_height, crown_radius, crown_z;
};

/// Buildings on lots of each block behind a sidewalk, trees along the sidewalks, cars parked at
/// the kerbs; the ground is the plane z = 0. Street centre lines run along x = i·pitch and
/// y = j·pitch. Deterministic: the same options give the same city on any machine.
struct City {
  CityOptions options;
  std::vector<Box> boxes;
  std::vector<Tree> trees;
};

City makeCity(const CityOptions& options);

/// splitmix64: a small generator whose sequence is the same everywhere (std's distributions are
/// not specified to the bit).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }
  bool chance(double p) { return uniform(0, 1) < p; }
  int below(int n) { return int(next() % std::uint64_t(n)); }

 private:
  std::uint64_t state_;
};

}  // namespace rangemap::synth

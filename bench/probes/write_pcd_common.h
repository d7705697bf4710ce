#pragma once
// The cloud both .pcd probes write: 1000 points of a small helix, in world coordinates.
#include <cmath>
#include <cstddef>

namespace rangemap::probe {
constexpr std::size_t kPoints = 1000;
inline float helixX(std::size_t i) { return std::cos(float(i) * 0.01f); }
inline float helixY(std::size_t i) { return std::sin(float(i) * 0.01f); }
inline float helixZ(std::size_t i) { return float(i) * 0.001f; }
}  // namespace rangemap::probe

#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

// What the child process that runs OpenVDB's reader hands back through a pipe: the map's
// header, then its voxels, then an end mark (or an error message). Native byte order: both ends
// are the same program.

namespace rangemap::io::detail {

struct VdbMapHeader {
  double resolution, max_range_m, prob_hit, prob_miss, clamp_min, clamp_max, occupancy_threshold, sigma_extent;
  std::array<double, 3> origin;
  bool range_uncertainty, discretize, colour, projective;
};

/// One voxel as the grids hold it (values checked by the reader, not here).
struct VdbVoxel {
  std::array<int, 3> index;
  float log_odds;
  float hit_count;
  bool has_colour;
  std::array<float, 3> colour;
};

enum class VdbRecord : std::uint8_t { header = 'H', voxel = 'V', end = 'E', error = 'X' };

/// Where OpenVDB's reader (in the module, VdbModule.h) hands a file's header and voxels, in
/// that order.
class VdbRecordSink {
 public:
  virtual void header(const VdbMapHeader& h) = 0;
  virtual void voxel(const VdbVoxel& v) = 0;

 protected:
  ~VdbRecordSink() = default;
};

}  // namespace rangemap::io::detail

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

/// Buffered writes of records to a file descriptor (the pipe's write end).
class VdbVoxelWriter {
 public:
  explicit VdbVoxelWriter(int fd) : fd_(fd) {}
  void header(const VdbMapHeader& h) { record(VdbRecord::header, &h, sizeof h); }
  void voxel(const VdbVoxel& v) { record(VdbRecord::voxel, &v, sizeof v); }
  void end() {
    record(VdbRecord::end, nullptr, 0);
    flush();
  }
  void error(const std::string& message);
  void flush();

 private:
  void record(VdbRecord kind, const void* data, std::size_t size);
  int fd_;
  std::vector<char> buffer_;
};

/// In a forked child of readVdb: reads the .vdb's bytes with OpenVDB and writes the records to
/// `fd`, under a memory and a CPU-time limit, and exits without running the parent's destructors.
[[noreturn]] void runVdbReaderChild(const std::string& bytes, int fd, int parent_pid);

/// OpenVDB's type registry, set up once in the parent so that each child inherits it.
void initializeVdb();

/// Reads the grids of a .vdb (its bytes) with OpenVDB and writes them as records (VdbFile.cpp).
/// Throws on anything OpenVDB or the checks of the grids refuse.
void streamVoxelsOfVdb(const std::string& bytes, VdbVoxelWriter& out);

}  // namespace rangemap::io::detail

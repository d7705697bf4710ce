#include <rangemap/maps/io/VdbFile.h>

#include "VdbReaderChild.h"

#include <rangemap/files/CompressedInputFile.h>
#include <rangemap/files/FileError.h>
#include <rangemap/maps/VoxelCloud.h>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>

// readVdb: OpenVDB's reader trusts its input (a flipped byte can end in an assertion, a huge
// allocation or an endless loop), so it runs in a forked child (VdbReaderChild.cpp), and the
// parent waits for its records with a time limit and checks every value before it reaches the map.

namespace rangemap::io {

namespace {

using detail::VdbMapHeader;
using detail::VdbRecord;
using detail::VdbVoxel;

/// How long the parent waits for the child's next record: it grows with the file (a large map
/// takes longer to parse before its first record).
int secondsWithoutProgress(std::size_t file_bytes) { return 15 + int(file_bytes >> 20); }

/// The most voxels a .vdb of this size can hold: each leaf of at most 512 voxels costs at least
/// its 64-byte value mask in the file.
std::size_t mostVoxelsIn(std::size_t file_bytes) { return 8 * file_bytes + 4096; }

/// The fixed header OpenVDB writes first (magic, file and library versions, grid-offsets flag,
/// UUID), checked with offsets before anything else sees the file.
void checkVdbHeader(const std::string& path, const std::string& bytes) {
  auto fail = [&](const std::string& what, std::size_t offset) { throw FileError(path, what, offset); };
  constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 4 + 1 + 36;
  if (bytes.size() < kHeaderBytes) fail("is " + std::to_string(bytes.size()) + " bytes, shorter than a .vdb header", bytes.size());
  std::int64_t magic;
  std::uint32_t version;
  std::memcpy(&magic, bytes.data(), sizeof magic);
  std::memcpy(&version, bytes.data() + 8, sizeof version);
  if (magic != 0x56444220) fail("is not a .vdb (no OpenVDB magic number)", 0);
  if (version < 220 || version > 300) fail("has OpenVDB file version " + std::to_string(version) + ", not one OpenVDB 10 reads", 8);
  if (bytes[20] != 0 && bytes[20] != 1) fail("has a grid-offsets flag that is neither 0 nor 1", 20);
  for (std::size_t i = 21; i < kHeaderBytes; ++i) {
    const char ch = bytes[i];
    if (!std::isxdigit(static_cast<unsigned char>(ch)) && ch != '-') fail("has a damaged file UUID", i);
  }
}

/// Reads the child's records from the pipe, with a time limit on each wait.
class RecordReader {
 public:
  RecordReader(int fd, int seconds_without_progress) : fd_(fd), seconds_(seconds_without_progress) {}

  bool read(void* data, std::size_t size) {
    auto* out = static_cast<char*>(data);
    while (size > 0) {
      if (begin_ == end_ && !fill()) return false;
      const std::size_t n = std::min(size, end_ - begin_);
      std::memcpy(out, buffer_.data() + begin_, n);
      begin_ += n, out += n, size -= n;
    }
    return true;
  }
  bool timedOut() const { return timed_out_; }
  int secondsWithoutProgress() const { return seconds_; }

 private:
  bool fill() {
    pollfd p{fd_, POLLIN, 0};
    int ready;
    while ((ready = ::poll(&p, 1, seconds_ * 1000)) < 0 && errno == EINTR) {
    }
    if (ready == 0) {
      timed_out_ = true;
      return false;
    }
    ssize_t n;
    while ((n = ::read(fd_, buffer_.data(), buffer_.size())) < 0 && errno == EINTR) {
    }
    if (n <= 0) return false;
    begin_ = 0, end_ = std::size_t(n);
    return true;
  }

  int fd_;
  int seconds_;
  std::array<char, 1 << 16> buffer_{};
  std::size_t begin_ = 0, end_ = 0;
  bool timed_out_ = false;
};

VoxelMapOptions optionsOf(const VdbMapHeader& h, int threads) {
  VoxelMapOptions o;
  o.occupancy.resolution = h.resolution;
  o.occupancy.max_range_m = h.max_range_m;
  o.occupancy.prob_hit = h.prob_hit;
  o.occupancy.prob_miss = h.prob_miss;
  o.occupancy.clamp_min = h.clamp_min;
  o.occupancy.clamp_max = h.clamp_max;
  o.occupancy.occupancy_threshold = h.occupancy_threshold;
  o.occupancy.sensor_model = h.range_uncertainty ? SensorModel::range_uncertainty : SensorModel::point_hit;
  o.occupancy.sigma_extent = h.sigma_extent;
  o.discretize = h.discretize;
  o.colour = h.colour;
  o.insertion = h.projective ? VoxelInsertion::projective : VoxelInsertion::ray_casting;
  o.threads = threads;
  return o;
}

/// A voxel as the map takes it, or a message saying what is wrong with it.
std::string checkVoxel(const VdbVoxel& v, const VoxelMap& map) {
  constexpr int kIndexLimit = 1 << 20;  // VoxelMap's packed index range
  for (int i : v.index) {
    if (i <= -kIndexLimit || i >= kIndexLimit) return "a voxel index beyond ±2^20";
  }
  const float lo = logOdds(map.occupancyOptions().clamp_min), hi = logOdds(map.occupancyOptions().clamp_max);
  if (!(v.log_odds >= std::min(lo, 0.0f) - 1e-6f && v.log_odds <= std::max(hi, 0.0f) + 1e-6f)) {
    return "a log-odds outside the clamping bounds (or not a number)";
  }
  if (!(v.hit_count >= 0 && v.hit_count <= 65535 && v.hit_count == std::floor(v.hit_count))) return "a hit count that is not 0..65535";
  for (float c : v.colour) {
    if (v.has_colour && !(c >= 0 && c <= 255 && c == std::floor(c))) return "a colour channel that is not 0..255";
  }
  return {};
}

/// Thrown when the child's records end early: what happened to the child says why.
struct RecordsEnded {};

/// The next record's kind; a record of the child's error becomes a FileError with its message.
VdbRecord nextRecord(RecordReader& in, const std::string& path) {
  VdbRecord kind;
  if (!in.read(&kind, 1)) {
    if (in.timedOut()) {
      throw FileError(path, "OpenVDB's reader made no progress on it in " + std::to_string(in.secondsWithoutProgress()) + " s");
    }
    throw RecordsEnded{};
  }
  if (kind != VdbRecord::error) return kind;
  std::uint32_t size = 0;
  std::string message(1000, '\0');
  if (!in.read(&size, sizeof size) || size > message.size() || !in.read(message.data(), size)) throw RecordsEnded{};
  message.resize(size);
  throw FileError(path, "OpenVDB's reader refused it: " + message);
}

template <class Record>
void readRecord(RecordReader& in, Record& record) {
  if (!in.read(&record, sizeof record)) throw RecordsEnded{};
}

/// The map from the child's records; FileError for records that hold bad values.
VoxelMap mapFromRecords(RecordReader& in, const std::string& path, int threads, std::size_t file_bytes) {
  if (nextRecord(in, path) != VdbRecord::header) throw RecordsEnded{};
  VdbMapHeader header;
  readRecord(in, header);
  VoxelMapOptions options = optionsOf(header, threads);
  try {
    options.occupancy.validate();
  } catch (const std::invalid_argument& e) {
    throw FileError(path, std::string("holds map options out of range: ") + e.what());
  }
  VoxelMap map(options, Eigen::Vector3d(header.origin[0], header.origin[1], header.origin[2]));
  for (std::size_t count = 0;; ++count) {
    const VdbRecord kind = nextRecord(in, path);
    if (kind == VdbRecord::end) return map;
    if (kind != VdbRecord::voxel) throw RecordsEnded{};
    VdbVoxel v;
    readRecord(in, v);
    if (count >= std::min(kMaxVoxelsFromOctree, mostVoxelsIn(file_bytes))) {
      throw FileError(path, "holds more voxels than a .vdb of " + std::to_string(file_bytes) + " bytes can (or than " +
                                std::to_string(kMaxVoxelsFromOctree) + ")");
    }
    if (const std::string bad = checkVoxel(v, map); !bad.empty()) throw FileError(path, "holds " + bad);
    std::optional<RGB8> colour;
    if (v.has_colour) colour = RGB8{std::uint8_t(v.colour[0]), std::uint8_t(v.colour[1]), std::uint8_t(v.colour[2])};
    map.restoreVoxel(VoxelIndex(v.index[0], v.index[1], v.index[2]), v.log_odds, std::uint16_t(v.hit_count), colour);
  }
}

/// What the child said when it stopped, for the error message: its exit or signal.
std::string childOutcome(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    return "OpenVDB's reader stopped on it (signal " + std::to_string(WTERMSIG(status)) + "): the file is damaged";
  }
  return "OpenVDB's reader stopped on it (exit " + std::to_string(WEXITSTATUS(status)) + "): the file is damaged";
}

}  // namespace

VoxelMap readVdb(const std::string& path, int threads) {
  const std::string bytes = readAllBytes(path);
  checkVdbHeader(path, bytes);
  const detail::VdbModuleApi& vdb = detail::vdbModule(path);
  vdb.initialize();  // here, so that every child inherits it
  int fds[2];
  if (::pipe(fds) != 0) throw FileError(path, std::string("cannot start its reader: pipe: ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]), ::close(fds[1]);
    throw FileError(path, std::string("cannot start its reader: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    detail::runVdbReaderChild(vdb, bytes, fds[1], parent);
  }
  ::close(fds[1]);
  RecordReader in(fds[0], secondsWithoutProgress(bytes.size()));
  try {
    VoxelMap map = mapFromRecords(in, path, threads, bytes.size());
    ::close(fds[0]);
    childOutcome(pid);
    return map;
  } catch (const RecordsEnded&) {
    ::close(fds[0]);
    throw FileError(path, childOutcome(pid));
  } catch (...) {
    ::kill(pid, SIGKILL);
    ::close(fds[0]);
    childOutcome(pid);
    throw;
  }
}

}  // namespace rangemap::io

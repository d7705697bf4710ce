#pragma once

#include "VdbModule.h"

#include <string>
#include <vector>

// The child process that runs OpenVDB's reader for readVdb, and how it writes the voxel stream
// (VdbVoxelStream.h) to its pipe. rangemap's side only: the module never sees this.

namespace rangemap::io::detail {

/// Buffered writes of records to a file descriptor (the pipe's write end).
class VdbVoxelWriter final : public VdbRecordSink {
 public:
  explicit VdbVoxelWriter(int fd) : fd_(fd) {}
  VdbVoxelWriter(const VdbVoxelWriter&) = delete;
  VdbVoxelWriter& operator=(const VdbVoxelWriter&) = delete;
  ~VdbVoxelWriter() = default;
  void header(const VdbMapHeader& h) override { record(VdbRecord::header, &h, sizeof h); }
  void voxel(const VdbVoxel& v) override { record(VdbRecord::voxel, &v, sizeof v); }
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
[[noreturn]] void runVdbReaderChild(const VdbModuleApi& vdb, const std::string& bytes, int fd, int parent_pid);

}  // namespace rangemap::io::detail

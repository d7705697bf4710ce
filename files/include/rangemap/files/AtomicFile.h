#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rangemap {

/// Writes `bytes` to `path` atomically: into a temporary file in the same folder, flushed, then
/// renamed over `path`. A failure (or a crash) leaves any existing file at `path` untouched.
/// Throws FileError naming the path if the folder is not writable or the disk is full.
void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes);
/// The same for a file of several pieces in turn (a header and a body held apart, say), without
/// joining them in memory first.
void writeFileAtomically(const std::string& path, std::initializer_list<std::span<const std::uint8_t>> pieces);

/// A file written atomically as it is made: bytes go in order through a buffer into a temporary
/// file beside `path`, and commit() flushes, syncs and renames it over `path`. Destroyed without
/// commit() (an exception on the way, say), it removes the temporary and leaves `path` as it was.
/// For writers whose output held whole in memory would be a second copy of the map. Throws
/// FileError naming the path (and the byte offset of a failed write).
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path, std::size_t buffer_bytes = std::size_t{1} << 20);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(const void* bytes, std::size_t n) {
    if (n <= capacity_ - used_) {
      std::memcpy(buffer_.get() + used_, bytes, n);
      used_ += n;
    } else {
      writeThrough(bytes, n);
    }
  }
  void write(std::string_view text) { write(text.data(), text.size()); }
  /// Bytes given so far.
  std::uint64_t size() const { return written_ + used_; }
  void commit();

 private:
  void flush();
  void writeThrough(const void* bytes, std::size_t n);

  std::string path_, temporary_;
  int fd_ = -1;
  std::size_t capacity_;
  std::unique_ptr<char[]> buffer_;  // not zeroed: only written bytes are ever read
  std::size_t used_ = 0;            ///< bytes in the buffer
  std::uint64_t written_ = 0;       ///< bytes handed to the file
};

/// For writers that can only write to a named file (e.g. PCL's): calls write(temporary) to
/// create a temporary file beside `path`, then renames it over `path`. If write throws or creates
/// nothing, `path` is untouched and the temporary removed; the exception (or a FileError) is
/// rethrown.
void writeFileAtomicallyWith(const std::string& path, const std::function<void(const std::string& temporary)>& write);

/// Compresses bytes into a gzip stream (RFC 1952), as written by MRPT's gzip streams.
std::vector<std::uint8_t> gzipCompress(std::span<const std::uint8_t> bytes, int level = 1);

}  // namespace rangemap

#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rangemap {

/// How a file's bytes are stored on disk, told by its first bytes and never by its extension.
enum class Compression { plain, gzip, zstd };

/// Reads a file that may be plain, gzip (1f 8b) or zstd (28 b5 2f fd) compressed, as a stream
/// of decompressed bytes. Offsets are positions in the decompressed stream. Not thread-safe.
class CompressedInputFile {
 public:
  /// Opens `path`; throws FileError if it cannot be opened.
  explicit CompressedInputFile(const std::string& path);
  ~CompressedInputFile();
  CompressedInputFile(const CompressedInputFile&) = delete;
  CompressedInputFile& operator=(const CompressedInputFile&) = delete;

  /// Reads up to n bytes; returns how many were read (fewer only at the end of the stream).
  /// Throws FileError on a corrupt compressed stream.
  std::size_t read(void* dst, std::size_t n);
  /// Reads exactly n bytes or throws FileError("truncated ... while reading <what>").
  void readExact(void* dst, std::size_t n, const char* what);
  /// Hands the last n bytes read back to the stream: the next reads return them again and the
  /// offset moves back by n. For readers that must look ahead to tell layouts apart.
  void unread(const void* src, std::size_t n);
  /// True once a read has hit the end of the stream (and nothing handed back is left).
  bool eof() const;

  /// Reads `count` little-endian PODs into out, growing it in bounded chunks so that a corrupt
  /// count fails at the end of the data instead of allocating what the count claims.
  template <class T>
  void readArray(std::vector<T>& out, std::uint64_t count, const char* what) {
    out.clear();
    constexpr std::uint64_t kChunk = (1u << 20) / sizeof(T);
    while (out.size() < count) {
      const std::size_t old = out.size();
      const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, count - old));
      out.resize(old + m);
      readExact(out.data() + old, m * sizeof(T), what);
    }
  }

  template <class T>
  T readValue(const char* what) {
    T v;
    readExact(&v, sizeof(T), what);
    return v;
  }

  std::uint64_t offset() const { return offset_; }
  const std::string& path() const { return path_; }
  Compression compression() const { return compression_; }

 private:
  std::size_t readStream(void* dst, std::size_t n);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::uint64_t offset_ = 0;
  Compression compression_ = Compression::plain;
};

/// The whole decompressed content of a plain, gzip or zstd file (FileError if it cannot be read).
std::string readAllBytes(const std::string& path);

/// Detects the compression of a file from its first four bytes (a short file is plain).
/// Throws FileError if the file cannot be opened.
Compression detectCompression(const std::string& path);

}  // namespace rangemap

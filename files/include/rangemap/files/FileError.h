#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace rangemap {

/// An error reading or writing a file: the message always names the file and, where known, the
/// byte offset (in the decompressed stream for compressed files) or the line.
class FileError : public std::runtime_error {
 public:
  FileError(std::string path, std::string what, std::optional<std::uint64_t> offset = {},
            std::optional<std::uint64_t> line = {});

  const std::string& path() const { return path_; }
  /// What went wrong, without the path and place.
  const std::string& reason() const { return reason_; }
  std::optional<std::uint64_t> offset() const { return offset_; }
  std::optional<std::uint64_t> line() const { return line_; }

 private:
  std::string path_;
  std::string reason_;
  std::optional<std::uint64_t> offset_;
  std::optional<std::uint64_t> line_;
};

}  // namespace rangemap

#pragma once

// The line-and-token headers of .pcd and .ply files.

#include <rangemap/files/FileError.h>

#include <charconv>
#include <string>
#include <string_view>
#include <vector>

namespace rangemap::io::detail {

/// One header line: its whitespace-separated tokens and where it starts in the file.
struct HeaderLine {
  std::vector<std::string_view> tokens;
  std::size_t offset = 0;
};

/// The line starting at `pos` (which moves past its '\n'); nothing at the end of the bytes or
/// beyond `limit`, where a header has gone on too long to be one. With `unterminated_last`, a
/// last line without '\n' counts (data lines; header lines always end in one).
inline bool nextHeaderLine(std::string_view bytes, std::size_t& pos, std::size_t limit, HeaderLine& line,
                           bool unterminated_last = false) {
  std::size_t end = bytes.find('\n', pos);
  if (end == std::string_view::npos && unterminated_last && pos < bytes.size()) end = bytes.size();
  if (end == std::string_view::npos || end > limit) return false;
  line.offset = pos;
  line.tokens.clear();
  const std::string_view text = bytes.substr(pos, end - pos);
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < text.size() && text[i] != ' ' && text[i] != '\t' && text[i] != '\r') ++i;
    if (i > start) line.tokens.push_back(text.substr(start, i - start));
  }
  pos = end + 1;
  return true;
}

/// A number token, or a FileError naming what it should have been and where.
template <class T>
T headerNumber(std::string_view token, const std::string& path, const char* what, std::size_t offset) {
  T value{};
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) {
    throw FileError(path, std::string("malformed ") + what + " \"" + std::string(token) + "\"", offset);
  }
  return value;
}

}  // namespace rangemap::io::detail

#pragma once

#include <rangemap/files/FileError.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace rangemap::io::detail {

/// Reads a text file of whitespace-separated numbers line by line, skipping blank lines and
/// '#' comments; every error names the file and the line.
class NumberLines {
 public:
  explicit NumberLines(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw FileError(path, "cannot open");
  }

  /// The next line's numbers; false at the end of the file.
  bool next(std::vector<double>& values) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      values.clear();
      const char* p = line.data();
      const char* end = p + line.size();
      while (p < end) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == ',')) ++p;
        if (p == end || *p == '#') break;
        double v = 0;
        const auto [next_p, ec] = std::from_chars(p, end, v);
        if (ec != std::errc()) {
          const char* stop = p;
          while (stop < end && *stop != ' ' && *stop != '\t') ++stop;
          fail("not a number: '" + std::string(p, stop) + "'");
        }
        values.push_back(v);
        p = next_p;
      }
      if (!values.empty()) return true;
    }
    return false;
  }

  [[noreturn]] void fail(const std::string& what) const { throw FileError(path_, what, {}, line_); }
  std::uint64_t line() const { return line_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t line_ = 0;
};

}  // namespace rangemap::io::detail

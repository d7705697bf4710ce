#pragma once

#include <chrono>
#include <cstddef>
#include <optional>

namespace rangemap::app {

/// Frames done, frames per second and time left: a bar redrawn in place on a terminal, a plain
/// line every few seconds otherwise (logs, CI). Writes to stderr.
class Progress {
 public:
  Progress(std::optional<std::size_t> total, bool enabled);
  void update(std::size_t done);
  void finish(std::size_t done);

 private:
  std::optional<std::size_t> total_;
  bool enabled_, terminal_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace rangemap::app

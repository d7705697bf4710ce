#include "Progress.h"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace rangemap::app {

Progress::Progress(std::optional<std::size_t> total, bool enabled)
    : total_(total), enabled_(enabled), terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(std::size_t done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const auto since_last = std::chrono::duration<double>(now - last_).count();
  if (since_last < (terminal_ ? 0.1 : 5.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fps = elapsed > 0 ? double(done) / elapsed : 0.0;
  std::string eta;
  if (total_ && fps > 0 && *total_ >= done) eta = "  ETA " + std::to_string(int(double(*total_ - done) / fps)) + " s";
  const std::string of = total_ ? "/" + std::to_string(*total_) : "";
  if (terminal_) {
    std::string bar;
    if (total_ && *total_ > 0) {
      const int filled = int(30.0 * double(done) / double(*total_));
      bar = "[" + std::string(std::size_t(filled), '#') + std::string(std::size_t(30 - filled), ' ') + "] ";
    }
    std::fprintf(stderr, "\r%s%zu%s frames  %.1f frames/s%s   ", bar.c_str(), done, of.c_str(), fps, eta.c_str());
  } else {
    std::fprintf(stderr, "map-build: %zu%s frames, %.1f frames/s%s\n", done, of.c_str(), fps, eta.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish(std::size_t done) {
  if (!enabled_) return;
  if (terminal_) {
    last_ = {};
    update(done);
    std::fprintf(stderr, "\n");
  }
}

}  // namespace rangemap::app

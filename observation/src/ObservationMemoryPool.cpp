#include <rangemap/observation/ObservationMemoryPool.h>

#include <atomic>
#include <mutex>

namespace rangemap::detail {
namespace {

// Small buffers are cheap to allocate; only pool the ones that cost page faults.
constexpr std::size_t kMinPooledElements = 16 * 1024;
constexpr std::size_t kMaxEntries = 8;

std::atomic<bool> g_enabled{true};

struct PoolState {
  std::mutex mutex;
  std::vector<PointBuffers> points;
  std::vector<RangeImage> ranges;
};

PoolState& state() {
  static PoolState s;
  return s;
}

}  // namespace

ObservationMemoryPool& ObservationMemoryPool::instance() {
  static ObservationMemoryPool pool;
  return pool;
}

void ObservationMemoryPool::setEnabled(bool enabled) {
  g_enabled = enabled;
  if (!enabled) {
    std::lock_guard lock(state().mutex);
    state().points.clear();
    state().ranges.clear();
  }
}

bool ObservationMemoryPool::enabled() { return g_enabled; }

std::optional<PointBuffers> ObservationMemoryPool::takePoints(std::size_t n) {
  if (!g_enabled) return std::nullopt;
  std::lock_guard lock(state().mutex);
  auto& entries = state().points;
  auto best = entries.end();
  for (auto it = entries.begin(); it != entries.end(); ++it) {
    if (it->capacity() >= n && (best == entries.end() || it->capacity() < best->capacity())) best = it;
  }
  if (best == entries.end()) return std::nullopt;
  PointBuffers out = std::move(*best);
  entries.erase(best);
  return out;
}

void ObservationMemoryPool::givePoints(PointBuffers&& buffers) noexcept {
  if (!g_enabled || buffers.capacity() < kMinPooledElements) return;
  try {
    buffers.x.clear(), buffers.y.clear(), buffers.z.clear();
    buffers.idx_x.clear(), buffers.idx_y.clear();
    std::lock_guard lock(state().mutex);
    if (state().points.size() < kMaxEntries) state().points.push_back(std::move(buffers));
  } catch (...) {
    // Pooling is an optimisation: if it cannot take the buffers they are simply freed.
  }
}

std::optional<RangeImage> ObservationMemoryPool::takeRangeImage(Eigen::Index rows, Eigen::Index cols) {
  if (!g_enabled) return std::nullopt;
  std::lock_guard lock(state().mutex);
  auto& entries = state().ranges;
  for (auto it = entries.begin(); it != entries.end(); ++it) {
    if (it->size() == rows * cols) {
      RangeImage out = std::move(*it);
      entries.erase(it);
      out.resize(rows, cols);  // same element count: Eigen keeps the buffer
      return out;
    }
  }
  return std::nullopt;
}

void ObservationMemoryPool::giveRangeImage(RangeImage&& image) noexcept {
  if (!g_enabled || static_cast<std::size_t>(image.size()) < kMinPooledElements) return;
  try {
    std::lock_guard lock(state().mutex);
    if (state().ranges.size() < kMaxEntries) state().ranges.push_back(std::move(image));
  } catch (...) {
  }
}

}  // namespace rangemap::detail

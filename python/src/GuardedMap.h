#pragma once

#include <pybind11/pybind11.h>

#include <mutex>
#include <shared_mutex>
#include <utility>

namespace rangemap::python {

namespace py = pybind11;

/// A map as Python holds it. The C++ maps allow concurrent queries but no query during an
/// insertion; Python threads run freely once a call has released the GIL, so every call takes
/// this lock: insertions exclusively, queries shared (a query waits at most for the insertion in
/// progress). The GIL is always released before the lock is taken, and nothing that holds the
/// lock waits for the GIL except a batch insertion calling back into a Python iterator, which
/// holds the lock exclusively: no thread waits for the lock while holding the GIL.
template <class Map>
struct GuardedMap {
  template <class... Args>
  explicit GuardedMap(Args&&... args) : map(std::forward<Args>(args)...) {}
  /// The map `make()` returns, constructed in place (the octrees cannot be moved, only copied).
  template <class Make>
  GuardedMap(std::in_place_t, Make&& make) : map(make()) {}

  Map map;
  mutable std::shared_mutex mutex;
};

/// Runs f(map) with the GIL released and the map locked for writing. f must not touch Python
/// objects (except through py::gil_scoped_acquire).
template <class Map, class F>
auto writing(GuardedMap<Map>& g, F&& f) {
  py::gil_scoped_release unlocked;
  const std::unique_lock<std::shared_mutex> lock(g.mutex);
  return f(g.map);
}

/// Runs f(map) with the GIL released and the map locked for reading.
template <class Map, class F>
auto reading(const GuardedMap<Map>& g, F&& f) {
  py::gil_scoped_release unlocked;
  const std::shared_lock<std::shared_mutex> lock(g.mutex);
  return f(std::as_const(g.map));
}

}  // namespace rangemap::python

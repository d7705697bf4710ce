#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace rangemap::detail {

/// Room for at least `n` elements in a vector kept from scan to scan: grown by half again at
/// least, not to exactly `n`. Each growth is a fresh block whose pages are faulted in (the
/// first of them inside malloc, under its lock), so a vector that a later scan outgrows by a
/// few elements must not be allocated again for each new largest scan.
template <class T>
void reserveGrowing(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(std::max(n, v.capacity() + v.capacity() / 2));
}

}  // namespace rangemap::detail

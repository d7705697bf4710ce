#pragma once

#include <cstdint>

namespace rangemap {

/// A point colour, 8 bits per channel, in R, G, B order.
struct RGB8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const RGB8&, const RGB8&) = default;
};

}  // namespace rangemap

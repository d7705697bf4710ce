#pragma once

#include <cstddef>

namespace rangemap {

/// What one insertion did, for reports and tests. Counts add up across calls with operator+=.
struct InsertStats {
  std::size_t points = 0;            ///< end points offered to the map
  std::size_t out_of_bounds = 0;     ///< dropped: outside the map's key range
  std::size_t clipped = 0;           ///< rays longer than max_range, cut and free only
  std::size_t free_updates = 0;      ///< distinct voxels updated as free
  std::size_t occupied_updates = 0;  ///< distinct voxels updated as occupied

  InsertStats& operator+=(const InsertStats& o) {
    points += o.points;
    out_of_bounds += o.out_of_bounds;
    clipped += o.clipped;
    free_updates += o.free_updates;
    occupied_updates += o.occupied_updates;
    return *this;
  }
};

}  // namespace rangemap

#pragma once
// Field-for-field comparison of two insertions' statistics, for tests of two ways to one map.
#include <rangemap/maps/InsertStats.h>

#include <gtest/gtest.h>

namespace rangemap::test {

inline void expectSameInsertStats(const InsertStats& a, const InsertStats& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.out_of_bounds, b.out_of_bounds);
  EXPECT_EQ(a.clipped, b.clipped);
  EXPECT_EQ(a.free_updates, b.free_updates);
  EXPECT_EQ(a.occupied_updates, b.occupied_updates);
}

}  // namespace rangemap::test

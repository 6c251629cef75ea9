// SPDX-License-Identifier: BSD-3-Clause
#include "core/statistics.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

TEST(Statistics, MedianOfOddEvenAndNoValues) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 3.0);  // the upper middle value
  EXPECT_DOUBLE_EQ(Median({}), 0.0);
}

TEST(Statistics, BinsAreClosedAtTheirUpperEdge) {
  // Bins (-inf, 1], (1, 5], (5, inf).
  EXPECT_EQ(BinCounts({0.5, 1.0, 1.0001, 5.0, 5.1, 100}, {1, 5}),
            (std::vector<int>{2, 2, 2}));
  EXPECT_EQ(BinCounts({}, {1, 5}), (std::vector<int>{0, 0, 0}));
}

TEST(Statistics, IntersectionAngleHistogram) {
  const AngleHistogram h = IntersectionAngleHistogram({3, 15, 40, 120});
  EXPECT_EQ(h.counts, (std::vector<int>{0, 0, 1, 0, 1, 0, 1, 0, 1}));
  EXPECT_DOUBLE_EQ(h.median_deg, 40.0);
}

}  // namespace
}  // namespace aat

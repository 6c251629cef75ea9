// SPDX-License-Identifier: BSD-3-Clause
#include "matching/progress.h"

#include "core/parallel.h"

#include <gtest/gtest.h>

#include <sstream>

namespace aat {
namespace {

TEST(ProgressBar, FormatLine) {
  // 20 of 40 after 10 s: 2 items/s, 20 left -> 10 s.
  EXPECT_EQ(ProgressBar::FormatLine("extract", "img", 20, 40, 10.0, 10),
            "extract [#####.....] 20/40 50% 2.00 img/s ETA 0:10");
  EXPECT_EQ(ProgressBar::FormatLine("match", "pair", 0, 5, 1.0, 4),
            "match [....] 0/5 0% 0.00 pair/s ETA --");
}

TEST(ProgressBar, FormatDuration) {
  EXPECT_EQ(ProgressBar::FormatDuration(0.4), "0:00");
  EXPECT_EQ(ProgressBar::FormatDuration(75.0), "1:15");
  EXPECT_EQ(ProgressBar::FormatDuration(3725.0), "1:02:05");
}

TEST(ProgressBar, CountsFromThreads) {
  std::ostringstream out;
  ProgressBar bar("work", 100, "it", &out, 0.0);
  ParallelFor(100, 2, [&](int64_t) { bar.Increment(); });
  bar.Finish();
  EXPECT_EQ(bar.done(), 100);
  EXPECT_NE(out.str().find("100/100 100%"), std::string::npos);
}

TEST(ParallelFor, RethrowsFirstError) {
  EXPECT_THROW(ParallelFor(10,
                           2,
                           [](int64_t i) {
                             if (i == 3) throw std::runtime_error("boom");
                           }),
               std::runtime_error);
}

}  // namespace
}  // namespace aat

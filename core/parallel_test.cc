// SPDX-License-Identifier: BSD-3-Clause
#include "core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace aat {
namespace {

TEST(ParallelFor, EveryIndexOnce) {
  for (int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> runs(1000);
    ParallelFor(1000, threads, [&](int64_t i) { ++runs[i]; });
    for (const std::atomic<int>& r : runs) ASSERT_EQ(r.load(), 1);
  }
}

// The static schedule: index i on thread i % threads, every index once, so
// that per-thread partial sums add up in the same order in every run.
TEST(ParallelForStatic, IndexOnItsFixedThread) {
  for (int threads : {1, 3}) {
    std::vector<int> thread_of(100, -1);
    ParallelForStatic(100, threads, [&](int thread, int64_t i) {
      EXPECT_EQ(thread_of[i], -1);
      thread_of[i] = thread;
    });
    for (int i = 0; i < 100; ++i) EXPECT_EQ(thread_of[i], i % threads) << i;
  }
  // Fewer indices than threads: thread t runs index t only.
  std::vector<int> thread_of(2, -1);
  ParallelForStatic(
      2, 8, [&](int thread, int64_t i) { thread_of[i] = thread; });
  EXPECT_EQ(thread_of, (std::vector<int>{0, 1}));
}

TEST(ParallelForStatic, ExceptionReachesTheCaller) {
  EXPECT_THROW(ParallelForStatic(50,
                                 2,
                                 [](int, int64_t i) {
                                   if (i == 17) throw std::runtime_error("17");
                                 }),
               std::runtime_error);
  EXPECT_THROW(ParallelFor(50,
                           2,
                           [](int64_t i) {
                             if (i == 17) throw std::runtime_error("17");
                           }),
               std::runtime_error);
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// ParallelFor: runs fn(i) for i in [0, n) on `num_threads` std::threads that
// pull indices from a shared counter (dynamic scheduling, so slow items do
// not stall a thread's fixed share). The first exception thrown by fn stops
// the hand-out of further indices and is rethrown in the caller once every
// thread has finished.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace aat {

template <typename Fn>
void ParallelFor(int64_t n, int num_threads, Fn&& fn) {
  if (n <= 0) return;
  if (num_threads <= 0) {
    num_threads = std::max(1u, std::thread::hardware_concurrency());
  }
  num_threads = static_cast<int>(std::min<int64_t>(num_threads, n));
  std::atomic<int64_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    while (!failed.load()) {
      const int64_t i = next.fetch_add(1);
      if (i >= n) break;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  if (num_threads == 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    threads.reserve(num_threads);
    for (int t = 0; t < num_threads; ++t) threads.emplace_back(worker);
    for (std::thread& thread : threads) thread.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The one parallel loop of the project, in two schedules:
// - ParallelFor: runs fn(i) for i in [0, n) on `num_threads` std::threads
//   that pull indices from a shared counter (dynamic scheduling, so slow
//   items do not stall a thread's fixed share).
// - ParallelForStatic: runs fn(thread, i) with index i always on thread
//   i % num_threads, so that per-thread partial sums (the normal analysis's
//   reduced normal matrix) add up in the same order in every run.
// In both, the first exception thrown by fn stops the hand-out of further
// indices and is rethrown in the caller once every thread has finished;
// num_threads <= 0 means one thread per core.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace aat {

namespace internal {

inline int ThreadsFor(int64_t n, int num_threads) {
  if (num_threads <= 0) {
    num_threads = std::max(1u, std::thread::hardware_concurrency());
  }
  return static_cast<int>(std::min<int64_t>(num_threads, n));
}

// Runs worker(thread) on num_threads threads (the caller's own when one).
template <typename Worker>
void RunWorkers(int num_threads, Worker&& worker) {
  if (num_threads == 1) {
    worker(0);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(num_threads);
  for (int t = 0; t < num_threads; ++t) threads.emplace_back(worker, t);
  for (std::thread& thread : threads) thread.join();
}

// The first exception thrown in any worker, rethrown in the caller.
class FirstError {
 public:
  bool failed() const { return failed_.load(); }
  template <typename Body>
  void Run(Body&& body) {
    try {
      body();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_ = true;
    }
  }
  void Rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;
  std::mutex mutex_;
};

}  // namespace internal

template <typename Fn>
void ParallelFor(int64_t n, int num_threads, Fn&& fn) {
  if (n <= 0) return;
  num_threads = internal::ThreadsFor(n, num_threads);
  std::atomic<int64_t> next{0};
  internal::FirstError error;
  internal::RunWorkers(num_threads, [&](int) {
    while (!error.failed()) {
      const int64_t i = next.fetch_add(1);
      if (i >= n) break;
      error.Run([&] { fn(i); });
    }
  });
  error.Rethrow();
}

template <typename Fn>
void ParallelForStatic(int64_t n, int num_threads, Fn&& fn) {
  if (n <= 0) return;
  num_threads = internal::ThreadsFor(n, num_threads);
  internal::FirstError error;
  internal::RunWorkers(num_threads, [&](int thread) {
    for (int64_t i = thread; i < n && !error.failed(); i += num_threads) {
      error.Run([&] { fn(thread, i); });
    }
  });
  error.Rethrow();
}

}  // namespace aat

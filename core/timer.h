// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Wall-clock durations for the logs and the summaries' timings.

#include <chrono>

namespace aat {

using Clock = std::chrono::steady_clock;

// Seconds elapsed since `start`.
inline double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace aat

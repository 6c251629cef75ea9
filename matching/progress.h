// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A small thread-safe progress display for the long stages (extraction over
// images, matching over pairs): a bar, done/total, the rate in items per
// second and the estimated time to completion, written as one line to a
// stream at most every `min_interval_s`. Independent of the rest of aat.
//
//   ProgressBar bar("extract", images.size(), "img");
//   ParallelFor(...) { ...; bar.Increment(); }
//   bar.Finish();
//
// Output: one line per redraw (at most every `min_interval_s`, plus the final
// one), so that batch logs stay readable:
//   extract [##########..........]  20/40  50%  3.1 img/s  ETA 0:06

#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <mutex>
#include <string>

namespace aat {

class ProgressBar {
 public:
  // `total` >= 0 items; `unit` names an item in the rate ("img", "pair").
  // `out` may be nullptr (silent; the counters still work).
  ProgressBar(std::string label,
              int64_t total,
              std::string unit = "it",
              std::ostream* out = nullptr,
              double min_interval_s = 0.5);
  ~ProgressBar();

  // Counts `n` finished items; redraws if the interval has passed.
  // Thread-safe.
  void Increment(int64_t n = 1);
  // Draws the final state and ends the line (idempotent).
  void Finish();

  int64_t done() const;
  int64_t total() const { return total_; }
  double ElapsedSeconds() const;

  // The line for a given state (no '\r', no newline); exposed for tests.
  // ETA = (total - done) / rate, shown as m:ss (h:mm:ss beyond an hour);
  // "--" while the rate is unknown (nothing done yet).
  static std::string FormatLine(const std::string& label,
                                const std::string& unit,
                                int64_t done,
                                int64_t total,
                                double elapsed_s,
                                int bar_width = 20);
  // Seconds as m:ss or h:mm:ss.
  static std::string FormatDuration(double seconds);

 private:
  void DrawLocked();

  const std::string label_;
  const int64_t total_;
  const std::string unit_;
  std::ostream* out_;
  const double min_interval_s_;
  const std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  mutable std::mutex mutex_;
  int64_t done_ = 0;
  bool finished_ = false;
};

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "matching/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace aat {

ProgressBar::ProgressBar(std::string label,
                         int64_t total,
                         std::string unit,
                         std::ostream* out,
                         double min_interval_s)
    : label_(std::move(label)),
      total_(std::max<int64_t>(total, 0)),
      unit_(std::move(unit)),
      out_(out),
      min_interval_s_(min_interval_s),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Increment(int64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_draw_).count() >=
      min_interval_s_) {
    last_draw_ = now;
    DrawLocked();
  }
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  DrawLocked();
}

int64_t ProgressBar::done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

double ProgressBar::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                       start_)
      .count();
}

void ProgressBar::DrawLocked() {
  if (out_ == nullptr) return;
  *out_ << FormatLine(label_, unit_, done_, total_, ElapsedSeconds()) << "\n";
  out_->flush();
}

std::string ProgressBar::FormatDuration(double seconds) {
  const int64_t s = static_cast<int64_t>(std::llround(std::max(seconds, 0.0)));
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer,
                  sizeof(buffer),
                  "%lld:%02lld:%02lld",
                  static_cast<long long>(s / 3600),
                  static_cast<long long>((s / 60) % 60),
                  static_cast<long long>(s % 60));
  } else {
    std::snprintf(buffer,
                  sizeof(buffer),
                  "%lld:%02lld",
                  static_cast<long long>(s / 60),
                  static_cast<long long>(s % 60));
  }
  return buffer;
}

std::string ProgressBar::FormatLine(const std::string& label,
                                    const std::string& unit,
                                    int64_t done,
                                    int64_t total,
                                    double elapsed_s,
                                    int bar_width) {
  const double fraction =
      total > 0 ? std::min(1.0, static_cast<double>(done) / total) : 1.0;
  const int filled = static_cast<int>(std::floor(fraction * bar_width));
  std::ostringstream line;
  line << label << " [" << std::string(filled, '#')
       << std::string(bar_width - filled, '.') << "] " << done << "/" << total
       << " " << static_cast<int>(std::floor(100.0 * fraction)) << "% ";
  const double rate = elapsed_s > 0.0 ? done / elapsed_s : 0.0;
  line << std::fixed << std::setprecision(rate < 10.0 ? 2 : 1) << rate << " "
       << unit << "/s ETA ";
  if (done > 0 && rate > 0.0) {
    line << FormatDuration((total - done) / rate);
  } else {
    line << "--";
  }
  return line.str();
}

}  // namespace aat

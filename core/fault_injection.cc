// SPDX-License-Identifier: BSD-3-Clause
#include "core/fault_injection.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

namespace aat {

namespace {

struct FaultSettings {
  std::string trace_path;
  long kill_at = 0;  // 0: never
  bool enabled() const { return kill_at > 0 || !trace_path.empty(); }
};

const FaultSettings& Settings() {
  static const FaultSettings settings = [] {
    FaultSettings s;
    if (const char* trace = std::getenv("AAT_FAULT_TRACE"))
      s.trace_path = trace;
    if (const char* kill_at = std::getenv("AAT_KILL_AT"))
      s.kill_at = std::strtol(kill_at, nullptr, 10);
    return s;
  }();
  return settings;
}

std::mutex& FaultMutex() {
  static std::mutex mutex;
  return mutex;
}

std::string& CurrentStage() {
  static std::string stage = "start";
  return stage;
}

}  // namespace

void SetFaultStage(std::string_view stage) {
  if (!Settings().enabled()) return;
  const std::lock_guard<std::mutex> lock(FaultMutex());
  CurrentStage() = std::string(stage);
}

void FaultPoint(std::string_view what, std::string_view action) {
  const FaultSettings& settings = Settings();
  if (!settings.enabled()) return;
  const std::lock_guard<std::mutex> lock(FaultMutex());
  static long count = 0;
  ++count;
  if (!settings.trace_path.empty()) {
    // Appended and closed at once: a kill right after loses no line.
    if (FILE* trace = std::fopen(settings.trace_path.c_str(), "a")) {
      std::fprintf(trace,
                   "%ld\t%s\t%.*s%s%.*s\n",
                   count,
                   CurrentStage().c_str(),
                   static_cast<int>(what.size()),
                   what.data(),
                   action.empty() ? "" : " ",
                   static_cast<int>(action.size()),
                   action.data());
      std::fclose(trace);
    }
  }
  if (count == settings.kill_at) std::raise(SIGKILL);
}

void WorkerItemFaultPoint() {
  static const long kill_at = [] {
    const char* n = std::getenv("AAT_KILL_WORKER_AT");
    return n ? std::strtol(n, nullptr, 10) : 0L;
  }();
  if (kill_at <= 0) return;
  static long count = 0;  // the worker's receiving thread only
  if (++count == kill_at) std::raise(SIGKILL);
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/stage_runner.h"

#include "core/atomic_file.h"
#include "core/fault_injection.h"
#include "io/csv.h"
#include "io/project_io.h"

#include <filesystem>
#include <fstream>
#include <ostream>
#include <utility>

namespace aat {

StageRunner::StageRunner(std::string state_path, std::ostream& log)
    : path_(std::move(state_path)), log_(&log) {
  std::ifstream in(path_);
  std::string stage, hash;
  while (in >> stage >> hash) hashes_[stage] = hash;
}

bool StageRunner::Done(const std::string& stage,
                       const std::string& input_hash,
                       const std::vector<std::string>& outputs) const {
  const auto it = hashes_.find(stage);
  if (it == hashes_.end() || it->second != input_hash) return false;
  for (const std::string& path : outputs) {
    if (!std::filesystem::exists(path)) return false;
  }
  return true;
}

bool StageRunner::RunOrSkip(const std::string& stage,
                            const std::string& input_hash,
                            const std::vector<std::string>& outputs,
                            const std::function<void()>& run,
                            const std::function<void()>& on_skip) {
  const Clock::time_point start = Clock::now();
  SetFaultStage(stage);
  const bool skip = Done(stage, input_hash, outputs);
  if (skip) {
    if (on_skip) on_skip();
  } else {
    Forget(stage);
    run();
    Record(stage, input_hash);
  }
  Time(stage, skip, start);
  return skip;
}

void StageRunner::Record(const std::string& stage,
                         const std::string& input_hash) {
  hashes_[stage] = input_hash;
  std::string text;
  for (const auto& [s, h] : hashes_) text += s + " " + h + "\n";
  WriteFileAtomically(path_, text);
}

void StageRunner::Forget(const std::string& stage) { hashes_.erase(stage); }

void StageRunner::Time(const std::string& stage,
                       bool skipped,
                       Clock::time_point start) {
  const StageTiming t{stage, skipped ? 0.0 : SecondsSince(start), skipped};
  timings_.push_back(t);
  *log_ << "stage " << stage << ": " << FormatFixed(t.seconds, 1) << " s"
        << (skipped ? " (done before, skipped)" : "") << std::endl;
}

}  // namespace aat

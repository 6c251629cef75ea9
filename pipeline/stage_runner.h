// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The resumption bookkeeping of `aat run` (pipeline/run_pipeline.h): which
// stages finished with which inputs, whether a stage can be skipped, and
// the timing line of every stage.
//
// DIR/run_state.txt holds one "stage hash" line per finished stage, where
// the hash covers every input of the stage (project files, options, the
// previous stage's output). The file is rewritten atomically each time a
// stage finishes, so an interrupted run leaves the stages before the
// interruption recorded and the interrupted one not. A stage whose hash is
// recorded and whose outputs all exist is done and is skipped.

#include "core/timer.h"

#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace aat {

struct StageTiming {
  std::string name;
  double seconds = 0.0;
  bool skipped = false;  // unchanged inputs, outputs present
};

class StageRunner {
 public:
  // Reads the state file `state_path` (none yet: no stage done); timing
  // lines go to `log`, which must outlive the runner.
  StageRunner(std::string state_path, std::ostream& log);

  // True when `stage` finished with `input_hash` and every path of
  // `outputs` exists.
  bool Done(const std::string& stage,
            const std::string& input_hash,
            const std::vector<std::string>& outputs) const;

  // Skips `stage` when Done (then calls `on_skip`, if given, to pick up the
  // outputs); else forgets its record, calls `run` and, once `run` has
  // returned, records `input_hash`. A `run` that throws leaves the stage
  // unrecorded. Either way the stage's timing line follows. Returns whether
  // the stage was skipped.
  bool RunOrSkip(const std::string& stage,
                 const std::string& input_hash,
                 const std::vector<std::string>& outputs,
                 const std::function<void()>& run,
                 const std::function<void()>& on_skip = nullptr);

  // Records `stage` as finished with `input_hash` and rewrites the state
  // file atomically.
  void Record(const std::string& stage, const std::string& input_hash);
  // Drops the record of `stage` (in memory; the file follows with the next
  // Record).
  void Forget(const std::string& stage);

  // Adds a timing for `stage` started at `start` (0 s when skipped) and logs
  // "stage NAME: 1.2 s", with " (done before, skipped)" when skipped.
  void Time(const std::string& stage, bool skipped, Clock::time_point start);
  // Every timing so far, in order.
  const std::vector<StageTiming>& timings() const { return timings_; }

 private:
  std::string path_;
  std::ostream* log_;
  std::map<std::string, std::string> hashes_;
  std::vector<StageTiming> timings_;
};

}  // namespace aat

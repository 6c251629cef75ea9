// SPDX-License-Identifier: BSD-3-Clause
// The resumption bookkeeping of `aat run` (pipeline/stage_runner.h) on a
// temporary folder: skip decisions, the state file and the timing lines.
#include "pipeline/stage_runner.h"

#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace aat {
namespace {

using ::testing::HasSubstr;

class StageRunnerTest : public ::testing::Test {
 protected:
  std::string StatePath() const { return dir_ / "run_state.txt"; }
  std::string Output() const { return dir_ / "out.txt"; }
  // A stage that writes its output and counts its runs.
  std::function<void()> Writer() {
    return [this] {
      ++runs_;
      testing::WriteTextFile(Output(), "x");
    };
  }

  testing::TempDir dir_;
  std::ostringstream log_;
  int runs_ = 0;
};

TEST_F(StageRunnerTest, RunsOnceThenSkipsWhenHashRecordedAndOutputsExist) {
  {
    StageRunner runner(StatePath(), log_);
    EXPECT_FALSE(runner.RunOrSkip("pairs", "h1", {Output()}, Writer()));
  }
  EXPECT_EQ(runs_, 1);
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "pairs h1\n");
  // A new run (the state read back from the file) skips the stage and
  // calls on_skip instead.
  StageRunner runner(StatePath(), log_);
  int skips = 0;
  EXPECT_TRUE(runner.RunOrSkip(
      "pairs", "h1", {Output()}, Writer(), [&skips] { ++skips; }));
  EXPECT_EQ(runs_, 1);
  EXPECT_EQ(skips, 1);
  EXPECT_TRUE(runner.Done("pairs", "h1", {Output()}));
}

TEST_F(StageRunnerTest, RerunsWhenAnOutputIsMissing) {
  StageRunner runner(StatePath(), log_);
  runner.RunOrSkip("pairs", "h1", {Output()}, Writer());
  std::filesystem::remove(Output());
  EXPECT_FALSE(runner.Done("pairs", "h1", {Output()}));
  EXPECT_FALSE(runner.RunOrSkip("pairs", "h1", {Output()}, Writer()));
  EXPECT_EQ(runs_, 2);
  // Every output must exist, not just the first.
  EXPECT_FALSE(runner.Done("pairs", "h1", {Output(), dir_ / "other.txt"}));
}

TEST_F(StageRunnerTest, RerunsWhenTheHashDiffers) {
  StageRunner runner(StatePath(), log_);
  runner.RunOrSkip("pairs", "h1", {Output()}, Writer());
  EXPECT_FALSE(runner.RunOrSkip("pairs", "h2", {Output()}, Writer()));
  EXPECT_EQ(runs_, 2);
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "pairs h2\n");
  EXPECT_FALSE(runner.Done("pairs", "h1", {Output()}));
  // Another stage's record is not this one's.
  EXPECT_FALSE(runner.Done("tracks", "h2", {Output()}));
}

TEST_F(StageRunnerTest, RecordedOnlyAfterSuccess) {
  StageRunner runner(StatePath(), log_);
  runner.RunOrSkip("extract", "e", {}, [] {});
  EXPECT_THROW(runner.RunOrSkip("pairs",
                                "h1",
                                {Output()},
                                [this] {
                                  testing::WriteTextFile(Output(), "partial");
                                  throw std::runtime_error("interrupted");
                                }),
               std::runtime_error);
  // The output exists, but the stage never finished: not recorded, in
  // memory nor in the file, and the next run runs it.
  EXPECT_FALSE(runner.Done("pairs", "h1", {Output()}));
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "extract e\n");
  StageRunner next(StatePath(), log_);
  EXPECT_FALSE(next.RunOrSkip("pairs", "h1", {Output()}, Writer()));
  EXPECT_EQ(runs_, 1);
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "extract e\npairs h1\n");
}

TEST_F(StageRunnerTest, ARerunForgetsTheOldRecordBeforeRunning) {
  StageRunner runner(StatePath(), log_);
  runner.RunOrSkip("pairs", "h1", {Output()}, Writer());
  EXPECT_THROW(runner.RunOrSkip("pairs",
                                "h2",
                                {Output()},
                                [] { throw std::runtime_error("failed"); }),
               std::runtime_error);
  EXPECT_FALSE(runner.Done("pairs", "h1", {Output()}));
  // The file keeps the old record until the next Record rewrites it.
  runner.Record("tracks", "t");
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "tracks t\n");
}

TEST_F(StageRunnerTest, ForgetAndRecord) {
  StageRunner runner(StatePath(), log_);
  runner.Record("b", "2");
  runner.Record("a", "1");
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "a 1\nb 2\n");
  runner.Forget("a");
  EXPECT_FALSE(runner.Done("a", "1", {}));
  EXPECT_TRUE(runner.Done("b", "2", {}));
  EXPECT_EQ(StageRunner(StatePath(), log_).Done("a", "1", {}), true);
  runner.Record("c", "3");
  EXPECT_EQ(testing::ReadTextFile(StatePath()), "b 2\nc 3\n");
}

TEST_F(StageRunnerTest, TimingRecordedAndLogged) {
  StageRunner runner(StatePath(), log_);
  runner.RunOrSkip("match", "m", {Output()}, [this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(120));
    testing::WriteTextFile(Output(), "x");
  });
  runner.RunOrSkip("match", "m", {Output()}, Writer());
  runner.Time("terrain", false, Clock::now() - std::chrono::seconds(2));
  runner.Time("extract", true, Clock::now() - std::chrono::seconds(2));
  const std::vector<StageTiming>& t = runner.timings();
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].name, "match");
  EXPECT_FALSE(t[0].skipped);
  EXPECT_GE(t[0].seconds, 0.1);
  EXPECT_LT(t[0].seconds, 10.0);
  EXPECT_EQ(t[1].name, "match");
  EXPECT_TRUE(t[1].skipped);
  EXPECT_EQ(t[1].seconds, 0.0);
  EXPECT_EQ(t[2].name, "terrain");
  EXPECT_GE(t[2].seconds, 2.0);
  EXPECT_TRUE(t[3].skipped);
  EXPECT_EQ(t[3].seconds, 0.0);
  std::istringstream lines(log_.str());
  std::string line;
  std::getline(lines, line);
  EXPECT_THAT(line, ::testing::MatchesRegex("stage match: [0-9]+\\.[0-9] s"));
  std::getline(lines, line);
  EXPECT_EQ(line, "stage match: 0.0 s (done before, skipped)");
  std::getline(lines, line);
  EXPECT_THAT(line, HasSubstr("stage terrain: 2."));
  std::getline(lines, line);
  EXPECT_EQ(line, "stage extract: 0.0 s (done before, skipped)");
}

}  // namespace
}  // namespace aat

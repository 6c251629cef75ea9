// SPDX-License-Identifier: BSD-3-Clause
// `mpirun -n N aat run` (issue 16, docs/cluster.md) on the hand-made block
// with a gross heading error in one image (so the match stage runs twice:
// the heading check re-matches that image's pairs), against the same run in
// one process:
//  - -n 2 and -n 3 (oversubscribed on a 2-core machine): the workers
//    extracted images and matched pairs (the log says how many), and the
//    workspace database holds the single run's features, matches and
//    two-view geometries exactly, the tie points are the same files, the
//    adjusted orientation the same within what two single runs differ by
//    (the adjustment's threads add in varying order: 1e-9 m);
//  - a worker killed in the match stage (AAT_KILL_WORKER_AT) makes the run
//    fail, with an intact database; the rerun resumes (the pairs done
//    before are unchanged) and ends with the single run's tie points.
// Built only with MPI (AAT_MPIEXEC is its launcher).
#include "matching/database.h"
#include "tests/integration/handmade_block.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;

std::string Aat() { return testing::AatExecutable(); }

std::string MpiExec() {
  const char* exec = std::getenv("AAT_MPIEXEC");
  return exec ? exec : "";
}

// The launcher's command line: as root in a container (CI), with more ranks
// than cores.
std::string MpiRun(int ranks) {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
         MpiExec() + " --oversubscribe -n " + std::to_string(ranks) + " ";
}

// The number in "...; N on the workers" of the stage's report line(s),
// summed (the match stage reports once per round).
int OnTheWorkers(const std::string& log, const std::string& stage) {
  const std::regex line("(^|\\n)" + stage +
                        ": [^\\n]*; ([0-9]+) on the workers");
  int total = 0;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line);
       it != std::sregex_iterator();
       ++it) {
    total += std::stoi((*it)[2]);
  }
  return total;
}

// image -> centre and angles of an orientation table.
std::map<std::string, std::vector<double>> ReadOrientation(
    const std::string& path) {
  std::map<std::string, std::vector<double>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("image", 0) == 0) continue;
    std::istringstream fields(line);
    std::string name, value;
    std::getline(fields, name, ',');
    std::vector<double> v;
    while (v.size() < 6 && std::getline(fields, value, ',')) {
      v.push_back(std::stod(value));
    }
    rows[name] = v;
  }
  return rows;
}

// The extract and match report lines of a run's log, printed.
void PrintStageLines(const std::string& label, const std::string& log) {
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("extract: ", 0) == 0 || line.rfind("match: ", 0) == 0) {
      std::printf("[ %s ] %s\n", label.c_str(), line.c_str());
    }
  }
}

// Every feature, match and two-view geometry of two workspace databases
// equal; the first difference otherwise.
std::string CompareWorkspaces(const std::string& a_path,
                              const std::string& b_path) {
  const Database a(a_path, Database::OpenMode::kReadOnly);
  const Database b(b_path, Database::OpenMode::kReadOnly);
  const auto images = a.ReadImages();
  if (images != b.ReadImages()) return "image lists differ";
  for (const auto& [id, name] : images) {
    const auto fa = a.ReadFeatures(id), fb = b.ReadFeatures(id);
    if (!fa || !fb) return name + ": no features";
    if (fa->size() != fb->size()) return name + ": keypoint counts differ";
    for (size_t i = 0; i < fa->size(); ++i) {
      if (fa->keypoints[i].x_px != fb->keypoints[i].x_px ||
          fa->keypoints[i].y_px != fb->keypoints[i].y_px ||
          fa->keypoints[i].scale_px != fb->keypoints[i].scale_px) {
        return name + ": keypoint " + std::to_string(i) + " differs";
      }
    }
    if (cv::countNonZero(fa->descriptors != fb->descriptors) != 0) {
      return name + ": descriptors differ";
    }
  }
  const auto pairs = a.ReadTwoViewGeometryPairs();
  if (pairs != b.ReadTwoViewGeometryPairs()) return "pair lists differ";
  for (const auto& [i, j] : pairs) {
    const std::string pair = std::to_string(i) + "-" + std::to_string(j);
    if (!(a.ReadMatches(i, j) == b.ReadMatches(i, j))) {
      return pair + ": putative matches differ";
    }
    const auto ga = a.ReadTwoViewGeometry(i, j),
               gb = b.ReadTwoViewGeometry(i, j);
    if (!ga || !gb) return pair + ": no geometry";
    if (!(ga->inlier_matches == gb->inlier_matches)) {
      return pair + ": inliers differ";
    }
    if (ga->config != gb->config || ga->fundamental != gb->fundamental ||
        ga->essential != gb->essential) {
      return pair + ": geometry differs";
    }
  }
  if (pairs.empty()) return "no pairs";
  return "";
}

class MpiRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (Aat().empty() || !fs::exists(Aat()) || MpiExec().empty()) return;
    dir_ = new testing::TempDir();
    project_ = new std::string(
        testing::WriteHandMadeBlock(*dir_ / "block", /*yaw_error_deg=*/180.0));
    single_log_ = new std::string();
    single_rc_ = testing::RunCommand(RunLine(*dir_ / "single"), single_log_);
    PrintStageLines("single", *single_log_);
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete project_;
    delete single_log_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (dir_ == nullptr) {
      GTEST_SKIP() << "aat not built with MPI (no AAT_MPIEXEC)";
    }
    ASSERT_EQ(single_rc_, 0) << *single_log_;
    // The block makes the heading check re-match (the match stage twice).
    ASSERT_NE(single_log_->find("match: "), std::string::npos);
  }
  static std::string RunLine(const std::string& out) {
    return Aat() + " run " + *project_ + " --out " + out +
           " --no-html --max-features 2000 " + testing::kHandMadeBlockFlags;
  }
  static std::string Single() { return *dir_ / "single"; }

  // The results of the run in `out` against the single-process run's.
  static void ExpectSameResults(const std::string& out) {
    EXPECT_EQ(CompareWorkspaces(Single() + "/workspace/database.db",
                                out + "/workspace/database.db"),
              "");
    for (const char* file :
         {"workspace/tiepoints_image.csv", "workspace/tiepoints_object.csv"}) {
      const std::string a = testing::ReadTextFile(Single() + "/" + file);
      EXPECT_FALSE(a.empty()) << file;
      EXPECT_TRUE(a == testing::ReadTextFile(out + "/" + file)) << file;
    }
    const auto a = ReadOrientation(Single() + "/adjustment/orientation.csv");
    const auto b = ReadOrientation(out + "/adjustment/orientation.csv");
    ASSERT_EQ(a.size(), 8u);
    ASSERT_EQ(b.size(), a.size());
    for (const auto& [name, row] : a) {
      ASSERT_EQ(b.at(name).size(), 6u) << name;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(b.at(name)[k], row[k], 1e-6) << name << " centre " << k;
        EXPECT_NEAR(b.at(name)[3 + k], row[3 + k], 1e-6)
            << name << " angle " << k;
      }
    }
  }

  static testing::TempDir* dir_;
  static std::string* project_;
  static std::string* single_log_;
  static int single_rc_;
};
testing::TempDir* MpiRunTest::dir_ = nullptr;
std::string* MpiRunTest::project_ = nullptr;
std::string* MpiRunTest::single_log_ = nullptr;
int MpiRunTest::single_rc_ = -1;

TEST_F(MpiRunTest, TwoAndThreeRanksGiveTheSingleProcessResults) {
  EXPECT_EQ(OnTheWorkers(*single_log_, "extract"), 0);
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE("mpirun -n " + std::to_string(ranks));
    const std::string out = *dir_ / ("n" + std::to_string(ranks));
    std::string log;
    ASSERT_EQ(testing::RunCommand(MpiRun(ranks) + RunLine(out), &log), 0)
        << log;
    PrintStageLines("-n " + std::to_string(ranks), log);
    // The workers did part of the work (rank 0's threads the rest).
    EXPECT_GT(OnTheWorkers(log, "extract"), 0) << log;
    EXPECT_GT(OnTheWorkers(log, "match"), 0) << log;
    ExpectSameResults(out);
  }
}

TEST_F(MpiRunTest, AKilledWorkerFailsTheRunAndTheRerunResumes) {
  const std::string out = *dir_ / "killed";
  std::string log;
  // A worker receives at most the 8 images of the extraction, so its 9th
  // item is a pair; the two workers receive about 25 items in the first
  // match round (see the printed lines), so one of them reaches 9 there.
  EXPECT_NE(testing::RunCommand("AAT_WORKER_THREADS=2 AAT_KILL_WORKER_AT=9 " +
                                    MpiRun(3) + RunLine(out),
                                &log),
            0)
      << log;
  PrintStageLines("killed", log);
  EXPECT_FALSE(fs::exists(out + "/workspace/tiepoints_image.csv"));
  ASSERT_TRUE(fs::exists(out + "/workspace/database.db"));
  EXPECT_EQ(testing::SqliteIntegrityCheck(out + "/workspace/database.db"),
            "ok");
  ASSERT_EQ(testing::RunCommand(MpiRun(3) + RunLine(out), &log), 0) << log;
  PrintStageLines("rerun", log);
  // Resumed: the images and some pairs were done before the kill.
  EXPECT_NE(log.find("extract: 0 images extracted"), std::string::npos) << log;
  const std::regex unchanged(
      "match: [0-9]+ pairs: [^\\n]* ([1-9][0-9]*) unchanged");
  EXPECT_TRUE(std::regex_search(log, unchanged)) << log;
  ExpectSameResults(out);
}

}  // namespace
}  // namespace aat

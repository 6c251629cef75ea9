// SPDX-License-Identifier: BSD-3-Clause
// Plausibility warnings (evaluation/plausibility.h) through the CLI, on the
// simulator's fredrikstad cal10000 block (68 images, simulated tie points,
// about a second per adjustment) with a truth that set 6 models (small
// boresight, no interior-orientation error): `aat adjust` and `aat run`
// pass --strict; with one GNSS position off by 20 m both name the image in
// their log and outputs, and --strict turns that into a non-zero exit with
// every output written; summary.yaml says why, report.json has the
// warnings, and a resumed run fails again.
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const char kBadImage[] = "cal10000_s11_004";
const std::string kFlags = " --calibration 6 --threads 2";

class PlausibilityCli : public ::testing::Test {
 protected:
  void SetUp() override {
    aat_ = testing::AatExecutable();
    if (!fs::exists(aat_)) GTEST_SKIP() << "aat executable not built";
    std::string output;
    ASSERT_EQ(testing::RunCommand(
                  aat_ +
                      " simulate --preset fredrikstad --projects cal10000 "
                      "--boresight-gon 0.1 0.05 0.03 --interior-um 0 0 0 "
                      "--out " +
                      dir_.path() + "/sim",
                  &output),
              0)
        << output;
    project_ = dir_ / "sim/cal10000/project.yaml";
  }

  // Moves the GNSS position of kBadImage 20 m east.
  void PlantGnssBlunder() {
    const std::string path = dir_ / "sim/cal10000/gnss_imu.csv";
    std::istringstream in(testing::ReadTextFile(path));
    std::string text, line;
    int changed = 0;
    while (std::getline(in, line)) {
      if (line.rfind(std::string(kBadImage) + ",", 0) == 0) {
        std::vector<std::string> fields;
        std::stringstream ss(line);
        for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
        ASSERT_EQ(fields.size(), 9u) << line;  // image,time,strip,X,...
        std::ostringstream x;
        x.precision(12);
        x << std::stod(fields[3]) + 20.0;
        fields[3] = x.str();
        line.clear();
        for (size_t i = 0; i < fields.size(); ++i)
          line += (i ? "," : "") + fields[i];
        ++changed;
      }
      text += line + "\n";
    }
    ASSERT_EQ(changed, 1);
    testing::WriteTextFile(path, text);
  }

  int Run(const std::string& args, std::string* output) {
    return testing::RunCommand(aat_ + " " + args, output);
  }

  testing::TempDir dir_;
  std::string aat_;
  std::string project_;
};

TEST_F(PlausibilityCli, CleanBlockPassesStrict) {
  std::string output;
  ASSERT_EQ(
      Run("adjust " + project_ + kFlags + " --strict --out " + dir_ / "adjust",
          &output),
      0)
      << output;
  EXPECT_THAT(output, Not(HasSubstr("warning: ")));
  EXPECT_THAT(testing::ReadTextFile(dir_ / "adjust/adjustment.json"),
              HasSubstr("\"plausibility_warnings\":[]"));
  ASSERT_EQ(Run("run " + project_ + kFlags + " --strict --no-html --out " +
                    dir_ / "run",
                &output),
            0)
      << output;
  EXPECT_THAT(output, Not(HasSubstr("warning: ")));
  const YAML::Node summary = YAML::LoadFile(dir_ / "run/summary.yaml");
  EXPECT_FALSE(summary["strict_failure"]);
  ASSERT_TRUE(summary["warnings"]);
  EXPECT_EQ(summary["warnings"].size(), 0u);
  EXPECT_THAT(testing::ReadTextFile(dir_ / "run/report/report.json"),
              HasSubstr("\"plausibility_warnings\":[]"));
}

TEST_F(PlausibilityCli, AdjustNamesTheBlunderAndStrictFails) {
  PlantGnssBlunder();
  std::string output;
  ASSERT_EQ(
      Run("adjust " + project_ + kFlags + " --out " + dir_ / "plain", &output),
      0)
      << output;
  EXPECT_THAT(output, HasSubstr("warning: gnss_residuals: "));
  EXPECT_THAT(output, HasSubstr(std::string(kBadImage) + " X -"));

  EXPECT_NE(
      Run("adjust " + project_ + kFlags + " --strict --out " + dir_ / "strict",
          &output),
      0)
      << output;
  EXPECT_THAT(output, HasSubstr("plausibility (--strict)"));
  EXPECT_THAT(output, HasSubstr("gnss_residuals"));
  for (const char* file : {"adjustment.json",
                           "orientation.csv",
                           "calibration.yaml",
                           "points.csv"}) {
    EXPECT_TRUE(fs::exists(dir_ / (std::string("strict/") + file))) << file;
  }
  const std::string json =
      testing::ReadTextFile(dir_ / "strict/adjustment.json");
  EXPECT_THAT(json,
              HasSubstr("\"plausibility_failure\":\"plausibility (--strict)"));
  EXPECT_THAT(json, HasSubstr("\"code\":\"gnss_residuals\""));
}

TEST_F(PlausibilityCli, RunStrictFailsSaysWhyAndFailsAgainWhenResumed) {
  PlantGnssBlunder();
  const std::string args =
      "run " + project_ + kFlags + " --strict --no-html --out " + dir_ / "run";
  std::string output;
  EXPECT_NE(Run(args, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("warning: gnss_residuals: "));
  EXPECT_THAT(output, HasSubstr("run: FAILED: plausibility (--strict)"));
  const YAML::Node summary = YAML::LoadFile(dir_ / "run/summary.yaml");
  ASSERT_TRUE(summary["strict_failure"])
      << testing::ReadTextFile(dir_ / "run/summary.yaml");
  EXPECT_THAT(summary["strict_failure"].as<std::string>(),
              HasSubstr("gnss_residuals"));
  bool named = false;
  for (const YAML::Node& w : summary["warnings"]) {
    if (w["code"].as<std::string>() != "gnss_residuals") continue;
    EXPECT_EQ(w["severity"].as<std::string>(), "warning");
    EXPECT_THAT(w["message"].as<std::string>(), HasSubstr(kBadImage));
    named = true;
  }
  EXPECT_TRUE(named);
  EXPECT_TRUE(fs::exists(dir_ / "run/colmap/points3D.txt"));
  EXPECT_THAT(testing::ReadTextFile(dir_ / "run/report/report.json"),
              HasSubstr("\"code\":\"gnss_residuals\""));

  // Resumed: every stage skipped, the failure read back from summary.yaml.
  EXPECT_NE(Run(args, &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("(done before, skipped)"));
  EXPECT_THAT(output, HasSubstr("run: FAILED: plausibility (--strict)"));
  // Without --strict the same block passes with its warnings.
  EXPECT_EQ(Run("run " + project_ + kFlags + " --no-html --out " + dir_ / "run",
                &output),
            0)
      << output;
  EXPECT_THAT(output, HasSubstr("warning: gnss_residuals: "));
}

}  // namespace
}  // namespace aat

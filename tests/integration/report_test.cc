// SPDX-License-Identifier: BSD-3-Clause
// The report a photogrammetrist reads (issue 17), on the simulator's
// fredrikstad cal10000 block (68 images, simulated tie points) with a known
// boresight misalignment, oriented by `aat run --calibration 6`:
//   - report.html shows the calibration each adjustment estimated, with its
//     sigma, beside the simulator's truth and (estimate - truth) / sigma,
//     and the calibration DSO used, separately;
//   - the tie-point section is there for every adjustment, its counts the
//     same as summary.yaml's;
//   - every figure is a PNG that decodes (its header and size), none empty;
//   - headless Chromium renders report.html without a JavaScript error and
//     decodes every figure (skipped without Debian's chromium);
//   - `ogrinfo` reads block.gpkg: its five layers, their feature counts
//     against report.json, the project CRS (skipped without gdal-bin).
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace aat {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kRadToMgon = 200000.0 / M_PI;
// The truth of the simulated boresight misalignment, gon.
constexpr double kBoresightGon[3] = {0.1, 0.05, 0.03};

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    aat_ = new std::string(testing::AatExecutable());
    if (!fs::exists(*aat_)) return;
    dir_ = new testing::TempDir;
    std::string output;
    ASSERT_EQ(testing::RunCommand(
                  *aat_ +
                      " simulate --preset fredrikstad --projects cal10000 "
                      "--boresight-gon 0.1 0.05 0.03 --interior-um 0 0 0 "
                      "--out " +
                      dir_->path() + "/sim",
                  &output),
              0)
        << output;
    ASSERT_EQ(testing::RunCommand(*aat_ + " run " + (*dir_ / "sim/cal10000") +
                                      "/project.yaml --calibration 6 "
                                      "--threads 2 --out " +
                                      (*dir_ / "run"),
                                  &output),
              0)
        << output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete aat_;
  }
  void SetUp() override {
    if (!fs::exists(*aat_)) GTEST_SKIP() << "aat executable not built";
    ASSERT_TRUE(fs::exists(*dir_ / "run/report/report.html"))
        << "report.html not written (python3 with matplotlib needed)";
    html_ = testing::ReadTextFile(*dir_ / "run/report/report.html");
    report_ = YAML::LoadFile(*dir_ / "run/report/report.json");
  }

  static std::string* aat_;
  static testing::TempDir* dir_;
  std::string html_;
  YAML::Node report_;
};
std::string* ReportTest::aat_ = nullptr;
testing::TempDir* ReportTest::dir_ = nullptr;

// The HTML row of `parameter` in the calibration table that follows
// `heading`, its cells.
std::vector<std::string> Row(const std::string& html,
                             const std::string& heading,
                             const std::string& parameter) {
  const size_t section = html.find(heading);
  if (section == std::string::npos) return {};
  const size_t row = html.find("<tr><td>" + parameter + "</td>", section);
  if (row == std::string::npos) return {};
  const std::string text = html.substr(row, html.find("</tr>", row) - row);
  std::vector<std::string> cells;
  const std::regex cell("<td>([^<]*)</td>");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), cell);
       it != std::sregex_iterator();
       ++it) {
    cells.push_back((*it)[1]);
  }
  return cells;
}

TEST_F(ReportTest, EstimatedCalibrationWithSigmaBesideTheTruth) {
  EXPECT_THAT(html_,
              HasSubstr("Calibration used for direct sensor orientation"));
  const char* axes[] = {"roll", "pitch", "yaw"};
  int columns = 0;
  for (const char* key : {"iso", "aat"}) {
    const YAML::Node column = report_[key];
    if (!column) continue;
    ++columns;
    const std::string heading = "<h3>" + column["label"].as<std::string>();
    for (int axis = 0; axis < 3; ++axis) {
      const std::string name = std::string("boresight_") + axes[axis];
      YAML::Node estimate;
      for (const YAML::Node& e : column["calibration"]) {
        if (e["name"].as<std::string>() == name) estimate = e;
      }
      ASSERT_TRUE(estimate) << key << " " << name;
      ASSERT_TRUE(estimate["estimated"].as<bool>()) << key << " " << name;
      const double value = estimate["value"].as<double>() * kRadToMgon;
      const double sigma = estimate["sigma"].as<double>() * kRadToMgon;
      const std::vector<std::string> cells = Row(html_, heading, name);
      // parameter, unit, estimate, a priori, sigma, truth, normalised.
      ASSERT_EQ(cells.size(), 7u) << key << " " << name;
      EXPECT_EQ(cells[1], "mgon");
      EXPECT_NEAR(std::stod(cells[2]), value, 0.006) << key << " " << name;
      EXPECT_NEAR(std::stod(cells[4]), sigma, 0.006) << key << " " << name;
      EXPECT_GT(sigma, 0.0);
      // The truth is the simulator's, and the estimate is near it: a wrong
      // axis (0.1 gon against 0.03) or unit would be tens of sigma off.
      const double truth = kBoresightGon[axis] * 1000.0;
      EXPECT_NEAR(std::stod(cells[5]), truth, 0.006) << key << " " << name;
      const double normalised = std::stod(cells[6]);
      EXPECT_NEAR(normalised, (value - truth) / sigma, 0.006);
      EXPECT_LT(std::abs(normalised), 5.0) << key << " " << name;
    }
    // The correlation matrix of the estimated parameters: symmetric, unit
    // diagonal, one row per estimated parameter.
    const YAML::Node corr = column["calibration_correlation"];
    int estimated = 0;
    for (const YAML::Node& e : column["calibration"])
      estimated += e["estimated"].as<bool>();
    ASSERT_EQ(corr["names"].size(), static_cast<size_t>(estimated));
    ASSERT_EQ(corr["matrix"].size(), static_cast<size_t>(estimated));
    for (int r = 0; r < estimated; ++r) {
      EXPECT_NEAR(corr["matrix"][r][r].as<double>(), 1.0, 1e-9);
      for (int c = 0; c < estimated; ++c) {
        EXPECT_NEAR(corr["matrix"][r][c].as<double>(),
                    corr["matrix"][c][r].as<double>(),
                    1e-9);
      }
    }
  }
  EXPECT_GE(columns, 1);
}

TEST_F(ReportTest, TiePointSectionMatchesTheSummary) {
  const YAML::Node summary = YAML::LoadFile(*dir_ / "run/summary.yaml");
  const YAML::Node column = report_["iso"] ? report_["iso"] : report_["aat"];
  ASSERT_TRUE(column);
  const YAML::Node tp = column["tie_points"];
  ASSERT_TRUE(tp);
  EXPECT_THAT(
      html_,
      HasSubstr("Tie-point quality: " + column["label"].as<std::string>()));
  // Every adjusted tie point has 2 or more rays here.
  EXPECT_EQ(tp["num_points"].as<int>(), summary["num_tie_points"].as<int>());
  int points = 0, rays = 0;
  for (const YAML::Node& bin : tp["rays_histogram"]) {
    points += bin[1].as<int>();
    rays += bin[0].as<int>() * bin[1].as<int>();
  }
  EXPECT_EQ(points, tp["num_points"].as<int>());
  int observations = 0;
  for (const YAML::Node& image : tp["images"])
    observations += image["num_points"].as<int>();
  EXPECT_EQ(observations, rays);
  EXPECT_EQ(tp["images"].size(), 68u);
}

// Each <img> is an inline PNG: the signature and an IHDR of a plausible
// size after base64 decoding.
TEST_F(ReportTest, EveryFigureIsAPng) {
  // Searched, not matched with std::regex: it recurses per character and
  // overflows the stack on a figure's 100 kB of base64.
  const std::string tag = "<img src=\"data:image/png;base64,";
  int figures = 0;
  for (size_t at = html_.find(tag); at != std::string::npos;
       at = html_.find(tag, at + 1), ++figures) {
    const size_t end = html_.find('"', at + tag.size());
    ASSERT_NE(end, std::string::npos);
    ASSERT_GT(end - at - tag.size(), 1000u) << "figure " << figures;
    const std::string b64 = html_.substr(at + tag.size(), 44);
    static const std::string alphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string bytes;
    int bits = 0, value = 0;
    for (char ch : b64) {
      value = ((value << 6) | static_cast<int>(alphabet.find(ch))) & 0xffff;
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        bytes.push_back(static_cast<char>((value >> bits) & 0xff));
      }
    }
    ASSERT_GE(bytes.size(), 24u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    EXPECT_EQ(bytes.substr(12, 4), "IHDR");
    const auto be32 = [&](int at) {
      return (static_cast<unsigned char>(bytes[at]) << 24) |
             (static_cast<unsigned char>(bytes[at + 1]) << 16) |
             (static_cast<unsigned char>(bytes[at + 2]) << 8) |
             static_cast<unsigned char>(bytes[at + 3]);
    };
    EXPECT_GT(be32(16), 100);  // width, px
    EXPECT_GT(be32(20), 100);  // height, px
  }
  // Two correlation maps at most, the tie-point figures and links of each
  // column, the four plots.
  EXPECT_GE(figures, 6);
}

// The GeoPackage read by GDAL's own command-line reader: its layers, their
// feature counts against report.json, the project CRS.
TEST_F(ReportTest, GeoPackageReadByOgrinfo) {
  if (std::system("command -v ogrinfo > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "ogrinfo (Debian's gdal-bin) is not installed";
  const std::string gpkg = *dir_ / "run/report/block.gpkg";
  const YAML::Node summary = YAML::LoadFile(*dir_ / "run/summary.yaml");
  EXPECT_EQ(summary["geopackage"].as<std::string>(), gpkg);
  std::string output;
  ASSERT_EQ(testing::RunCommand("ogrinfo -ro -so -al '" + gpkg + "'", &output),
            0)
      << output;
  std::map<std::string, int> counts;
  std::string layer;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("Layer name: ", 0) == 0) layer = line.substr(12);
    if (line.rfind("Feature Count: ", 0) == 0)
      counts[layer] = std::stoi(line.substr(15));
  }
  // One set of images for DSO and for each adjustment; tie points and
  // control points of the adjustments, check points of every column.
  int columns = 1, ties = 0, ground = 0;
  const int check =
      static_cast<int>(report_["dso"]["check_points"]["points"].size());
  for (const char* key : {"iso", "aat"}) {
    if (!report_[key]) continue;
    ++columns;
    ties += report_[key]["tie_points"]["num_points"].as<int>();
    if (report_[key]["control"].as<std::string>() != "none")
      ground += report_[key]["num_control_points"].as<int>();
  }
  ground += columns * check;
  const int images = 68 * columns;
  EXPECT_EQ(counts,
            (std::map<std::string, int>{{"footprints", images},
                                        {"projection_centres", images},
                                        {"tie_points", ties},
                                        {"control_points", ground},
                                        {"residual_vectors", ground}}))
      << output;
  EXPECT_GT(ground, 0);
  // The project's CRS, EPSG:32632 (UTM 32N).
  EXPECT_THAT(output, HasSubstr("ID[\"EPSG\",32632]]")) << output;
  EXPECT_THAT(output, HasSubstr("Geometry: 3D Point"));
  EXPECT_THAT(output, HasSubstr("Geometry: Polygon"));
}

// The report as a user sees it: headless Chromium renders it without a
// JavaScript error and decodes every figure (scripts/check_report_html.py).
TEST_F(ReportTest, RendersInChromiumWithEveryFigure) {
  std::string output;
  const int status = testing::RunCommand(
      "python3 '" + testing::SourceDir() + "/scripts/check_report_html.py' '" +
          (*dir_ / "run/report/report.html") + "' --screenshot '" +
          (*dir_ / "run/report/screenshot.png") + "'",
      &output);
  if (status == 77) GTEST_SKIP() << output;
  EXPECT_EQ(status, 0) << output;
  EXPECT_THAT(output, HasSubstr(" 0 problems")) << output;
  EXPECT_THAT(output, HasSubstr("Tie-point quality")) << output;
  EXPECT_THAT(output, HasSubstr("GIS layers")) << output;
  EXPECT_GT(fs::file_size(*dir_ / "run/report/screenshot.png"), 10000u);
}

}  // namespace
}  // namespace aat

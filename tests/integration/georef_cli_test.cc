// SPDX-License-Identifier: BSD-3-Clause
// `aat georef` end to end: a hand-made local project, and bad input that
// must fail with one line naming file and line while leaving --out alone.
#include "io/csv.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace aat {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Crs `local`: R_n^m is the NED -> ENU swap E = [0 1 0; 1 0 0; 0 0 -1] and
// the aerial mounting R_c^b0 is the same matrix, so for roll = pitch = 0:
//   yaw 0:  R = E I E = I                      -> omega = phi = kappa = 0;
//   yaw 90: R = E Rz(90) E = Rz(-90)           -> kappa = -90 deg
// (image y', the flight direction, points east). No lever arm: X0 = GNSS.
const char kProject[] =
    "crs: local\n"
    "angle_unit: deg\n"
    "gnss_imu: gnss.csv\n"
    "cameras:\n"
    "  - {id: 1, camera_constant_mm: 100, pixel_pitch_mm: 0.01,"
    " image_size_px: [1000, 800]}\n";
const char kGnss[] =
    "image,time,X,Y,Z,roll,pitch,yaw,strip\n"
    "a.jpg,0,100,200,1000,0,0,0,1\n"
    "b.jpg,10,300,200,1000,0,0,90,2\n";

std::string Georef(const testing::TempDir& dir, const std::string& out) {
  std::string output;
  const int code =
      testing::RunCommand(testing::AatExecutable() + " georef " +
                              dir / "project.yaml" + " --out " + out,
                          &output);
  return std::to_string(code) + "|" + output;
}

TEST(GeorefCli, Nominal) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml", kProject);
  testing::WriteTextFile(dir / "gnss.csv", kGnss);
  const std::string result = Georef(dir, dir / "out");
  ASSERT_EQ(result.substr(0, 2), "0|") << result;
  const CsvTable table = CsvTable::Read(dir / "out/orientation.csv", {});
  ASSERT_EQ(table.NumRows(), 2u);
  EXPECT_EQ(table.GetString(0, "image"), "a.jpg");
  EXPECT_NEAR(table.GetDouble(0, "X0"), 100.0, 1e-9);
  EXPECT_NEAR(table.GetDouble(0, "Y0_m"), 200.0, 1e-9);
  EXPECT_NEAR(table.GetDouble(0, "Z0"), 1000.0, 1e-9);
  for (const char* angle : {"omega", "phi", "kappa"}) {
    EXPECT_NEAR(table.GetDouble(0, angle), 0.0, 1e-9) << angle;
  }
  EXPECT_NEAR(table.GetDouble(1, "omega"), 0.0, 1e-9);
  EXPECT_NEAR(table.GetDouble(1, "phi"), 0.0, 1e-9);
  EXPECT_NEAR(table.GetDouble(1, "kappa"), -90.0, 1e-9);
  EXPECT_NEAR(table.GetDouble(1, "X0"), 300.0, 1e-9);
  EXPECT_TRUE(fs::is_regular_file(dir / "out/calibration.yaml"));
}

// A non-number on line 3 of the GNSS/IMU file.
TEST(GeorefCli, BadCsvFailsWithOneLineAndWritesNothing) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml", kProject);
  testing::WriteTextFile(dir / "gnss.csv",
                         "image,time,X,Y,Z,roll,pitch,yaw\n"
                         "a.jpg,0,100,200,1000,0,0,0\n"
                         "b.jpg,10,3OO,200,1000,0,0,90\n");
  const std::string result = Georef(dir, dir / "out");
  EXPECT_NE(result.substr(0, 2), "0|") << result;
  const std::string message = result.substr(result.find('|') + 1);
  EXPECT_THAT(message, HasSubstr(dir / "gnss.csv" + ":3: field 'X'"));
  // One line (and its newline).
  EXPECT_EQ(message.find('\n'), message.size() - 1) << message;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(GeorefCli, ExistingOutputFolderIsLeftUntouched) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml", kProject);
  testing::WriteTextFile(dir / "gnss.csv",
                         "image,time,X,Y,Z,roll,pitch,yaw\n"
                         "a.jpg,0,100,200,1000,0,0,0\n"
                         "a.jpg,10,300,200,1000,0,0,nan\n");
  testing::WriteTextFile(dir / "out/orientation.csv", "earlier result\n");
  const std::string result = Georef(dir, dir / "out");
  EXPECT_NE(result.substr(0, 2), "0|") << result;
  EXPECT_THAT(result, HasSubstr(dir / "gnss.csv" + ":3: field 'image'"));
  EXPECT_EQ(testing::ReadTextFile(dir / "out/orientation.csv"),
            "earlier result\n");
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir / "out")) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
}

TEST(GeorefCli, UnknownKeyInProject) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml",
                         std::string(kProject) + "colour: blue\n");
  testing::WriteTextFile(dir / "gnss.csv", kGnss);
  const std::string result = Georef(dir, dir / "out");
  EXPECT_NE(result.substr(0, 2), "0|") << result;
  EXPECT_THAT(
      result,
      HasSubstr(dir / "project.yaml" + ":6: field 'colour': unknown key"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The one parser of --calibration for `aat adjust` and `aat run`
// (pipeline/calibration_groups.h): sets, groups files, and every error named
// by file and key. `aat run` used to turn an unknown mode into FIXED.
#include "pipeline/calibration_groups.h"

#include "tests/test_utils.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

TEST(CalibrationGroups, NamedSets) {
  EXPECT_EQ(CalibrationConfig("0").boresight.mode, ParameterMode::FIXED);
  EXPECT_EQ(CalibrationConfig("6").boresight.mode, ParameterMode::FREE);
  EXPECT_EQ(CalibrationConfig("6").camera_constant.mode, ParameterMode::FIXED);
  EXPECT_EQ(CalibrationConfig("9").camera_constant.mode, ParameterMode::FREE);
  EXPECT_EQ(CalibrationConfig("auto").radial_distortion.mode,
            ParameterMode::AUTO);
}

TEST(CalibrationGroups, AGroupsFileOnItsBaseSet) {
  testing::TempDir dir;
  const std::string path = dir / "groups.yaml";
  testing::WriteTextFile(
      path,
      "set: \"9\"\n"
      "boresight: fixed\n"
      "principal_point: {mode: prior, sigma: [0.005, 0.004]}\n"
      "strip_gnss_drift: free\n"
      "time_offset: {mode: prior, sigma: 0.001}\n"
      "use_imu: false\n");
  const BundleAdjustmentConfig c = CalibrationConfig(path);
  EXPECT_EQ(c.boresight.mode, ParameterMode::FIXED);
  EXPECT_EQ(c.gnss_shift.mode, ParameterMode::FREE);       // from set 9
  EXPECT_EQ(c.camera_constant.mode, ParameterMode::FREE);  // from set 9
  EXPECT_EQ(c.principal_point.mode, ParameterMode::PRIOR);
  EXPECT_EQ(c.principal_point.sigma, (std::vector<double>{0.005, 0.004}));
  EXPECT_EQ(c.time_offset.sigma, (std::vector<double>{0.001}));
  EXPECT_EQ(c.strip_gnss_drift.mode, ParameterMode::FREE);
  EXPECT_TRUE(c.use_gnss);
  EXPECT_FALSE(c.use_imu);
  // Without set: the base is set 0.
  testing::WriteTextFile(path, "gnss_shift: free\n");
  EXPECT_EQ(CalibrationConfig(path).boresight.mode, ParameterMode::FIXED);
  EXPECT_EQ(CalibrationConfig(path).gnss_shift.mode, ParameterMode::FREE);
}

TEST(CalibrationGroups, ErrorsNameTheFileAndTheKey) {
  testing::TempDir dir;
  const std::string path = dir / "groups.yaml";
  for (const auto& [text, key] :
       std::vector<std::pair<std::string, std::string>>{
           {"boresight: fre\n", "boresight"},
           {"set: \"7\"\n", "set"},
           {"bore_sight: free\n", "bore_sight"},
           {"principal_point: {mode: prior, sigmas: [1]}\n", "sigmas"},
           {"principal_point: {mode: prior, sigma: x}\n", "groups.yaml"},
           {"boresight: [free\n", "groups.yaml"},
           {"- free\n", "not a YAML map"}}) {
    testing::WriteTextFile(path, text);
    try {
      CalibrationConfig(path);
      ADD_FAILURE() << "no error for " << text;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(key), std::string::npos) << what;
    }
  }
  EXPECT_THROW(CalibrationConfig(dir / "missing.yaml"), std::invalid_argument);
  EXPECT_THROW(CalibrationConfig("7"), std::invalid_argument);
}

}  // namespace
}  // namespace aat

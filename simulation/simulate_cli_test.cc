// SPDX-License-Identifier: BSD-3-Clause
// Smoke test of `aat simulate` and the Must-show of issue 3: `aat georef` on a
// simulated project, compared with truth/, shows exactly the configured
// systematic errors plus noise.
#include "core/rotation.h"
#include "io/project_io.h"
#include "simulation/presets.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

namespace aat {
namespace {

using testing::AatExecutable;
using testing::ReadTextFile;
using testing::RunCommand;
using testing::TempDir;

TEST(SimulateCommand, WritesTheLibrarysBytesAndGeorefShowsTheSystematics) {
  TempDir dir;
  std::string output;
  const std::string aat = AatExecutable();
  ASSERT_EQ(
      RunCommand(aat + " simulate --preset fredrikstad --out " + dir.path() +
                     "/sim --seed 5 --projects cal10000 --gnss-shift-m 0.5 "
                     "-0.3 0.2",
                 &output),
      0)
      << output;
  EXPECT_NE(output.find("cal10000: 68 images"), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(dir / "sim/cal5000"));

  // The same bytes as the library with the same seed and override.
  SimulationPreset preset = FredrikstadPreset();
  preset.options.seed = 5;
  preset.options.truth.gnss_shift_m = Eigen::Vector3d(0.5, -0.3, 0.2);
  const SimulatedBlock block = SimulateBlock(preset.options);
  WriteSimulatedProject(block, preset.projects[1], dir / "lib");
  for (const char* file : {"project.yaml",
                           "gnss_imu.csv",
                           "tie_measurements.csv",
                           "truth/calibration.yaml",
                           "truth/orientation.csv"}) {
    EXPECT_EQ(ReadTextFile(dir / ("sim/cal10000/" + std::string(file))),
              ReadTextFile(dir / ("lib/" + std::string(file))))
        << file;
  }

  // aat georef without and with the true calibration.
  const std::string project_path = dir / "sim/cal10000/project.yaml";
  ASSERT_EQ(RunCommand(aat + " georef " + project_path + " --out " +
                           dir.path() + "/georef_zero",
                       &output),
            0)
      << output;
  ASSERT_EQ(RunCommand(aat + " georef " + project_path + " --out " +
                           dir.path() + "/georef_true --calibration " +
                           dir.path() + "/sim/cal10000/truth/calibration.yaml",
                       &output),
            0)
      << output;
  const Project project = LoadProject(project_path);
  const auto truth =
      ReadOrientationTable(dir / "sim/cal10000/truth/orientation.csv", project);
  const auto zero =
      ReadOrientationTable(dir / "georef_zero/orientation.csv", project);
  const auto with_truth =
      ReadOrientationTable(dir / "georef_true/orientation.csv", project);
  ASSERT_EQ(truth.size(), 68u);
  ASSERT_EQ(zero.size(), 68u);
  ASSERT_EQ(with_truth.size(), 68u);
  std::map<ImageId, ExteriorOrientation> true_eo;
  for (const OrientationRow& row : truth) true_eo[row.image_id] = row.eo;
  Eigen::Vector3d mean_zero = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_true = Eigen::Vector3d::Zero();
  double max_angle_true = 0.0;
  double min_angle_zero = 1e9;
  for (size_t i = 0; i < zero.size(); ++i) {
    const ExteriorOrientation& t = true_eo.at(zero[i].image_id);
    mean_zero += (zero[i].eo.center_in_mapping - t.center_in_mapping) / 68.0;
    min_angle_zero =
        std::min(min_angle_zero,
                 RotationAngleBetween(zero[i].eo.mapping_from_camera,
                                      t.mapping_from_camera));
    const ExteriorOrientation& u = true_eo.at(with_truth[i].image_id);
    mean_true +=
        (with_truth[i].eo.center_in_mapping - u.center_in_mapping) / 68.0;
    max_angle_true =
        std::max(max_angle_true,
                 RotationAngleBetween(with_truth[i].eo.mapping_from_camera,
                                      u.mapping_from_camera));
  }
  // Means within 4 sigma / sqrt(68) = 4.9 cm of the shift (resp. zero).
  const double bound = 4.0 * 0.1 / std::sqrt(68.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(mean_zero[k], Eigen::Vector3d(0.5, -0.3, 0.2)[k], bound);
    EXPECT_NEAR(mean_true[k], 0.0, bound);
  }
  // Zero calibration: every attitude is off by the boresight (~146 deg);
  // the true calibration leaves the IMU noise (< 5 sigma of 10.5 mgon).
  EXPECT_GT(min_angle_zero, DegToRad(140.0));
  EXPECT_LT(max_angle_true, 5.0 * MgonToRad(10.5));
}

TEST(SimulateCommand, RejectsUnknownPresetAndProject) {
  TempDir dir;
  std::string output;
  EXPECT_NE(RunCommand(AatExecutable() + " simulate --preset nowhere --out " +
                           dir.path(),
                       &output),
            0);
  EXPECT_NE(output.find("unknown preset"), std::string::npos) << output;
  EXPECT_NE(
      RunCommand(AatExecutable() + " simulate --preset fredrikstad --out " +
                     dir.path() + " --projects nothing",
                 &output),
      0);
  EXPECT_NE(output.find("no project"), std::string::npos) << output;
}

}  // namespace
}  // namespace aat

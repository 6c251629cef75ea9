// SPDX-License-Identifier: BSD-3-Clause
// Calibration YAML writer/reader (calibration_io.cc).
#include "core/logging.h"
#include "io/project_io.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aat {
namespace {

using ::testing::HasSubstr;

Project ProjectWithCameras(AngleUnit unit) {
  Project project;
  project.angle_unit = unit;
  project.frame = MappingFrame::Local();
  for (CameraId id : {1u, 2u}) {
    Camera camera;
    camera.camera_id = id;
    project.cameras[id] = camera;
  }
  return project;
}

SystemCalibration FullCalibration() {
  SystemCalibration c;
  c.boresight_rpy_rad = Eigen::Vector3d(1e-3, -2e-3, 2.5415926);
  c.gnss_shift_m = Eigen::Vector3d(0.1, -0.2, 0.3);
  c.lever_arm_correction_m = Eigen::Vector3d(0.01, 0.02, -0.03);
  c.time_offset_s = 0.0015;
  Eigen::Matrix<double, kNumCameraParams, 1> interior;
  interior << 0.012, -0.003, 0.004, 1e-5, -2e-7, 3e-9, 1e-6, -2e-6;
  c.interior_corrections[2] = interior;
  StripSystematics s;
  s.t0_s = 1234.5;
  s.gnss_shift_m = Eigen::Vector3d(1, 2, 3);
  s.gnss_drift_m_per_s = Eigen::Vector3d(1e-3, 2e-3, 3e-3);
  s.attitude_shift_rad = Eigen::Vector3d(1e-4, 2e-4, 3e-4);
  s.attitude_drift_rad_per_s = Eigen::Vector3d(1e-7, 2e-7, 3e-7);
  c.strips[3] = s;
  return c;
}

TEST(CalibrationYaml, WriteAndReadRoundTrip) {
  for (const AngleUnit unit :
       {AngleUnit::DEG, AngleUnit::GON, AngleUnit::RAD}) {
    testing::TempDir dir;
    const Project project = ProjectWithCameras(unit);
    const std::string path = dir / "calibration.yaml";
    CalibrationPrecision precision;
    precision.names = {"boresight_roll", "gnss_shift_z", "dc"};
    precision.sigma = Eigen::Vector3d(1e-5, 0.02, 0.004);
    precision.correlation.resize(3, 3);
    precision.correlation << 1, 0.2, -0.97, 0.2, 1, 0.1, -0.97, 0.1, 1;
    WriteCalibrationYaml(path, project, FullCalibration(), &precision);
    const SystemCalibration back = ReadCalibrationYaml(path, project);
    const SystemCalibration c = FullCalibration();
    EXPECT_LT((back.boresight_rpy_rad - c.boresight_rpy_rad).norm(), 1e-15);
    EXPECT_EQ(back.gnss_shift_m, c.gnss_shift_m);
    EXPECT_EQ(back.lever_arm_correction_m, c.lever_arm_correction_m);
    EXPECT_EQ(back.time_offset_s, c.time_offset_s);
    ASSERT_EQ(back.interior_corrections.size(), 1u);
    EXPECT_EQ(back.interior_corrections.at(2), c.interior_corrections.at(2));
    ASSERT_EQ(back.strips.size(), 1u);
    const StripSystematics& s = back.strips.at(3);
    EXPECT_EQ(s.t0_s, 1234.5);
    EXPECT_EQ(s.gnss_shift_m, c.strips.at(3).gnss_shift_m);
    EXPECT_EQ(s.gnss_drift_m_per_s, c.strips.at(3).gnss_drift_m_per_s);
    EXPECT_LT((s.attitude_shift_rad - c.strips.at(3).attitude_shift_rad).norm(),
              1e-18);
    EXPECT_LT(
        (s.attitude_drift_rad_per_s - c.strips.at(3).attitude_drift_rad_per_s)
            .norm(),
        1e-21);
    const std::optional<CalibrationPrecision> p =
        ReadCalibrationPrecision(path);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->names, precision.names);
    EXPECT_EQ(p->sigma, precision.sigma);
    EXPECT_EQ(p->correlation, precision.correlation);
  }
}

// The boresight is written in the project's unit: 0.1 gon = pi/2000 rad.
TEST(CalibrationYaml, AnglesInProjectUnit) {
  testing::TempDir dir;
  const Project project = ProjectWithCameras(AngleUnit::GON);
  SystemCalibration c;
  c.boresight_rpy_rad = Eigen::Vector3d(kPi / 2000, 0, -kPi / 2);
  const std::string path = dir / "calibration.yaml";
  WriteCalibrationYaml(path, project, c);
  const std::string text = testing::ReadTextFile(path);
  EXPECT_THAT(text, HasSubstr("angle_unit: gon\n"));
  EXPECT_THAT(text, HasSubstr("boresight_rpy: [0.1, 0, -100]\n"));
  EXPECT_FALSE(ReadCalibrationPrecision(path).has_value());
  // A hand-written file in degrees is read in its own unit.
  testing::WriteTextFile(path, "angle_unit: deg\nboresight_rpy: [0, 0, 180]\n");
  EXPECT_NEAR(
      ReadCalibrationYaml(path, project).boresight_rpy_rad.z(), kPi, 1e-15);
  // Without angle_unit the project's unit (gon) applies.
  testing::WriteTextFile(path, "boresight_rpy: [0, 0, 200]\n");
  EXPECT_NEAR(
      ReadCalibrationYaml(path, project).boresight_rpy_rad.z(), kPi, 1e-15);
}

TEST(CalibrationYaml, Errors) {
  testing::TempDir dir;
  const Project project = ProjectWithCameras(AngleUnit::DEG);
  const std::string path = dir / "calibration.yaml";
  const auto error_of = [&](const std::string& text) -> std::string {
    testing::WriteTextFile(path, text);
    try {
      ReadCalibrationYaml(path, project);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_THAT(error_of("gnss_shift_m: [0, 0, 0]\nshift: 1\n"),
              HasSubstr(path + ":2: field 'shift': unknown key"));
  EXPECT_THAT(error_of("angle_unit: mil\n"),
              HasSubstr(path + ":1: field 'angle_unit': unknown angle unit"));
  EXPECT_THAT(error_of("gnss_shift_m: [0, .nan, 0]\n"),
              HasSubstr(path + ":1: field 'gnss_shift_m[1]'"));
  EXPECT_THAT(error_of("time_offset_s: abc\n"),
              HasSubstr(path + ":1: field 'time_offset_s'"));
  EXPECT_THAT(
      error_of("interior:\n  - camera: 9\n"),
      HasSubstr(path + ":2: field 'interior[0].camera': unknown camera"));
  EXPECT_THAT(error_of("interior:\n  - camera: 1\n    dq: 1\n"),
              HasSubstr(path + ":3: field 'interior[0].dq': unknown key"));
  EXPECT_THAT(error_of("strips:\n  - strip: 1\n  - strip: 1\n"),
              HasSubstr(path + ":3: field 'strips[1].strip': strip 1 appears"));
  EXPECT_THAT(
      error_of("precision:\n  parameters: [a, b]\n  sigma: [1, 2]\n"
               "  correlation:\n    - [1, 2]\n    - [2, 1]\n"),
      HasSubstr(path + ":5: field 'precision.correlation': not a correlation"));
}

}  // namespace
}  // namespace aat

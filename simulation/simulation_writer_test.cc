// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/simulation_writer.h"

#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "io/project_io.h"
#include "simulation/presets.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;
using testing::ReadTextFile;
using testing::TempDir;

// Relative paths of all files below `dir`, sorted.
std::vector<std::string> ListFiles(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) {
      files.push_back(fs::relative(entry.path(), dir).string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

void WritePreset(uint64_t seed, const std::string& dir) {
  SimulationPreset preset = FredrikstadPreset();
  preset.options.seed = seed;
  WriteSimulation(
      SimulateBlock(preset.options), preset.description, preset.projects, dir);
}

TEST(WriteSimulation, SameSeedSameBytesOtherSeedOtherBytes) {
  TempDir a, b, c;
  WritePreset(7, a.path());
  WritePreset(7, b.path());
  WritePreset(8, c.path());
  const std::vector<std::string> files = ListFiles(a.path());
  // README.md + 4 projects * (5 files + 5 truth files).
  ASSERT_EQ(files.size(), 1u + 4u * 10u);
  EXPECT_EQ(files, ListFiles(b.path()));
  EXPECT_EQ(files, ListFiles(c.path()));
  int differing = 0;
  for (const std::string& file : files) {
    const std::string text = ReadTextFile(a / file);
    EXPECT_FALSE(text.empty()) << file;
    EXPECT_EQ(text, ReadTextFile(b / file)) << file;
    if (text != ReadTextFile(c / file)) ++differing;
  }
  // Another seed changes every observation and truth file; only project.yaml
  // (apart from its seed comment, so it differs too), the calibration truth
  // and README.md (seed line) could stay. Here: all data files differ.
  for (const char* name : {"cal5000/gnss_imu.csv",
                           "test5000/gnss_imu.csv",
                           "test5000/image_measurements.csv",
                           "test5000/tie_measurements.csv",
                           "test5000/truth/orientation.csv",
                           "test5000/truth/points.csv"}) {
    EXPECT_NE(ReadTextFile(a / name), ReadTextFile(c / name)) << name;
  }
  EXPECT_GE(differing, 4 * 8);
}

struct Statistics {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  int n = 0;
  void Add(const Eigen::Vector3d& v) {
    sum += v;
    sum2 += v.cwiseProduct(v);
    ++n;
  }
  Eigen::Vector3d Mean() const { return sum / n; }
  // Scatter about the mean.
  Eigen::Vector3d Std() const {
    return (sum2 / n - Mean().cwiseProduct(Mean())).cwiseMax(0.0).cwiseSqrt();
  }
};

// Attitude difference between a DSO rotation and the truth, expressed as the
// boresight angles that turn `body_from_camera` (the mounting the DSO used)
// into the mounting that would reproduce the truth from the same IMU angles.
Eigen::Vector3d AttitudeDifference(
    const Eigen::Matrix3d& body_from_camera,
    const Eigen::Matrix3d& dso_mapping_from_camera,
    const Eigen::Matrix3d& true_mapping_from_camera) {
  const Eigen::Matrix3d implied = body_from_camera *
                                  dso_mapping_from_camera.transpose() *
                                  true_mapping_from_camera;
  return BoresightFromMounting(body_from_camera, implied);
}

// Must show (issue 3): load the written project with io's reader, georeference
// it directly, compare with the truth: with a zero calibration the
// differences are the configured systematic errors plus noise, with the true
// calibration (read from truth/calibration.yaml) they are pure noise.
TEST(WriteSimulatedProject, LoadedProjectShowsExactlyTheSystematicErrors) {
  SimulationPreset preset = FredrikstadPreset();
  preset.options.seed = 11;
  const SimulatedBlock block = SimulateBlock(preset.options);
  const SimulatedProjectSpec& spec = preset.projects[3];
  ASSERT_EQ(spec.name, "test5000");
  TempDir dir;
  WriteSimulatedProject(block, spec, dir / "test5000");
  const Project project = LoadProject(dir / "test5000/project.yaml");

  // What the reader got: 181 images, 51 ground points of which 49 checks,
  // the GCP/ICP measurements of the test flight.
  ASSERT_EQ(project.images.size(), 181u);
  ASSERT_EQ(project.ground_points.size(), 51u);
  EXPECT_EQ(std::count_if(project.ground_points.begin(),
                          project.ground_points.end(),
                          [](const GroundPoint& p) {
                            return p.role == GroundPointRole::CHECK;
                          }),
            49);
  std::map<std::string, const SimulatedExposure*> truth_of;
  for (const SimulatedExposure& e : block.exposures)
    truth_of[e.image.name] = &e;
  std::map<std::string, size_t> point_of;
  for (size_t p = 0; p < block.points.size(); ++p)
    point_of[block.points[p].name] = p;
  size_t ground_measurements = 0;
  std::map<std::pair<std::string, std::string>, Eigen::Vector2d> observed;
  for (const SimulatedMeasurement& m : block.measurements) {
    const SimulatedExposure& e = block.exposures[m.exposure_index];
    const SimulatedPoint& p = block.points[m.point_index];
    if (e.flight_index == 2 && p.kind == SimulatedPointKind::GROUND) {
      ++ground_measurements;
      observed[{e.image.name, p.name}] = m.observed_xy_mm;
    }
  }
  ASSERT_EQ(project.measurements.size(), ground_measurements);
  for (const ImageMeasurement& m : project.measurements) {
    const std::string image = project.images[m.image_id - 1].name;
    std::string point;
    for (const GroundPoint& g : project.ground_points) {
      if (g.point_id == m.point_id) point = g.name;
    }
    ASSERT_TRUE(observed.count({image, point})) << image << " " << point;
    // 1e-4 px rounding of the file: < 1e-6 mm.
    EXPECT_LT((m.xy_mm - observed[{image, point}]).norm(), 1e-6);
  }
  for (const GroundPoint& g : project.ground_points) {
    EXPECT_LT((g.position_in_mapping -
               block.points[point_of.at(g.name)].observed_in_mapping)
                  .norm(),
              1e-3);
  }

  for (const Image& image : project.images) {
    const SimulatedExposure& e = *truth_of.at(image.name);
    EXPECT_EQ(image.strip_id, e.image.strip_id);
    EXPECT_NEAR(image.time_s, e.image.time_s, 1e-3);
    // The reader's mapping frame is the simulator's (explicit origin): GNSS
    // positions agree to the file's 0.1 mm rounding, R_n^m to 1e-9 rad.
    EXPECT_LT((image.gnss_imu.position_in_mapping -
               e.image.gnss_imu.position_in_mapping)
                  .norm(),
              1e-3);
    EXPECT_LT(RotationAngleBetween(image.gnss_imu.mapping_from_nav,
                                   e.image.gnss_imu.mapping_from_nav),
              1e-9);
  }

  const auto velocities = EstimateVelocities(project);
  const SystemCalibration zero;
  const SystemCalibration truth =
      ReadCalibrationYaml(dir / "test5000/truth/calibration.yaml", project);
  EXPECT_LT((truth.boresight_rpy_rad - block.true_calibration.boresight_rpy_rad)
                .norm(),
            1e-12);
  const Eigen::Matrix3d nominal = project.nominal_body_from_camera;
  const Eigen::Matrix3d true_mounting = BodyFromCameraOf(project, truth);
  Statistics attitude_zero, position_zero, attitude_true, position_true;
  for (const Image& image : project.images) {
    const SimulatedExposure& e = *truth_of.at(image.name);
    const Eigen::Vector3d v = velocities.at(image.image_id);
    const ExteriorOrientation dso_zero =
        DirectGeoreference(project, zero, image, v);
    const ExteriorOrientation dso_true =
        DirectGeoreference(project, truth, image, v);
    attitude_zero.Add(AttitudeDifference(
        nominal, dso_zero.mapping_from_camera, e.true_eo.mapping_from_camera));
    position_zero.Add(dso_zero.center_in_mapping - e.true_eo.center_in_mapping);
    attitude_true.Add(AttitudeDifference(true_mounting,
                                         dso_true.mapping_from_camera,
                                         e.true_eo.mapping_from_camera));
    position_true.Add(dso_true.center_in_mapping - e.true_eo.center_in_mapping);
  }
  const int n = attitude_zero.n;
  const Eigen::Vector3d imu_sigma = block.options.noise.imu_sigma_rad;
  const Eigen::Vector3d gnss_sigma = block.options.noise.gnss_sigma_m;
  const Eigen::Vector3d boresight = block.true_calibration.boresight_rpy_rad;
  const Eigen::Vector3d shift = block.true_calibration.gnss_shift_m;
  auto print = [](const char* what,
                  const Statistics& s,
                  double scale,
                  const char* unit) {
    std::printf("%s: mean [%.4f %.4f %.4f] std [%.4f %.4f %.4f] %s\n",
                what,
                scale * s.Mean().x(),
                scale * s.Mean().y(),
                scale * s.Mean().z(),
                scale * s.Std().x(),
                scale * s.Std().y(),
                scale * s.Std().z(),
                unit);
  };
  print("DSO zero calibration, attitude", attitude_zero, RadToGon(1.0), "gon");
  print("DSO zero calibration, position", position_zero, 1.0, "m");
  print(
      "DSO true calibration, attitude", attitude_true, RadToMgon(1.0), "mgon");
  print("DSO true calibration, position", position_true, 1.0, "m");
  // Means: within 4 standard errors; scatter: within 4 standard errors of a
  // standard deviation estimate (sigma / sqrt(2n)); n = 181.
  const double mean_bound = 4.0 / std::sqrt(n);
  const double std_bound = 4.0 / std::sqrt(2.0 * n);
  for (int k = 0; k < 3; ++k) {
    // Zero calibration: the attitude is off by exactly the boresight, the
    // position by exactly the GNSS shift (the lever arm is in the body frame,
    // so the wrong mounting does not move the projection centre).
    EXPECT_NEAR(
        attitude_zero.Mean()[k], boresight[k], mean_bound * imu_sigma[k]);
    EXPECT_NEAR(attitude_zero.Std()[k], imu_sigma[k], std_bound * imu_sigma[k]);
    EXPECT_NEAR(position_zero.Mean()[k], shift[k], mean_bound * gnss_sigma[k]);
    EXPECT_NEAR(
        position_zero.Std()[k], gnss_sigma[k], std_bound * gnss_sigma[k]);
    // True calibration: pure noise.
    EXPECT_NEAR(attitude_true.Mean()[k], 0.0, mean_bound * imu_sigma[k]);
    EXPECT_NEAR(attitude_true.Std()[k], imu_sigma[k], std_bound * imu_sigma[k]);
    EXPECT_NEAR(position_true.Mean()[k], 0.0, mean_bound * gnss_sigma[k]);
    EXPECT_NEAR(
        position_true.Std()[k], gnss_sigma[k], std_bound * gnss_sigma[k]);
  }
}

// Every override reaches the files: noise-free, with a time offset, strip
// drifts and attitude shifts, a lever-arm error and lens distortion, the
// project read back plus truth/calibration.yaml reproduce the true EO and the
// true image coordinates.
TEST(WriteSimulatedProject, OverridesRoundTripThroughTheFiles) {
  SimulationPreset preset = FredrikstadPreset();
  SimulationOptions& options = preset.options;
  options.noise.image_sigma_mm = 0.0;
  options.noise.gnss_sigma_m.setZero();
  options.noise.imu_sigma_rad.setZero();
  options.ground_points.survey_sigma_m = 0.0;
  options.tie_points.enabled = false;
  options.truth.time_offset_s = 0.02;
  options.truth.strip_gnss_drift_m_per_s = Eigen::Vector3d(0.001, 0.0, -0.002);
  options.truth.strip_gnss_shift_sigma_m = 0.05;
  options.truth.strip_attitude_shift_sigma_rad = MgonToRad(10.0);
  options.truth.lever_arm_correction_m = Eigen::Vector3d(0.03, -0.02, 0.05);
  options.truth.k1 = -2e-4;
  options.truth.p2 = 1e-5;
  const SimulatedBlock block = SimulateBlock(options);
  TempDir dir;
  WriteSimulatedProject(block, preset.projects[1], dir / "cal10000");
  const Project project = LoadProject(dir / "cal10000/project.yaml");
  const SystemCalibration truth =
      ReadCalibrationYaml(dir / "cal10000/truth/calibration.yaml", project);
  // 7 passes of cal10000 (strip ids 9..15) carry strip systematics.
  EXPECT_EQ(truth.strips.size(), 7u);
  std::map<std::string, const SimulatedExposure*> truth_of;
  for (const SimulatedExposure& e : block.exposures)
    truth_of[e.image.name] = &e;
  const auto velocities = EstimateVelocities(project);
  for (const Image& image : project.images) {
    const SimulatedExposure& e = *truth_of.at(image.name);
    const ExteriorOrientation eo = DirectGeoreference(
        project, truth, image, velocities.at(image.image_id));
    EXPECT_LT(RotationAngleBetween(eo.mapping_from_camera,
                                   e.true_eo.mapping_from_camera),
              1e-6);
    // Finite-difference velocities of the jittered trajectory are off by
    // ~0.1 m/s, times dt = 0.02 s.
    EXPECT_LT((eo.center_in_mapping - e.true_eo.center_in_mapping).norm(),
              0.01);
  }
  Camera camera = project.cameras.at(1);
  camera.SetParams(camera.Params() + truth.InteriorCorrection(1));
  ASSERT_FALSE(project.measurements.empty());
  for (const ImageMeasurement& m : project.measurements) {
    const SimulatedExposure& e =
        *truth_of.at(project.images[m.image_id - 1].name);
    const GroundPoint* point = nullptr;
    for (const GroundPoint& g : project.ground_points) {
      if (g.point_id == m.point_id) point = &g;
    }
    ASSERT_NE(point, nullptr);
    Eigen::Vector2d xy;
    ASSERT_TRUE(camera.Project(
        e.true_eo.CameraFromMapping(point->position_in_mapping), &xy));
    // File rounding: 1e-4 px of the measurement, 0.1 mm of the point.
    EXPECT_LT((xy - m.xy_mm).norm(), 1e-4);
  }
}

TEST(SimulatedProjectSpec, Check) {
  SimulatedProjectSpec spec{"cal5000", "", {0}, CheckPointRule::NONE};
  EXPECT_TRUE(spec.Check(3));
  spec.flight_indices = {3};
  EXPECT_FALSE(spec.Check(3));
  spec.flight_indices = {0, 0};
  EXPECT_FALSE(spec.Check(3));
  spec.flight_indices = {};
  EXPECT_FALSE(spec.Check(3));
  spec.flight_indices = {0};
  spec.name = "a/b";
  EXPECT_FALSE(spec.Check(3));
}

}  // namespace
}  // namespace aat

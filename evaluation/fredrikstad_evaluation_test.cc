// SPDX-License-Identifier: BSD-3-Clause
// Acceptance tests of the sensor-orientation evaluation (issue 5, "Must
// show") on the simulator's `fredrikstad` preset with its fixed seed: the
// calibrations come from adjusting the calibration flights, the evaluation
// runs on the test block; the truth is the simulator's.
#include "adjustment/bundle_adjuster.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/project_io.h"
#include "simulation/presets.h"
#include "simulation/simulation_writer.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace aat {
namespace {

struct Fixture {
  std::unique_ptr<testing::TempDir> dir;
  std::map<std::string, Project> projects;
};

const Fixture& Fredrikstad() {
  static const Fixture* fixture = [] {
    auto* f = new Fixture;
    const SimulationPreset preset = FredrikstadPreset();
    const SimulatedBlock block = SimulateBlock(preset.options);
    f->dir = std::make_unique<testing::TempDir>();
    for (const SimulatedProjectSpec& spec : preset.projects) {
      if (spec.name == "cal10000") continue;
      const std::string folder = *f->dir / spec.name;
      WriteSimulatedProject(block, spec, folder);
      f->projects[spec.name] = LoadProject(folder + "/project.yaml");
    }
    return f;
  }();
  return *fixture;
}

// The system calibration of a calibration flight with a named set, all
// ground points as control, and the sigmas of its parameters.
struct Calibration {
  SystemCalibration calibration;
  std::map<std::string, double> sigma_of;
  // The covariance of the estimated parameters (sigma and correlations).
  std::vector<std::string> names;
  Eigen::VectorXd sigma;
  Eigen::MatrixXd correlation;
};

Calibration Calibrate(const std::string& project_name, const std::string& set) {
  const Project& project = Fredrikstad().projects.at(project_name);
  auto config = BundleAdjustmentConfig::FromCalibrationSet(set);
  EXPECT_TRUE(config.has_value());
  BundleAdjuster adjuster(BundleAdjustmentOptions(), *config);
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      adjuster.Solve(project, project.tie_measurements, &result);
  EXPECT_TRUE(summary.success) << summary.message;
  Calibration out;
  out.calibration = result.calibration;
  for (const CalibrationParameterEstimate& c : summary.calibration) {
    out.sigma_of[c.name] = c.sigma;
  }
  out.names = summary.calibration_correlation_names;
  out.sigma.resize(static_cast<int>(out.names.size()));
  for (size_t i = 0; i < out.names.size(); ++i)
    out.sigma[i] = out.sigma_of.at(out.names[i]);
  out.correlation = summary.calibration_correlation;
  return out;
}

// The test block under a calibration.
Project TestBlock(const SystemCalibration& calibration) {
  Project project = Fredrikstad().projects.at("test5000");
  project.calibration = calibration;
  return project;
}

TEST(FredrikstadEvaluation, DsoIsBetterWithNineThanSixParameters) {
  // The truth carries interior-orientation errors (dx0 = -7.1 um,
  // dy0 = 65.6 um, dc = -6.8 um, seed table 5); calibrated on the 1:5000
  // flight, set 6 absorbs them into the boresight and GNSS shift only as far
  // as that flight's geometry allows, set 9 models them (seed table 6).
  const EvaluationOptions options;
  const Calibration six = Calibrate("cal5000", "6");
  const Calibration nine = Calibrate("cal5000", "9");
  const Project block_six = TestBlock(six.calibration);
  const Project block_nine = TestBlock(nine.calibration);
  const CheckPointAccuracy dso6 = EvaluateCheckPoints(
      block_six,
      DirectSensorOrientation(block_six, block_six.calibration),
      options);
  const CheckPointAccuracy dso9 = EvaluateCheckPoints(
      block_nine,
      DirectSensorOrientation(block_nine, block_nine.calibration),
      options);
  std::cout << "DSO at " << dso6.num_points << " ICPs, RMS X Y Z [m]: set 6 "
            << dso6.rms_m.transpose() << "; set 9 " << dso9.rms_m.transpose()
            << "\n";
  EXPECT_EQ(dso6.num_points, 49);  // the test block's 49 ICPs
  EXPECT_EQ(dso9.num_points, 49);
  const double planimetric6 = dso6.rms_m.head<2>().norm();
  const double planimetric9 = dso9.rms_m.head<2>().norm();
  EXPECT_LT(planimetric9, 0.75 * planimetric6);
  EXPECT_LT(dso9.rms_m.norm(), dso6.rms_m.norm());
}

// A calibration of the single-height 1:5000 flight (set 9: dc and the GNSS
// Z shift correlated with rho ~ -1) held in the test block's ISO without
// GCPs: with its full covariance the predicted ICP accuracy matches the
// scatter; with sigma alone the height prediction is far too pessimistic
// (the correlated errors largely cancel in the ISO, independent ones do not).
TEST(FredrikstadEvaluation, HeldCalibrationEntersWithItsCovariance) {
  const Calibration nine = Calibrate("cal5000", "9");
  const Project block = TestBlock(nine.calibration);
  const EvaluationOptions options;
  auto iso = [&](const BundleAdjustmentConfig& held) {
    BundleAdjustmentConfig config = held;
    config.control_points = std::set<std::string>();
    BundleAdjustmentResult result;
    const BundleAdjustmentSummary summary =
        BundleAdjuster(BundleAdjustmentOptions(), config)
            .Solve(block, block.tie_measurements, &result);
    EXPECT_TRUE(summary.success) << summary.message;
    return EvaluateAdjustedCheckPoints(block, result, options);
  };
  BundleAdjustmentConfig with_covariance;
  HoldCalibrationWithCovariance(
      nine.names, nine.sigma, nine.correlation, &with_covariance);
  ASSERT_TRUE(with_covariance.calibration_prior.has_value());
  BundleAdjustmentConfig sigma_only;
  TieCalibrationToPrior(nine.sigma_of, &sigma_only);
  const CheckPointAccuracy full = iso(with_covariance);
  const CheckPointAccuracy independent = iso(sigma_only);
  ASSERT_EQ(full.num_points, 49);
  for (int axis = 0; axis < 3; ++axis) {
    const double ratio = full.rms_m[axis] / full.predicted_rms_m[axis];
    std::cout << "axis " << axis << ": empirical / predicted " << ratio
              << " (sigma only: "
              << independent.rms_m[axis] / independent.predicted_rms_m[axis]
              << ")\n";
    EXPECT_GE(ratio, 0.7) << axis;
    EXPECT_LE(ratio, 1.4) << axis;
  }
  // Held with sigma alone the height is predicted much worse than it is.
  EXPECT_GT(independent.predicted_rms_m.z(), 1.2 * full.predicted_rms_m.z());
}

class FredrikstadIso : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Calibration from both calibration flights with set 9, then the test
    // block: DSO with it, and ISO with it held.
    const Calibration nine = Calibrate("cal_both", "9");
    project_ = new Project(TestBlock(nine.calibration));
    const EvaluationOptions options;
    const OrientedBlock dso =
        DirectSensorOrientation(*project_, project_->calibration);
    dso_icp_ =
        new CheckPointAccuracy(EvaluateCheckPoints(*project_, dso, options));
    dso_models_ = new StereoModelsReport(EvaluateStereoModels(
        *project_, dso, project_->tie_measurements, options));

    // The seed's ISO (table 8): no GCPs; the calibration held with its
    // covariance (sigma and correlations); the check points never enter,
    // they are intersected with the adjusted orientation as for DSO.
    BundleAdjustmentConfig config;  // set "0": nothing free, then held
    HoldCalibrationWithCovariance(
        nine.names, nine.sigma, nine.correlation, &config);
    config.control_points = std::set<std::string>();
    BundleAdjuster adjuster(BundleAdjustmentOptions(), config);
    BundleAdjustmentResult result;
    iso_ = new BundleAdjustmentSummary(
        adjuster.Solve(*project_, project_->tie_measurements, &result));
    iso_icp_ = new CheckPointAccuracy(
        EvaluateAdjustedCheckPoints(*project_, result, options));
    iso_models_ = new StereoModelsReport(EvaluateStereoModels(
        *project_, BlockOf(result), project_->tie_measurements, options));
    std::cout << "DSO ICP RMS " << dso_icp_->rms_m.transpose()
              << " m; models sigma0,rel " << dso_models_->sigma0_rel_um
              << " um, share > 10 um " << dso_models_->share_above[0]
              << ", > 20 um " << dso_models_->share_above[1] << "\n"
              << "ISO sigma0 " << iso_->sigma0_um << " um; ICP RMS "
              << iso_icp_->rms_m.transpose() << " m, predicted "
              << iso_icp_->predicted_rms_m.transpose() << " m; models "
              << "sigma0,rel " << iso_models_->sigma0_rel_um << " um\n";
  }

  static Project* project_;
  static CheckPointAccuracy* dso_icp_;
  static StereoModelsReport* dso_models_;
  static BundleAdjustmentSummary* iso_;
  static CheckPointAccuracy* iso_icp_;
  static StereoModelsReport* iso_models_;
};

Project* FredrikstadIso::project_ = nullptr;
CheckPointAccuracy* FredrikstadIso::dso_icp_ = nullptr;
StereoModelsReport* FredrikstadIso::dso_models_ = nullptr;
BundleAdjustmentSummary* FredrikstadIso::iso_ = nullptr;
CheckPointAccuracy* FredrikstadIso::iso_icp_ = nullptr;
StereoModelsReport* FredrikstadIso::iso_models_ = nullptr;

TEST_F(FredrikstadIso, DsoStereoModelsShowYParallaxes) {
  // 9 strips of 17 and 2 of 14 images: 9 * 16 + 2 * 13 = 170 models.
  EXPECT_EQ(dso_models_->models.size(), 170u);
  EXPECT_EQ(dso_models_->num_models_with_parallax, 170);
  // A real share of the DSO models has an RMS y-parallax above 10 um.
  EXPECT_GT(dso_models_->share_above[0], 0.2);
  // The models' ICPs (two rays each) are worse than multi-ray DSO.
  EXPECT_GT(dso_models_->check_points.rms_m.norm(), dso_icp_->rms_m.norm());
}

TEST_F(FredrikstadIso, IsoRestoresSigma0AndIsNotWorseThanDso) {
  ASSERT_TRUE(iso_->success) << iso_->message;
  // The simulated image noise is 6 um.
  EXPECT_NEAR(iso_->sigma0_um, 6.0, 0.3);
  EXPECT_EQ(iso_icp_->num_points, 49);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LE(iso_icp_->rms_m[axis], dso_icp_->rms_m[axis]) << axis;
  }
  // After ISO the models have (nearly) no y-parallax left beyond the noise.
  EXPECT_LT(iso_models_->sigma0_rel_um, 0.5 * dso_models_->sigma0_rel_um);
  EXPECT_LT(iso_models_->share_above[1], 0.05);
}

TEST_F(FredrikstadIso, EmpiricalOverPredictedRmsAtIcps) {
  ASSERT_GT(iso_icp_->num_points, 0);
  for (int axis = 0; axis < 3; ++axis) {
    ASSERT_GT(iso_icp_->predicted_rms_m[axis], 0.0);
    const double ratio =
        iso_icp_->rms_m[axis] / iso_icp_->predicted_rms_m[axis];
    std::cout << "axis " << axis << ": empirical / predicted = " << ratio
              << "\n";
    EXPECT_GE(ratio, 0.8) << axis;
    EXPECT_LE(ratio, 1.25) << axis;
  }
}

}  // namespace
}  // namespace aat

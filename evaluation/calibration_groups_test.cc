// SPDX-License-Identifier: BSD-3-Clause
// Every calibration group the model has, exercised against the simulator's
// truth (issue 12, item 5): per-strip GNSS shift and drift, per-strip
// attitude shift and drift, the GNSS/camera time offset and a lever-arm
// error are simulated on the Fredrikstad calibration flights (cal_both) and
// estimated by the adjustment; every estimated parameter must lie within
// 3 sigma of its truth (sigma from the adjustment's covariance), and no
// degeneracy may be reported for a configuration that determines them.
// The sigma themselves are checked over many seeds by
// bench/precision_monte_carlo.cc (variant drift).
#include "adjustment/bundle_adjuster.h"
#include "core/units.h"
#include "evaluation/precision_against_truth.h"
#include "io/project_io.h"
#include "simulation/block_simulator.h"
#include "simulation/presets.h"
#include "simulation/simulation_writer.h"
#include "simulation/truth.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>

namespace aat {
namespace {

struct Case {
  std::string name;
  TrueCalibrationOptions truth;
  BundleAdjustmentConfig config;
  // Parameter name prefixes that must be estimated (at least one each).
  std::vector<std::string> groups;
};

// Simulates cal_both under `truth`, adjusts it with `config` and checks every
// estimated parameter of the listed groups against the truth.
void Check(const Case& c, uint64_t seed) {
  SimulationPreset preset = FredrikstadPreset();
  preset.options.seed = seed;
  preset.options.truth = c.truth;
  const SimulatedBlock block = SimulateBlock(preset.options);
  testing::TempDir dir;
  const SimulatedProjectSpec* spec = nullptr;
  for (const SimulatedProjectSpec& s : preset.projects) {
    if (s.name == "cal_both") spec = &s;
  }
  ASSERT_NE(spec, nullptr);
  const std::string folder = dir / "cal_both";
  WriteSimulatedProject(block, *spec, folder);
  const Project project = LoadProject(folder + "/project.yaml");
  const SystemCalibration truth =
      ReadCalibrationYaml(folder + "/truth/calibration.yaml", project);
  const std::vector<ImageMeasurement> ties =
      SimulatedTieMeasurements(block, project);
  BundleAdjustmentOptions options;
  options.num_threads = 2;
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      BundleAdjuster(options, c.config).Solve(project, ties, &result);
  ASSERT_TRUE(summary.success) << c.name << ": " << summary.BriefReport();
  EXPECT_TRUE(summary.degeneracies.empty())
      << c.name << ": "
      << (summary.degeneracies.empty() ? "" : summary.degeneracies.front())
      << " (" << summary.degeneracies.size() << ")";
  std::map<std::string, int> estimated;
  int worst_count = 0;
  double worst = 0.0;
  for (const CalibrationParameterEstimate& p : summary.calibration) {
    if (!(p.sigma > 0)) continue;
    double value = 0.0;
    if (!TrueCalibrationValue(truth, p.name, &value)) continue;
    NormalisedErrors one;
    // Reuse the normalisation (strip t0, wrapped angles) of the library.
    BundleAdjustmentSummary single;
    single.calibration = {p};
    one = NormalisedErrorsAgainstTruth(result, single, {}, truth);
    ASSERT_EQ(one.calibration.count(p.name), 1u) << p.name;
    const double z = one.calibration.at(p.name).front();
    for (const std::string& g : c.groups) {
      if (p.name.find(g) != std::string::npos) ++estimated[g];
    }
    EXPECT_LE(std::abs(z), 3.0) << c.name << ": " << p.name << " = " << p.value
                                << ", truth " << value << ", sigma " << p.sigma;
    ++worst_count;
    worst = std::max(worst, std::abs(z));
  }
  for (const std::string& g : c.groups) {
    EXPECT_GT(estimated[g], 0) << c.name << ": no parameter of " << g;
  }
  std::cout << c.name << ": " << worst_count << " parameters, largest |z| "
            << worst << "\n";
  if (c.config.time_offset.IsEstimated()) {
    const std::string report = summary.BriefReport();
    const size_t at = report.find("correlation time_offset vs dy0");
    ASSERT_NE(at, std::string::npos) << report;
    std::cout << report.substr(at, report.find('\n', at) - at) << "\n";
  }
}

BundleAdjustmentConfig SetNine() {
  return *BundleAdjustmentConfig::FromCalibrationSet("9");
}

TEST(CalibrationGroups, StripDriftsAndTimeOffset) {
  Case c;
  c.name = "strip GNSS and attitude drift, time offset";
  c.truth.strip_gnss_drift_sigma_m_per_s = 0.002;
  c.truth.strip_attitude_drift_sigma_rad_per_s = MgonToRad(0.1);
  c.truth.time_offset_s = 0.003;
  c.config = SetNine();
  c.config.strip_gnss_drift.mode = ParameterMode::FREE;
  c.config.strip_attitude_drift.mode = ParameterMode::FREE;
  c.config.time_offset.mode = ParameterMode::FREE;
  c.groups = {"gnss_drift", "attitude_drift", "time_offset"};
  Check(c, 3);
}

// Per-strip shifts are not separable from the block-wide GNSS shift and
// boresight, and within a strip (one flying height, one direction) not from
// dc and the principal point either (the adjustment reports |rho| ~ 0.99);
// with those held (at their true value, zero) the strip shifts are
// determined.
TEST(CalibrationGroups, StripShifts) {
  Case c;
  c.name = "strip GNSS and attitude shift";
  c.truth.boresight_rpy_rad.setZero();
  c.truth.gnss_shift_m.setZero();
  c.truth.dc_mm = c.truth.dx0_mm = c.truth.dy0_mm = 0.0;
  c.truth.strip_gnss_shift_sigma_m = 0.1;
  c.truth.strip_attitude_shift_sigma_rad = MgonToRad(5.0);
  c.config = *BundleAdjustmentConfig::FromCalibrationSet("0");
  c.config.strip_gnss_shift.mode = ParameterMode::FREE;
  c.config.strip_attitude_shift.mode = ParameterMode::FREE;
  c.groups = {"gnss_shift", "attitude_shift"};
  Check(c, 4);
}

// A lever-arm error: the vertical component is not separable from a GNSS Z
// shift in level flight, so the shift is held (true value zero).
TEST(CalibrationGroups, LeverArmError) {
  Case c;
  c.name = "lever arm";
  c.truth.gnss_shift_m.setZero();
  c.truth.lever_arm_correction_m = Eigen::Vector3d(0.15, -0.10, 0.20);
  c.config = SetNine();
  c.config.gnss_shift.mode = ParameterMode::FIXED;
  c.config.lever_arm.mode = ParameterMode::FREE;
  c.groups = {"lever_arm"};
  Check(c, 5);
}

}  // namespace
}  // namespace aat

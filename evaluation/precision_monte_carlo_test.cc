// SPDX-License-Identifier: BSD-3-Clause
// Statistical test of the stated precision (issue 12): over several seeds of
// a synthetic block with known truth (adjustment/synthetic_block_for_tests.h,
// independent of the simulator), the normalised errors z = (estimate -
// truth) / sigma of the EO positions, the EO angles and the calibration
// parameters must scatter like N(0, 1): RMS(z) within bounds on both sides,
// for positions and angles separately. Stated sigma half (or twice) the
// true scatter give RMS near 2 (or 0.5) and fail; the bounds leave room for
// the sampling error of a few seeds. bench/precision_monte_carlo.cc runs the
// same check on 30+ seeds of the Fredrikstad block.
#include "adjustment/bundle_adjuster.h"
#include "adjustment/synthetic_block_for_tests.h"
#include "evaluation/precision_against_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <set>
#include <string>
#include <vector>

namespace aat {
namespace {

using testing::MakeSyntheticBlock;
using testing::SyntheticBlock;
using testing::SyntheticBlockOptions;

// Two flying heights with cross strips: every parameter of set 9 is
// determined.
SyntheticBlockOptions BlockOptions(unsigned seed) {
  SyntheticBlockOptions options = testing::TwoHeightOptions(600);
  options.seed = seed;
  return options;
}

class PrecisionMonteCarlo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pooled_ = new NormalisedErrors;
    for (unsigned seed = 101; seed < 101 + kNumSeeds; ++seed) {
      const SyntheticBlock block = MakeSyntheticBlock(BlockOptions(seed));
      BundleAdjustmentOptions options;
      options.num_threads = 2;
      const BundleAdjuster adjuster(
          options, *BundleAdjustmentConfig::FromCalibrationSet("9"));
      BundleAdjustmentResult result;
      const BundleAdjustmentSummary summary =
          adjuster.Solve(block.project, block.tie_measurements, &result);
      ASSERT_TRUE(summary.success) << summary.BriefReport();
      ASSERT_TRUE(summary.covariance_computed);
      pooled_->Append(NormalisedErrorsAgainstTruth(
          result, summary, block.truth_eo, block.truth_calibration));
    }
    // ISO without control points, the calibration held at its (true)
    // a-priori value: the check points' accuracy rests on the GNSS/IMU and
    // tie points, so the parameter part of their prediction dominates.
    for (unsigned seed = 201; seed < 201 + kNumSeeds; ++seed) {
      SyntheticBlockOptions block_options = BlockOptions(seed);
      block_options.boresight_rpy_rad.setZero();
      block_options.gnss_shift_m.setZero();
      block_options.dc_mm = block_options.dx0_mm = block_options.dy0_mm = 0.0;
      block_options.num_icps = 8;
      const SyntheticBlock block = MakeSyntheticBlock(block_options);
      BundleAdjustmentOptions options;
      options.num_threads = 2;
      BundleAdjustmentConfig config =
          *BundleAdjustmentConfig::FromCalibrationSet("0");
      config.control_points = std::set<std::string>();
      BundleAdjustmentResult result;
      const BundleAdjustmentSummary summary =
          BundleAdjuster(options, config)
              .Solve(block.project, block.tie_measurements, &result);
      ASSERT_TRUE(summary.success) << summary.BriefReport();
      ASSERT_FALSE(result.check_points.empty());
      for (const CheckPointPrediction& check : result.check_points) {
        ASSERT_TRUE(check.covariance.has_value()) << check.name;
        const Eigen::Vector3d error = check.position_in_mapping -
                                      block.truth_ground_points.at(check.name);
        for (int i = 0; i < 3; ++i) {
          check_z_[i].push_back(error[i] /
                                std::sqrt((*check.covariance)(i, i)));
        }
      }
    }
  }
  static void TearDownTestSuite() { delete pooled_; }

  static void ExpectRmsWithin(const std::string& what,
                              const std::vector<double>& z,
                              double low,
                              double high) {
    const NormalisedErrorStatistics s = StatisticsOf(z);
    std::cout << what << ": n " << s.count << ", mean " << s.mean << ", RMS "
              << s.rms << ", |z|<=2 " << s.share_within_2 << "\n";
    ASSERT_GT(s.count, 0) << what;
    EXPECT_GE(s.rms, low) << what << ": stated sigma too large";
    EXPECT_LE(s.rms, high) << what << ": stated sigma too small";
  }

  static std::vector<double> Calibration(
      std::initializer_list<const char*> names) {
    std::vector<double> z;
    for (const char* name : names) {
      const auto it = pooled_->calibration.find(name);
      EXPECT_NE(it, pooled_->calibration.end()) << name;
      if (it != pooled_->calibration.end())
        z.insert(z.end(), it->second.begin(), it->second.end());
    }
    return z;
  }

  static constexpr unsigned kNumSeeds = 16;
  static NormalisedErrors* pooled_;
  static std::vector<double> check_z_[3];
};

NormalisedErrors* PrecisionMonteCarlo::pooled_ = nullptr;
std::vector<double> PrecisionMonteCarlo::check_z_[3];

// EO: 16 seeds x 34 images per axis. The errors of one seed's images are
// correlated (common calibration errors), so the bounds are wider than for
// independent samples.
TEST_F(PrecisionMonteCarlo, EoPositionSigmaMatchTheScatter) {
  const char* const axes[3] = {"X0", "Y0", "Z0"};
  for (int i = 0; i < 3; ++i) {
    ExpectRmsWithin(
        std::string("EO ") + axes[i], pooled_->position[i], 0.75, 1.3);
  }
}

TEST_F(PrecisionMonteCarlo, EoAngleSigmaMatchTheScatter) {
  const char* const axes[3] = {"omega", "phi", "kappa"};
  for (int i = 0; i < 3; ++i) {
    ExpectRmsWithin(std::string("EO ") + axes[i], pooled_->angle[i], 0.75, 1.3);
  }
}

// Calibration: 16 seeds per parameter, pooled per group (48 values).
TEST_F(PrecisionMonteCarlo, BoresightSigmaMatchTheScatter) {
  ExpectRmsWithin(
      "boresight",
      Calibration({"boresight_roll", "boresight_pitch", "boresight_yaw"}),
      0.6,
      1.5);
}

TEST_F(PrecisionMonteCarlo, GnssShiftSigmaMatchTheScatter) {
  ExpectRmsWithin("GNSS shift",
                  Calibration({"gnss_shift_x", "gnss_shift_y", "gnss_shift_z"}),
                  0.6,
                  1.5);
}

TEST_F(PrecisionMonteCarlo, InteriorSigmaMatchTheScatter) {
  ExpectRmsWithin("dc, dx0, dy0", Calibration({"dc", "dx0", "dy0"}), 0.6, 1.5);
}

// Check points (8 per seed, never observations; ISO without control): the predicted covariance of
// their forward intersection with the adjusted parameters held includes the
// covariance of those parameters, so (intersection - truth) / predicted
// sigma scatters like N(0, 1) per axis.
TEST_F(PrecisionMonteCarlo, CheckPointPredictionMatchesTheScatter) {
  const char* const axes[3] = {"X", "Y", "Z"};
  for (int i = 0; i < 3; ++i) {
    ExpectRmsWithin(
        std::string("check points ") + axes[i], check_z_[i], 0.65, 1.45);
  }
}

}  // namespace
}  // namespace aat

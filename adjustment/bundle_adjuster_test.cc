// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/bundle_adjuster.h"

#include "adjustment/synthetic_block_for_tests.h"
#include "core/rotation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <string>

namespace aat {
namespace {

using testing::MakeSyntheticBlock;
using testing::SyntheticBlock;
using testing::SyntheticBlockOptions;
using testing::SyntheticFlight;

using testing::TwoHeightOptions;

const CalibrationParameterEstimate& Find(const BundleAdjustmentSummary& summary,
                                         const std::string& name) {
  for (const CalibrationParameterEstimate& c : summary.calibration) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no calibration parameter " << name;
  static CalibrationParameterEstimate none;
  return none;
}

// Truth of the named calibration parameters of a synthetic block.
std::map<std::string, double> TruthValues(const SyntheticBlockOptions& o) {
  return {{"boresight_roll", o.boresight_rpy_rad.x()},
          {"boresight_pitch", o.boresight_rpy_rad.y()},
          {"boresight_yaw", o.boresight_rpy_rad.z()},
          {"gnss_shift_x", o.gnss_shift_m.x()},
          {"gnss_shift_y", o.gnss_shift_m.y()},
          {"gnss_shift_z", o.gnss_shift_m.z()},
          {"dc", o.dc_mm},
          {"dx0", o.dx0_mm},
          {"dy0", o.dy0_mm}};
}

bool HasDegeneracy(const BundleAdjustmentSummary& summary,
                   const std::string& a,
                   const std::string& b) {
  for (const std::string& d : summary.degeneracies) {
    if (d.find(a) != std::string::npos && d.find(b) != std::string::npos) {
      return true;
    }
  }
  return false;
}

// A block whose truth has no interior-orientation error (what set 6 models).
SyntheticBlockOptions SetSixOptions(int num_tie_points) {
  SyntheticBlockOptions options;
  options.num_tie_points = num_tie_points;
  options.dc_mm = options.dx0_mm = options.dy0_mm = 0.0;
  return options;
}

BundleAdjustmentOptions TestOptions() {
  BundleAdjustmentOptions options;
  options.num_threads = 2;
  return options;
}

TEST(BundleAdjuster, NominalSetNineTwoFlyingHeights) {
  const SyntheticBlockOptions block_options = TwoHeightOptions();
  const SyntheticBlock block = MakeSyntheticBlock(block_options);
  const BundleAdjuster adjuster(
      TestOptions(), *BundleAdjustmentConfig::FromCalibrationSet("9"));
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      adjuster.Solve(block.project, block.tie_measurements, &result);
  std::cout << summary.BriefReport();
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  EXPECT_TRUE(summary.covariance_computed);
  // sigma0 a posteriori ~ 1 (6 um) for correctly simulated noise.
  EXPECT_NEAR(summary.sigma0, 1.0, 0.1);
  EXPECT_NEAR(summary.sigma0_um, 6.0, 0.6);
  for (const auto& [name, truth] : TruthValues(block_options)) {
    const CalibrationParameterEstimate& c = Find(summary, name);
    ASSERT_GT(c.sigma, 0.0) << name;
    EXPECT_LT(std::abs(c.value - truth), 3.0 * c.sigma)
        << name << ": " << c.value << " vs truth " << truth << " sigma "
        << c.sigma;
  }
  // The seed's table 5 reports boresight sigma of 0.5-1.2 mgon.
  EXPECT_LT(RadToMgon(Find(summary, "boresight_roll").sigma), 2.0);
  // No clean observation is rejected by more than the expected rate.
  int flagged = 0;
  for (const RejectedObservation& r : summary.rejected) {
    if (r.group != ObservationGroup::TIE_IMAGE) ++flagged;
  }
  EXPECT_LE(flagged, 3);
  // The correlation matrix is square over the estimated parameters.
  EXPECT_EQ(summary.calibration_correlation.rows(), 9);
  EXPECT_EQ(summary.calibration_correlation_names.size(), 9u);
  ASSERT_EQ(result.images.size(), block.project.images.size());
  // sigma against the truth, positions and angles separately and over many
  // seeds: evaluation/precision_monte_carlo_test.cc.
}

// Check points never enter: the adjustment of a project with their image
// measurements equals the one without them, while letting them in as tie
// points (the explicit opt-in) changes it, so the comparison can fail.
TEST(BundleAdjuster, CheckPointsNeverEnterTheAdjustment) {
  const SyntheticBlock block = MakeSyntheticBlock(TwoHeightOptions());
  Project without = block.project;
  std::set<PointId> check_ids;
  for (const GroundPoint& p : without.ground_points) {
    if (p.role == GroundPointRole::CHECK) check_ids.insert(p.point_id);
  }
  ASSERT_FALSE(check_ids.empty());
  std::vector<ImageMeasurement> kept;
  for (const ImageMeasurement& m : without.measurements) {
    if (!check_ids.count(m.point_id)) kept.push_back(m);
  }
  ASSERT_LT(kept.size(), without.measurements.size());
  without.measurements = kept;
  BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("9");
  auto adjust = [&](const Project& project, const BundleAdjustmentConfig& c) {
    BundleAdjustmentResult result;
    const BundleAdjustmentSummary summary =
        BundleAdjuster(TestOptions(), c)
            .Solve(project, block.tie_measurements, &result);
    EXPECT_TRUE(summary.success) << summary.BriefReport();
    return result;
  };
  auto max_difference = [](const BundleAdjustmentResult& a,
                           const BundleAdjustmentResult& b) {
    EXPECT_EQ(a.images.size(), b.images.size());
    double d = 0.0;
    for (size_t i = 0; i < a.images.size() && i < b.images.size(); ++i) {
      d = std::max(
          d,
          (a.images[i].eo.center_in_mapping - b.images[i].eo.center_in_mapping)
              .cwiseAbs()
              .maxCoeff());
    }
    return d;
  };
  const BundleAdjustmentResult with_checks = adjust(block.project, config);
  const BundleAdjustmentResult no_checks = adjust(without, config);
  EXPECT_LT(max_difference(with_checks, no_checks), 1e-9);
  // Predicted from their rays although they never entered.
  EXPECT_EQ(with_checks.check_points.size(), check_ids.size());
  EXPECT_TRUE(no_checks.check_points.empty());
  config.non_control_points_as_tie_points = true;
  const BundleAdjustmentResult as_ties = adjust(block.project, config);
  EXPECT_GT(max_difference(as_ties, no_checks), 1e-6);
}

TEST(BundleAdjuster, SingleFlyingHeightReportsDcVersusGnssShiftZ) {
  SyntheticBlockOptions block_options;
  block_options.flights[0].num_strips = 3;
  block_options.flights[0].images_per_strip = 7;
  block_options.terrain_relief_m = 10.0;
  const SyntheticBlock block = MakeSyntheticBlock(block_options);
  BundleAdjustmentOptions options = TestOptions();
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("9");
  const BundleAdjustmentSummary summary =
      BundleAdjuster(options, config)
          .Solve(block.project, block.tie_measurements, nullptr);
  std::cout << summary.BriefReport();
  EXPECT_TRUE(summary.success) << summary.BriefReport();
  EXPECT_TRUE(HasDegeneracy(summary, "dc", "gnss_shift_z"))
      << summary.BriefReport();
  // --strict makes it a failure, reported (not thrown).
  options.strict = true;
  const BundleAdjustmentSummary strict =
      BundleAdjuster(options, config)
          .Solve(block.project, block.tie_measurements, nullptr);
  EXPECT_FALSE(strict.success);
  EXPECT_NE(strict.message.find("degenerate"), std::string::npos);
}

TEST(BundleAdjuster, NoDatumDetectedBeforeSolving) {
  SyntheticBlockOptions block_options;
  block_options.num_tie_points = 200;
  const SyntheticBlock block = MakeSyntheticBlock(block_options);
  BundleAdjustmentConfig config;
  config.use_gnss = false;
  config.control_points = std::set<std::string>();
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(), config)
          .Solve(block.project, block.tie_measurements, nullptr);
  EXPECT_FALSE(summary.success);
  EXPECT_NE(summary.message.find("no datum"), std::string::npos);
  EXPECT_EQ(summary.num_passes, 0);
}

TEST(BundleAdjuster, InitialOrientationOfAnImageWithoutGnssImu) {
  // Image 3 loses its GNSS/IMU observation; the caller's initial orientation
  // (the truth moved by 1 m and turned by 5 mrad) must be used instead of
  // direct georeferencing, and the tie points and GCPs orient it.
  SyntheticBlockOptions block_options;
  block_options.num_tie_points = 300;
  SyntheticBlock block = MakeSyntheticBlock(block_options);
  const ImageId id = 3;
  block.project.images[id - 1].gnss_imu.has_position = false;
  block.project.images[id - 1].gnss_imu.has_attitude = false;
  ExteriorOrientation initial = block.truth_eo.at(id);
  initial.center_in_mapping += Eigen::Vector3d(1.0, -0.5, 0.5);
  initial.mapping_from_camera =
      initial.mapping_from_camera * RotationFromOpk(0.005, -0.003, 0.004);
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(), BundleAdjustmentConfig())
          .Solve(
              block.project, block.tie_measurements, &result, {{id, initial}});
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  // The block carries the uncalibrated boresight and GNSS shift (set "0"),
  // so every image is off the truth by some decimetres: image 3 must end up
  // as close to the truth as the others, far from its initial 1.2 m offset.
  double others_sum = 0.0, error_of_image = -1.0;
  int others = 0;
  bool found = false;
  for (const AdjustedImage& image : result.images) {
    const double error = (image.eo.center_in_mapping -
                          block.truth_eo.at(image.image_id).center_in_mapping)
                             .norm();
    if (image.image_id == id) {
      found = true;
      error_of_image = error;
    } else {
      others_sum += error * error;
      ++others;
    }
  }
  ASSERT_GT(others, 0);
  const double others_rms = std::sqrt(others_sum / others);
  std::cout << "image without GNSS/IMU: " << error_of_image
            << " m from truth; other images RMS " << others_rms << " m\n";
  EXPECT_LT(error_of_image, 2.0 * others_rms + 0.05);
  EXPECT_LT(error_of_image, 0.8);
  EXPECT_TRUE(found);
}

// An image whose tie and control measurements are all removed keeps only
// its GNSS/IMU: it must be reported as not tied into the block (warning
// naming it, num_image_points 0), the others count their measurements.
TEST(BundleAdjuster, ImageWithoutImagePointsIsReportedAsNotTiedIn) {
  SyntheticBlockOptions block_options;
  block_options.num_tie_points = 300;
  SyntheticBlock block = MakeSyntheticBlock(block_options);
  const ImageId id = 4;
  auto drop = [id](std::vector<ImageMeasurement>* m) {
    m->erase(std::remove_if(
                 m->begin(),
                 m->end(),
                 [id](const ImageMeasurement& x) { return x.image_id == id; }),
             m->end());
  };
  drop(&block.tie_measurements);
  drop(&block.project.measurements);
  std::map<ImageId, int> expected;  // measurements per image (no blunders)
  for (const auto* list :
       {&block.tie_measurements, &block.project.measurements})
    for (const ImageMeasurement& m : *list) ++expected[m.image_id];
  BundleAdjustmentOptions options = TestOptions();
  options.tie_point_loss = LossType::TRIVIAL;
  options.data_snooping = false;
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      BundleAdjuster(options, BundleAdjustmentConfig())
          .Solve(block.project, block.tie_measurements, &result);
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  const std::string name = block.project.images[id - 1].name;
  bool warned = false;
  for (const std::string& w : summary.warnings)
    warned |= w.find("1 of ") == 0 && w.find(name) != std::string::npos;
  EXPECT_TRUE(warned) << summary.BriefReport();
  ASSERT_EQ(result.images.size(), block.project.images.size());
  int checked = 0;
  for (const AdjustedImage& image : result.images) {
    if (image.image_id == id) {
      EXPECT_EQ(image.num_image_points, 0);
      continue;
    }
    // ICP measurements never enter; every tie and GCP measurement does.
    EXPECT_LE(image.num_image_points, expected[image.image_id]);
    EXPECT_GE(image.num_image_points, kMinImagePointsForOrientation);
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(block.project.images.size()) - 1);
}

TEST(BundleAdjuster, GnssShiftWithoutControlIsRankDeficient) {
  const SyntheticBlock block = MakeSyntheticBlock(SetSixOptions(300));
  // No control points: the GNSS shift cannot be told from a translation.
  BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("6");
  config.control_points = std::set<std::string>();
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(), config)
          .Solve(block.project, block.tie_measurements, nullptr);
  EXPECT_FALSE(summary.degeneracies.empty());
  bool rank = false;
  for (const std::string& d : summary.degeneracies) {
    rank |= d.find("rank deficient") != std::string::npos &&
            d.find("gnss_shift") != std::string::npos;
  }
  EXPECT_TRUE(rank) << summary.BriefReport();
}

// The sparse inverse (Cholesky factor with AMD ordering, Takahashi's
// recursion on its pattern) used for large blocks against the dense inverse
// of small ones: sigma of every EO and calibration parameter, correlations,
// point covariances and the redundancy numbers of the rejected observations
// agree, and the same observations are rejected.
TEST(BundleAdjuster, SparseInverseEqualsDenseInverse) {
  SyntheticBlock block = MakeSyntheticBlock(TwoHeightOptions());
  block.project.images[5].gnss_imu.position_in_mapping.x() += 1.5;
  BundleAdjustmentOptions dense_options = TestOptions();
  dense_options.compute_point_covariance = true;
  BundleAdjustmentOptions sparse_options = dense_options;
  sparse_options.max_dense_inverse_parameters = 0;
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("9");
  BundleAdjustmentResult dense, sparse;
  const BundleAdjustmentSummary ds =
      BundleAdjuster(dense_options, config)
          .Solve(block.project, block.tie_measurements, &dense);
  const BundleAdjustmentSummary ss =
      BundleAdjuster(sparse_options, config)
          .Solve(block.project, block.tie_measurements, &sparse);
  ASSERT_TRUE(ds.success) << ds.BriefReport();
  ASSERT_TRUE(ss.success) << ss.BriefReport();
  ASSERT_TRUE(ss.covariance_computed);
  ASSERT_EQ(ds.calibration.size(), ss.calibration.size());
  for (size_t k = 0; k < ds.calibration.size(); ++k) {
    EXPECT_NEAR(ss.calibration[k].sigma,
                ds.calibration[k].sigma,
                1e-8 * ds.calibration[k].sigma)
        << ds.calibration[k].name;
  }
  ASSERT_EQ(ds.calibration_correlation.rows(),
            ss.calibration_correlation.rows());
  EXPECT_LT((ds.calibration_correlation - ss.calibration_correlation)
                .cwiseAbs()
                .maxCoeff(),
            1e-8);
  ASSERT_EQ(dense.images.size(), sparse.images.size());
  for (size_t i = 0; i < dense.images.size(); ++i) {
    ASSERT_TRUE(sparse.images[i].sigma.has_value());
    EXPECT_LT(((*sparse.images[i].sigma - *dense.images[i].sigma).array() /
               dense.images[i].sigma->array())
                  .abs()
                  .maxCoeff(),
              1e-8);
  }
  ASSERT_EQ(dense.points.size(), sparse.points.size());
  int compared = 0;
  for (size_t p = 0; p < dense.points.size(); ++p) {
    if (!dense.points[p].covariance) continue;
    ASSERT_TRUE(sparse.points[p].covariance.has_value());
    EXPECT_LT((*sparse.points[p].covariance - *dense.points[p].covariance)
                  .cwiseAbs()
                  .maxCoeff(),
              1e-8 * dense.points[p].covariance->trace());
    ++compared;
  }
  EXPECT_GT(compared, 500);
  ASSERT_EQ(ds.rejected.size(), ss.rejected.size());
  bool gnss_found = false;
  for (size_t k = 0; k < ds.rejected.size(); ++k) {
    EXPECT_EQ(ds.rejected[k].image, ss.rejected[k].image);
    EXPECT_EQ(ds.rejected[k].point, ss.rejected[k].point);
    EXPECT_NEAR(ds.rejected[k].redundancy_number,
                ss.rejected[k].redundancy_number,
                1e-8);
    EXPECT_NEAR(ds.rejected[k].normalized_residual,
                ss.rejected[k].normalized_residual,
                1e-6 * std::abs(ds.rejected[k].normalized_residual));
    gnss_found |= ds.rejected[k].group == ObservationGroup::GNSS &&
                  ds.rejected[k].image == block.project.images[5].name;
  }
  EXPECT_TRUE(gnss_found) << ds.BriefReport();
}

// Tie points simulated at 2 um while the project states 6 um: the variance
// component estimate recovers 2 um, sigma0 becomes 1 and the EO errors
// normalised by their sigma have RMS ~ 1; without it sigma0 is ~ 1/3. The
// redundancy numbers sum to the redundancy n - u (trace identity).
TEST(BundleAdjuster, VarianceComponentOfTiePoints) {
  SyntheticBlockOptions block_options = TwoHeightOptions();
  block_options.image_sigma_mm = 0.002;
  SyntheticBlock block = MakeSyntheticBlock(block_options);
  block.project.stochastic.image_sigma_mm = 0.006;
  for (ImageMeasurement& m : block.project.measurements) m.sigma_mm = 0.002;
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("9");
  BundleAdjustmentOptions options = TestOptions();
  const BundleAdjustmentSummary stated =
      BundleAdjuster(options, config)
          .Solve(block.project, block.tie_measurements, nullptr);
  ASSERT_TRUE(stated.success) << stated.BriefReport();
  EXPECT_NEAR(stated.tie_sigma_um, 6.0, 1e-9);
  EXPECT_NEAR(stated.sigma0, 1.0 / 3.0, 0.05);
  options.estimate_tie_point_sigma = true;
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary estimated =
      BundleAdjuster(options, config)
          .Solve(block.project, block.tie_measurements, &result);
  ASSERT_TRUE(estimated.success) << estimated.BriefReport();
  std::cout << estimated.BriefReport();
  EXPECT_NEAR(estimated.tie_sigma_um, 2.0, 0.1);
  EXPECT_NEAR(estimated.sigma0, 1.0, 0.05);
  EXPECT_GE(estimated.num_variance_component_iterations, 2);
  EXPECT_NEAR(estimated.sum_of_redundancy_numbers,
              estimated.redundancy,
              1e-6 * estimated.redundancy);
  EXPECT_NEAR(stated.sum_of_redundancy_numbers,
              stated.redundancy,
              1e-6 * stated.redundancy);
  double sum_sq = 0.0;
  int count = 0;
  for (const AdjustedImage& image : result.images) {
    const ExteriorOrientation& truth = block.truth_eo.at(image.image_id);
    ASSERT_TRUE(image.sigma.has_value());
    const Eigen::Vector3d dx =
        image.eo.center_in_mapping - truth.center_in_mapping;
    for (int i = 0; i < 3; ++i) {
      sum_sq += std::pow(dx[i] / (*image.sigma)[i], 2);
      ++count;
    }
  }
  const double rms_normalized = std::sqrt(sum_sq / count);
  EXPECT_GT(rms_normalized, 0.6);
  EXPECT_LT(rms_normalized, 1.5);
}

TEST(BundleAdjuster, GnssBlunderFlaggedByDataSnooping) {
  SyntheticBlock block = MakeSyntheticBlock(SetSixOptions(500));
  Image& bad = block.project.images[9];
  bad.gnss_imu.position_in_mapping.z() += 2.0;  // 20 sigma
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(),
                     *BundleAdjustmentConfig::FromCalibrationSet("6"))
          .Solve(block.project, block.tie_measurements, nullptr);
  std::cout << summary.BriefReport();
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  bool found = false;
  int others = 0;
  for (const RejectedObservation& r : summary.rejected) {
    if (r.group == ObservationGroup::GNSS && r.image == bad.name) {
      found = true;
      EXPECT_EQ(r.component, 2);
      EXPECT_GT(std::abs(r.normalized_residual), 10.0);
      EXPECT_GT(r.redundancy_number, 0.0);
    } else if (r.group != ObservationGroup::TIE_IMAGE) {
      ++others;
    }
  }
  EXPECT_TRUE(found) << summary.BriefReport();
  EXPECT_LE(others, 2);
}

// Several independent blunders (two GNSS, one IMU, one GCP, in images and
// strips apart) over seeds: the several-per-round rule of data snooping
// takes all four in its first round, where the classical procedure needs a
// round each, and both reject the same observations (the
// planted ones and about as few clean ones: alpha = 0.1 % per component).
TEST(BundleAdjuster, SeveralIndependentBlundersInOneSnoopingRound) {
  constexpr int kSeeds = 8;
  int single_rounds = 0, several_rounds = 0;
  int single_clean = 0, several_clean = 0, several_first_round = 0;
  int same_final = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    SyntheticBlockOptions block_options = SetSixOptions(500);
    block_options.seed = 100 + seed;
    SyntheticBlock block = MakeSyntheticBlock(block_options);
    std::vector<Image>& images = block.project.images;
    ASSERT_EQ(images.size(), 24u);
    images[1].gnss_imu.position_in_mapping.x() += 1.5;  // 15 sigma
    images[14].gnss_imu.position_in_mapping.z() -= 1.5;
    images[21].gnss_imu.roll_pitch_yaw_rad.x() += MgonToRad(80.0);  // 15 s.
    GroundPoint* gcp = nullptr;
    for (GroundPoint& g : block.project.ground_points) {
      if (g.role == GroundPointRole::CONTROL) gcp = &g;
    }
    ASSERT_NE(gcp, nullptr);
    gcp->position_in_mapping.y() += 0.15;  // 15 sigma
    const std::set<std::string> planted = {"gnss " + images[1].name,
                                           "gnss " + images[14].name,
                                           "imu " + images[21].name,
                                           "gcp " + gcp->name};
    std::set<std::string> final_sets[2];
    for (const bool several : {false, true}) {
      BundleAdjustmentOptions options = TestOptions();
      options.snoop_tie_points = false;
      options.compute_covariance = false;
      options.snoop_several_per_round = several;
      const BundleAdjustmentSummary summary =
          BundleAdjuster(options,
                         *BundleAdjustmentConfig::FromCalibrationSet("6"))
              .Solve(block.project, block.tie_measurements, nullptr);
      ASSERT_TRUE(summary.success) << summary.BriefReport();
      std::set<std::string>& rejected = final_sets[several];
      std::set<std::string> rounds;
      int first_round_planted = 0;
      for (const RejectedObservation& r : summary.rejected) {
        if (r.group == ObservationGroup::TIE_IMAGE) continue;
        const std::string key = std::string(ObservationGroupName(r.group)) +
                                " " + (r.image.empty() ? r.point : r.image);
        rejected.insert(key);
        rounds.insert(r.stage);
        if (planted.count(key) && r.stage == "data snooping round 1")
          ++first_round_planted;
      }
      for (const std::string& p : planted) {
        EXPECT_TRUE(rejected.count(p))
            << "seed " << seed << " several " << several << ": " << p
            << " not rejected\n"
            << summary.BriefReport();
      }
      int clean = 0;
      for (const std::string& key : rejected) clean += !planted.count(key);
      (several ? several_clean : single_clean) += clean;
      (several ? several_rounds : single_rounds) +=
          static_cast<int>(rounds.size());
      if (several && first_round_planted == 4) ++several_first_round;
      std::cout << "seed " << seed << (several ? " several" : " single") << ": "
                << rejected.size() << " rejected (" << clean << " clean) in "
                << rounds.size() << " rounds\n";
    }
    same_final += final_sets[0] == final_sets[1];
  }
  std::cout << "rounds single " << single_rounds << ", several "
            << several_rounds << "; clean rejections single " << single_clean
            << ", several " << several_clean
            << "; all four in round 1: " << several_first_round << " of "
            << kSeeds << "; same rejections: " << same_final << "\n";
  // One round a blunder against one for all: their exact correlations are
  // small (the bound alone, from r = 0.2 of the GCP, would allow 0.5 and
  // hold the GCP back a round); three rounds saved per seed.
  EXPECT_GE(single_rounds, 4 * kSeeds);
  EXPECT_LE(several_rounds, single_rounds - 3 * kSeeds);
  EXPECT_GE(several_first_round, kSeeds - 1);
  // About 170 tests per seed at alpha = 0.1 %: ~0.2 clean ones per seed
  // expected; the several-per-round rule must not add to them.
  EXPECT_LE(single_clean, 4);
  EXPECT_LE(several_clean, single_clean + 1);
  EXPECT_GE(same_final, kSeeds - 2);
}

TEST(BundleAdjuster, BoresightOff160GonConverges) {
  SyntheticBlockOptions block_options = SetSixOptions(500);
  // The seed's RC30 mounting: kappa offset 161.8 gon.
  block_options.boresight_rpy_rad =
      Eigen::Vector3d(GonToRad(0.1032), GonToRad(0.0561), GonToRad(161.8383));
  const SyntheticBlock block = MakeSyntheticBlock(block_options);
  // The a-priori calibration is the nominal mounting (zero boresight).
  ASSERT_EQ(block.project.calibration.boresight_rpy_rad.norm(), 0.0);
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(),
                     *BundleAdjustmentConfig::FromCalibrationSet("6"))
          .Solve(block.project, block.tie_measurements, nullptr);
  std::cout << summary.BriefReport();
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  EXPECT_NEAR(summary.sigma0, 1.0, 0.15);
  for (int i = 0; i < 3; ++i) {
    const CalibrationParameterEstimate& c =
        Find(summary,
             std::string("boresight_") + (i == 0   ? "roll"
                                          : i == 1 ? "pitch"
                                                   : "yaw"));
    EXPECT_LT(std::abs(WrapAngle(c.value - block_options.boresight_rpy_rad[i])),
              3.0 * c.sigma)
        << c.name << " " << RadToGon(c.value);
  }
}

TEST(BundleAdjuster, TiePointBlundersRejected) {
  SyntheticBlock block = MakeSyntheticBlock(SetSixOptions(600));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> size(10.0, 100.0), angle(0, 2 * kPi);
  std::set<std::pair<ImageId, PointId>> planted;
  for (size_t k = 0; k < block.tie_measurements.size(); k += 50) {  // 2 %
    ImageMeasurement& m = block.tie_measurements[k];
    const double e = size(rng) * 0.006, a = angle(rng);
    m.xy_mm += e * Eigen::Vector2d(std::cos(a), std::sin(a));
    planted.insert({m.image_id, m.point_id});
  }
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(),
                     *BundleAdjustmentConfig::FromCalibrationSet("6"))
          .Solve(block.project, block.tie_measurements, nullptr);
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  int caught = 0, false_alarms = 0, tie_rejections = 0;
  for (const RejectedObservation& r : summary.rejected) {
    if (r.group != ObservationGroup::TIE_IMAGE) continue;
    ++tie_rejections;
    const ImageId image = static_cast<ImageId>(
        std::stoul(r.image.substr(4, r.image.find('.') - 4)));
    const PointId point = std::stoull(r.point.substr(4));
    if (planted.count({image, point})) {
      ++caught;
    } else {
      ++false_alarms;
    }
  }
  std::cout << "planted " << planted.size() << " caught " << caught
            << " false alarms " << false_alarms << "\n";
  EXPECT_GE(caught, static_cast<int>(0.9 * planted.size()));
  EXPECT_LE(false_alarms,
            static_cast<int>(0.01 * block.tie_measurements.size()));
  EXPECT_NEAR(summary.sigma0, 1.0, 0.15);
}

// Rolling shutter (cost_functors.h RollingShutterReprojectionCostFunctor):
// the image points of this block are projections from the pose of their
// row (the projection centre moving at 70 m/s, each image turning at its
// own true rate). Estimating the rates fits the block to its noise and
// recovers the rates and the check points; held at zero (only the motion v
// tau modelled) or with the frame model, the adjustment rejects a large
// share of the tie observations and the check points are decimetres off, so
// the comparison can fail.
TEST(BundleAdjuster, RollingShutterRatesRecovered) {
  SyntheticBlockOptions options = SetSixOptions(900);
  options.rolling_shutter_readout_s = 0.05;
  options.shutter_rate_sigma_rad_s = 0.02;  // 0.5 mrad at the edge: 13 sigma
  const SyntheticBlock block = MakeSyntheticBlock(options);
  auto solve = [&](const Project& project,
                   const BundleAdjustmentConfig& c,
                   BundleAdjustmentResult* result) {
    BundleAdjustmentOptions o = TestOptions();
    return BundleAdjuster(o, c).Solve(project, block.tie_measurements, result);
  };
  auto rejected_share = [](const BundleAdjustmentSummary& summary) {
    for (const ResidualGroupStatistics& g : summary.groups) {
      if (g.group == ObservationGroup::TIE_IMAGE) {
        return static_cast<double>(g.num_rejected) /
               (g.num_observations + g.num_rejected);
      }
    }
    return 1.0;
  };
  auto check_rms = [&](const BundleAdjustmentResult& result) {
    double sum = 0.0;
    for (const CheckPointPrediction& p : result.check_points) {
      sum += (p.position_in_mapping - block.truth_ground_points.at(p.name))
                 .squaredNorm();
    }
    return std::sqrt(sum / std::max<size_t>(1, result.check_points.size()));
  };
  const BundleAdjustmentConfig set6 =
      *BundleAdjustmentConfig::FromCalibrationSet("6");
  BundleAdjustmentResult estimated;
  const BundleAdjustmentSummary summary =
      solve(block.project, set6, &estimated);
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  EXPECT_NEAR(summary.sigma0, 1.0, 0.1) << summary.BriefReport();
  double error2 = 0.0, truth2 = 0.0;
  for (const AdjustedImage& image : estimated.images) {
    ASSERT_TRUE(image.shutter_rate_rad_s.has_value());
    const Eigen::Vector3d& truth = block.truth_shutter_rate.at(image.image_id);
    error2 += (*image.shutter_rate_rad_s - truth).squaredNorm();
    const std::string& name = block.project.images.at(image.image_id - 1).name;
    ASSERT_TRUE(summary.shutter_rates_rad_s.count(name)) << name;
    EXPECT_EQ(summary.shutter_rates_rad_s.at(name), *image.shutter_rate_rad_s);
    truth2 += truth.squaredNorm();
  }
  EXPECT_LT(std::sqrt(error2 / truth2), 0.1) << "rate error RMS / truth RMS";
  const double check_estimated = check_rms(estimated);
  ASSERT_FALSE(estimated.check_points.empty());
  EXPECT_LT(rejected_share(summary), 0.02);

  BundleAdjustmentConfig held = set6;
  held.rolling_shutter.mode = ParameterMode::FIXED;
  BundleAdjustmentResult held_result;
  const BundleAdjustmentSummary held_summary =
      solve(block.project, held, &held_result);
  EXPECT_GT(rejected_share(held_summary), 0.2);

  Project frame = block.project;
  frame.cameras[1].rolling_shutter_readout_s = 0.0;
  BundleAdjustmentResult frame_result;
  const BundleAdjustmentSummary frame_summary =
      solve(frame, set6, &frame_result);
  EXPECT_GT(rejected_share(frame_summary), 0.2);
  EXPECT_FALSE(frame_result.images.front().shutter_rate_rad_s.has_value());
  EXPECT_TRUE(frame_summary.shutter_rates_rad_s.empty());
  std::cout << "rolling shutter: sigma0 " << summary.sigma0 << " (rates held "
            << held_summary.sigma0 << ", frame model " << frame_summary.sigma0
            << "); tie observations rejected " << rejected_share(summary)
            << " (" << rejected_share(held_summary) << ", "
            << rejected_share(frame_summary) << "); check points RMS "
            << check_estimated << " m (" << check_rms(held_result) << ", "
            << check_rms(frame_result) << ")\n";
  EXPECT_LT(check_estimated, 0.1);
  EXPECT_LT(5.0 * check_estimated, check_rms(held_result));
  EXPECT_LT(5.0 * check_estimated, check_rms(frame_result));
}

TEST(BundleAdjustmentOptions, Check) {
  EXPECT_TRUE(BundleAdjustmentOptions().Check());
  BundleAdjustmentOptions options;
  options.tie_point_loss_scale = 0.0;
  EXPECT_FALSE(options.Check());
  options = BundleAdjustmentOptions();
  options.snooping_threshold = -1.0;
  EXPECT_FALSE(options.Check());
  options = BundleAdjustmentOptions();
  options.max_correlation = 1.5;
  EXPECT_FALSE(options.Check());
  options = BundleAdjustmentOptions();
  options.image_sigma_mm = 0.0;
  EXPECT_FALSE(options.Check());
  options = BundleAdjustmentOptions();
  options.solver_options.linear_solver_type = ceres::DENSE_QR;
  EXPECT_FALSE(options.Check());
  options = BundleAdjustmentOptions();
  options.num_threads = -1;
  EXPECT_FALSE(options.Check());
}

TEST(BundleAdjustmentConfig, NamedCalibrationSets) {
  const auto six = BundleAdjustmentConfig::FromCalibrationSet("6");
  ASSERT_TRUE(six.has_value());
  EXPECT_EQ(six->boresight.mode, ParameterMode::FREE);
  EXPECT_EQ(six->gnss_shift.mode, ParameterMode::FREE);
  EXPECT_EQ(six->camera_constant.mode, ParameterMode::FIXED);
  const auto nine = BundleAdjustmentConfig::FromCalibrationSet("9");
  ASSERT_TRUE(nine.has_value());
  EXPECT_EQ(nine->camera_constant.mode, ParameterMode::FREE);
  EXPECT_EQ(nine->principal_point.mode, ParameterMode::FREE);
  EXPECT_EQ(nine->radial_distortion.mode, ParameterMode::FIXED);
  EXPECT_FALSE(BundleAdjustmentConfig::FromCalibrationSet("7").has_value());
}

// "auto" frees what the project determines (ResolveAuto's rules).
TEST(BundleAdjustmentConfig, AutoSetDecidesFromTheProject) {
  const auto automatic = BundleAdjustmentConfig::FromCalibrationSet("auto");
  ASSERT_TRUE(automatic.has_value());
  EXPECT_EQ(automatic->boresight.mode, ParameterMode::AUTO);
  EXPECT_EQ(automatic->decentring_distortion.mode, ParameterMode::FIXED);
  Project project;
  Camera camera;
  camera.camera_id = 1;
  project.cameras[1] = camera;
  Image image;
  image.image_id = 1;
  image.camera_id = 1;
  image.gnss_imu.has_attitude = true;
  project.images.push_back(image);
  GroundPoint gcp;
  gcp.name = "G1";
  project.ground_points.push_back(gcp);

  // A certified camera with a control point: set 9.
  std::vector<std::string> notes;
  BundleAdjustmentConfig c = automatic->ResolveAuto(project, &notes);
  EXPECT_EQ(c.boresight.mode, ParameterMode::FREE);
  EXPECT_EQ(c.gnss_shift.mode, ParameterMode::FREE);
  EXPECT_EQ(c.camera_constant.mode, ParameterMode::FREE);
  EXPECT_EQ(c.principal_point.mode, ParameterMode::FREE);
  EXPECT_EQ(c.radial_distortion.mode, ParameterMode::FIXED);
  EXPECT_EQ(notes.size(), 5u);  // one per AUTO group

  // The control point deselected, a nominal camera: the drone folder.
  BundleAdjustmentConfig no_control = *automatic;
  no_control.control_points = std::set<std::string>();
  project.cameras[1].nominal = true;
  c = no_control.ResolveAuto(project);
  EXPECT_EQ(c.boresight.mode, ParameterMode::FREE);
  EXPECT_EQ(c.gnss_shift.mode, ParameterMode::FIXED);
  EXPECT_EQ(c.camera_constant.mode, ParameterMode::FIXED);
  EXPECT_EQ(c.principal_point.mode, ParameterMode::FREE);
  EXPECT_EQ(c.radial_distortion.mode, ParameterMode::FREE);
  EXPECT_EQ(c.num_radial_terms, 2);

  // A certified camera without control and without attitudes: nothing but
  // the exterior orientation.
  project.cameras[1].nominal = false;
  project.images[0].gnss_imu.has_attitude = false;
  c = no_control.ResolveAuto(project);
  for (const ParameterGroupConfig* g : {&c.boresight,
                                        &c.gnss_shift,
                                        &c.camera_constant,
                                        &c.principal_point,
                                        &c.radial_distortion,
                                        &c.decentring_distortion}) {
    EXPECT_EQ(g->mode, ParameterMode::FIXED);
  }
  // Explicit modes are kept.
  BundleAdjustmentConfig mixed = no_control;
  mixed.camera_constant.mode = ParameterMode::FREE;
  EXPECT_EQ(mixed.ResolveAuto(project).camera_constant.mode,
            ParameterMode::FREE);
}

// Per-image GNSS/IMU residuals and the tie-point RMS in pixels agree with
// the group statistics.
TEST(BundleAdjuster, PerImageResidualsMatchTheGroups) {
  const SyntheticBlock block = MakeSyntheticBlock(SetSixOptions(300));
  const BundleAdjustmentSummary summary =
      BundleAdjuster(TestOptions(),
                     *BundleAdjustmentConfig::FromCalibrationSet("6"))
          .Solve(block.project, block.tie_measurements, nullptr);
  ASSERT_TRUE(summary.success) << summary.BriefReport();
  // Every synthetic image has a GNSS position and an attitude.
  ASSERT_EQ(summary.image_residuals.size(), block.project.images.size());
  Eigen::Vector3d gnss_sum = Eigen::Vector3d::Zero();
  int num_gnss = 0;
  for (size_t i = 0; i < summary.image_residuals.size(); ++i) {
    const ImageGnssImuResiduals& r = summary.image_residuals[i];
    EXPECT_EQ(r.image_id, block.project.images[i].image_id);
    EXPECT_EQ(r.image, block.project.images[i].name);
    EXPECT_EQ(r.strip_id, block.project.images[i].strip_id);
    EXPECT_TRUE(r.imu_rad.has_value());
    if (!r.gnss_m) continue;  // rejected by data snooping
    gnss_sum += r.gnss_m->cwiseAbs2();
    ++num_gnss;
    EXPECT_TRUE(r.gnss_normalized.has_value());
  }
  for (const ResidualGroupStatistics& g : summary.groups) {
    if (g.group == ObservationGroup::GNSS) {
      ASSERT_EQ(g.num_observations, num_gnss);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(std::sqrt(gnss_sum[k] / num_gnss), g.rms[k], 1e-12);
      }
    }
    if (g.group == ObservationGroup::TIE_IMAGE) {
      const double pitch_um =
          block.project.cameras.begin()->second.pixel_pitch_mm * 1e3;
      EXPECT_NEAR(summary.tie_rms_px,
                  std::sqrt(0.5 * (g.rms[0] * g.rms[0] + g.rms[1] * g.rms[1])) /
                      pitch_um,
                  1e-9);
    }
  }
}

}  // namespace
}  // namespace aat

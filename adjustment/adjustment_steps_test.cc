// SPDX-License-Identifier: BSD-3-Clause
// The steps of the adjustment one by one (adjustment_state.h), each against
// a truth of its own: the sigma rule against the values put in, the
// intersection against the synthetic truth, the redundancy numbers against a
// dense inverse built from Ceres' own Jacobian, the snooping against a
// planted blunder, the counts against the project.
#include "adjustment/adjustment_problem.h"
#include "adjustment/adjustment_result.h"
#include "adjustment/adjustment_setup.h"
#include "adjustment/adjustment_state.h"
#include "adjustment/blunder_detection.h"
#include "adjustment/initial_values.h"
#include "adjustment/normal_analysis.h"
#include "adjustment/synthetic_block_for_tests.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <vector>

namespace aat {
namespace internal {
namespace {

using testing::MakeSyntheticBlock;
using testing::SyntheticBlock;
using testing::SyntheticBlockOptions;
using testing::SyntheticFlight;

SyntheticBlockOptions SmallBlockOptions() {
  SyntheticBlockOptions options;
  SyntheticFlight flight;
  flight.num_strips = 2;
  flight.images_per_strip = 5;
  options.flights = {flight};
  options.num_tie_points = 120;
  options.num_gcps = 5;
  options.num_icps = 3;
  // No interior-orientation error in the truth: set 6 models none.
  options.dc_mm = options.dx0_mm = options.dy0_mm = 0.0;
  return options;
}

BundleAdjustmentOptions OneThread() {
  BundleAdjustmentOptions options;
  options.num_threads = 1;
  return options;
}

int CountGroup(const AdjustmentState& state, ObservationGroup group) {
  int n = 0;
  for (const Observation& obs : state.observations) n += obs.group == group;
  return n;
}

TEST(AdjustmentSetup, ObservationsOfEachKindAsTheProjectHasThem) {
  const SyntheticBlock block = MakeSyntheticBlock(SmallBlockOptions());
  const BundleAdjustmentOptions options = OneThread();
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("6");
  AdjustmentState state(options, config, block.project);
  ASSERT_TRUE(BuildState(&state, block.tie_measurements, {}));

  // Counted from the project: control points, their measurements, check
  // points' measurements (rays only), tie measurements.
  int num_control = 0, control_rays = 0, check_rays = 0;
  std::map<PointId, GroundPointRole> role;
  for (const GroundPoint& point : block.project.ground_points) {
    role[point.point_id] = point.role;
    num_control += point.role == GroundPointRole::CONTROL;
  }
  for (const ImageMeasurement& m : block.project.measurements) {
    if (role.count(m.point_id) == 0) continue;
    (role[m.point_id] == GroundPointRole::CONTROL ? control_rays
                                                  : check_rays)++;
  }
  ASSERT_GT(num_control, 0);
  ASSERT_GT(check_rays, 0);
  const int num_images = static_cast<int>(block.project.images.size());
  EXPECT_EQ(static_cast<int>(state.images.size()), num_images);
  EXPECT_EQ(CountGroup(state, ObservationGroup::GNSS), num_images);
  EXPECT_EQ(CountGroup(state, ObservationGroup::IMU), num_images);
  EXPECT_EQ(CountGroup(state, ObservationGroup::GCP), num_control);
  EXPECT_EQ(CountGroup(state, ObservationGroup::CONTROL_IMAGE), control_rays);
  EXPECT_EQ(CountGroup(state, ObservationGroup::TIE_IMAGE),
            static_cast<int>(block.tie_measurements.size()));
  // Check points never become observations; their rays are kept apart.
  int kept_rays = 0;
  for (const CheckPointBlock& check : state.check_points)
    kept_rays += static_cast<int>(check.rays.size());
  EXPECT_EQ(kept_rays, check_rays);
  for (const PointBlock& point : state.points) {
    EXPECT_NE(point.kind, AdjustedPointKind::CHECK_AS_TIE);
  }
  // Set 6 with no PRIOR group: no prior observations.
  EXPECT_EQ(CountGroup(state, ObservationGroup::PRIOR), 0);
}

// The one rule: an option's override, else the observation's own sigma
// where use_observation_sigmas (and it has one), else the stochastic model.
TEST(AdjustmentSetup, EverySigmaResolvedByOneRule) {
  SyntheticBlock block = MakeSyntheticBlock(SmallBlockOptions());
  Project& project = block.project;
  project.stochastic.image_sigma_mm = 0.006;
  project.stochastic.gnss_sigma_m = Eigen::Vector3d(0.1, 0.1, 0.2);
  project.stochastic.gcp_sigma_xy_m = 0.01;
  project.stochastic.gcp_sigma_z_m = 0.02;
  project.images[0].gnss_imu.position_sigma_m = Eigen::Vector3d(1, 2, 3);
  project.images[1].gnss_imu.position_sigma_m.reset();
  for (GroundPoint& point : project.ground_points) {
    point.sigma_xy_m = 0.05;
    point.sigma_z_m = 0.07;
  }
  std::vector<ImageMeasurement> ties = block.tie_measurements;
  ties[0].sigma_mm = 0.004;
  ties[1].sigma_mm = 0.0;  // none of its own
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("0");

  auto sigmas = [&](const BundleAdjustmentOptions& options) {
    AdjustmentState state(options, config, project);
    EXPECT_TRUE(BuildState(&state, ties, {}));
    std::map<std::string, Eigen::Vector3d> found;
    int tie = 0;
    for (const Observation& obs : state.observations) {
      if (obs.group == ObservationGroup::TIE_IMAGE && tie < 2)
        found["tie" + std::to_string(tie++)] = obs.sigma;
      if (obs.group == ObservationGroup::GNSS && obs.image < 2)
        found["gnss" + std::to_string(obs.image)] = obs.sigma;
      if (obs.group == ObservationGroup::GCP && found.count("gcp") == 0)
        found["gcp"] = obs.sigma;
    }
    return found;
  };
  BundleAdjustmentOptions options = OneThread();
  options.use_observation_sigmas = true;
  auto own = sigmas(options);
  EXPECT_DOUBLE_EQ(own["tie0"][0], 0.004);
  EXPECT_DOUBLE_EQ(own["tie1"][0], 0.006);
  EXPECT_EQ(own["gnss0"], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(own["gnss1"], Eigen::Vector3d(0.1, 0.1, 0.2));
  EXPECT_EQ(own["gcp"], Eigen::Vector3d(0.05, 0.05, 0.07));

  options.use_observation_sigmas = false;
  auto model = sigmas(options);
  EXPECT_DOUBLE_EQ(model["tie0"][0], 0.006);
  EXPECT_EQ(model["gnss0"], Eigen::Vector3d(0.1, 0.1, 0.2));
  EXPECT_EQ(model["gcp"], Eigen::Vector3d(0.01, 0.01, 0.02));

  options.use_observation_sigmas = true;
  options.image_sigma_mm = 0.003;
  options.gnss_sigma_m = Eigen::Vector3d(0.5, 0.5, 0.5);
  options.gcp_sigma_xy_m = 0.2;
  options.gcp_sigma_z_m = 0.3;
  auto overridden = sigmas(options);
  EXPECT_DOUBLE_EQ(overridden["tie0"][0], 0.003);
  EXPECT_DOUBLE_EQ(overridden["tie1"][0], 0.003);
  EXPECT_EQ(overridden["gnss0"], Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(overridden["gcp"], Eigen::Vector3d(0.2, 0.2, 0.3));
}

TEST(InitialValues, NoiseFreeTiePointsIntersectAtTheTruth) {
  SyntheticBlockOptions block_options = SmallBlockOptions();
  block_options.add_noise = false;
  const SyntheticBlock block = MakeSyntheticBlock(block_options);
  const BundleAdjustmentOptions options = OneThread();
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("0");
  AdjustmentState state(options, config, block.project);
  ASSERT_TRUE(BuildState(&state, block.tie_measurements, block.truth_eo));
  InitializeOrientations(&state);
  InitializePoints(&state);
  int compared = 0;
  for (const PointBlock& point : state.points) {
    if (point.kind != AdjustedPointKind::TIE || !point.active) continue;
    const Eigen::Vector3d xyz = Eigen::Map<const Eigen::Vector3d>(point.xyz);
    EXPECT_LT((xyz - block.truth_tie_points.at(point.id)).norm(), 1e-5)
        << "tie " << point.id;
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(InitialValues, DatumFromGnssOrThreeControlPoints) {
  SyntheticBlockOptions block_options = SmallBlockOptions();
  block_options.num_gcps = 3;
  SyntheticBlock block = MakeSyntheticBlock(block_options);
  const BundleAdjustmentOptions options = OneThread();
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("0");
  {
    AdjustmentState state(options, config, block.project);
    ASSERT_TRUE(BuildState(&state, block.tie_measurements, block.truth_eo));
    EXPECT_TRUE(HasDatum(state));
  }
  for (Image& image : block.project.images) {
    image.gnss_imu.has_position = false;
  }
  {
    AdjustmentState state(options, config, block.project);
    ASSERT_TRUE(BuildState(&state, block.tie_measurements, block.truth_eo));
    EXPECT_EQ(CountGroup(state, ObservationGroup::GCP), 3);
    EXPECT_TRUE(HasDatum(state));
  }
  // Two control points without GNSS: no datum.
  BundleAdjustmentConfig two = config;
  two.control_points = std::set<std::string>();
  for (const GroundPoint& point : block.project.ground_points) {
    if (point.role == GroundPointRole::CONTROL &&
        two.control_points->size() < 2) {
      two.control_points->insert(point.name);
    }
  }
  AdjustmentState state(options, two, block.project);
  ASSERT_TRUE(BuildState(&state, block.tie_measurements, block.truth_eo));
  EXPECT_EQ(CountGroup(state, ObservationGroup::GCP), 2);
  EXPECT_FALSE(HasDatum(state));
}

// A solved small block: set-up, initial values and one least-squares pass.
void SolveSmallBlock(AdjustmentState* state,
                     const SyntheticBlock& block,
                     bool* ok) {
  *ok = false;
  ASSERT_TRUE(BuildState(state, block.tie_measurements, {}));
  InitializeOrientations(state);
  InitializePoints(state);
  UpdatePointActivity(state);
  ASSERT_TRUE(SolvePass(state, false, "test"));
  *ok = true;
}

// Two strips that share no tie point (strip 2's rays renamed to points of
// their own) and no control point: two parts, each named with its images;
// a datum each from GNSS/IMU, so no degeneracy until strip 2 loses its
// GNSS/IMU. The whole block: one part, nothing said.
TEST(InitialValues, UnconnectedPartsNamedAndADatumlessPartDegenerate) {
  SyntheticBlockOptions block_options = SmallBlockOptions();
  block_options.num_gcps = 0;
  block_options.num_icps = 0;
  const SyntheticBlock whole = MakeSyntheticBlock(block_options);
  const BundleAdjustmentOptions options = OneThread();
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("0");
  {
    AdjustmentState state(options, config, whole.project);
    ASSERT_TRUE(BuildState(&state, whole.tie_measurements, {}));
    EXPECT_EQ(CheckConnectivity(&state), 1);
    EXPECT_TRUE(state.summary.warnings.empty());
    EXPECT_TRUE(state.summary.degeneracies.empty());
  }
  SyntheticBlock split = whole;
  const StripId second = split.project.images.back().strip_id;
  std::string second_names, first_names;
  for (const Image& image : split.project.images) {
    std::string& names = image.strip_id == second ? second_names : first_names;
    names += (names.empty() ? "" : ", ") + image.name;
  }
  for (ImageMeasurement& m : split.tie_measurements) {
    if (split.project.images[m.image_id - 1].strip_id == second)
      m.point_id += 100000;
  }
  {
    AdjustmentState state(options, config, split.project);
    ASSERT_TRUE(BuildState(&state, split.tie_measurements, {}));
    EXPECT_EQ(CheckConnectivity(&state), 2);
    ASSERT_EQ(state.summary.warnings.size(), 1u);
    EXPECT_NE(state.summary.warnings[0].find(
                  "part 1: 5 images (" + first_names + "); part 2: 5 images (" +
                  second_names + ")"),
              std::string::npos)
        << state.summary.warnings[0];
    EXPECT_TRUE(state.summary.degeneracies.empty());
  }
  // Strip 2 without GNSS/IMU, started from given orientations (as from the
  // images).
  std::map<ImageId, ExteriorOrientation> initial;
  for (Image& image : split.project.images) {
    if (image.strip_id != second) continue;
    image.gnss_imu.has_position = false;
    image.gnss_imu.has_attitude = false;
    initial[image.image_id] = split.truth_eo.at(image.image_id);
  }
  {
    AdjustmentState state(options, config, split.project);
    ASSERT_TRUE(BuildState(&state, split.tie_measurements, initial));
    EXPECT_EQ(CheckConnectivity(&state), 2);
    ASSERT_EQ(state.summary.degeneracies.size(), 1u);
    EXPECT_EQ(state.summary.degeneracies[0].rfind(
                  "part 2 of the block, 5 images (" + second_names +
                      "), has no datum of its own",
                  0),
              0u)
        << state.summary.degeneracies[0];
  }
}

// Without attitudes, GNSS positions along one straight strip leave the
// block's rotation about the strip free; attitudes, or a second strip
// beside it, fix it.
TEST(InitialValues, DatumOnALineWithoutAttitudesIsDegenerate) {
  auto degeneracies = [](int num_strips, bool use_imu) {
    SyntheticBlockOptions block_options = SmallBlockOptions();
    block_options.flights[0].num_strips = num_strips;
    block_options.num_gcps = 0;
    SyntheticBlock block = MakeSyntheticBlock(block_options);
    if (num_strips == 1) {
      // A straight line (the simulator's aircraft wanders by metres): the
      // GNSS positions on their mean Y and Z, 2 cm apart from it.
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const Image& image : block.project.images)
        mean += image.gnss_imu.position_in_mapping;
      mean /= static_cast<double>(block.project.images.size());
      double offset = 0.02;
      for (Image& image : block.project.images) {
        Eigen::Vector3d& p = image.gnss_imu.position_in_mapping;
        p.y() = mean.y() + offset;
        p.z() = mean.z() - offset;
        offset = -offset;
      }
    }
    const BundleAdjustmentOptions options = OneThread();
    BundleAdjustmentConfig config =
        *BundleAdjustmentConfig::FromCalibrationSet("0");
    config.use_imu = use_imu;
    AdjustmentState state(options, config, block.project);
    EXPECT_TRUE(BuildState(&state, block.tie_measurements, {}));
    CheckDatumGeometry(&state);
    return state.summary.degeneracies;
  };
  const std::vector<std::string> one_strip = degeneracies(1, false);
  ASSERT_EQ(one_strip.size(), 1u);
  EXPECT_EQ(one_strip[0].rfind(
                "the datum lies on a line: 5 GNSS positions and 0 control "
                "points along ",
                0),
            0u)
      << one_strip[0];
  EXPECT_NE(one_strip[0].find("rotation about that line is not determined"),
            std::string::npos);
  EXPECT_TRUE(degeneracies(1, true).empty());
  EXPECT_TRUE(degeneracies(2, false).empty());
}

// Without GNSS/IMU the datum is the control points: on a line (a road, a
// river bank) they leave the rotation about it free; one moved off the line
// fixes it.
TEST(InitialValues, ControlPointsOnALineWithoutGnssImuAreDegenerate) {
  SyntheticBlockOptions block_options = SmallBlockOptions();
  block_options.num_gcps = 5;
  SyntheticBlock block = MakeSyntheticBlock(block_options);
  for (Image& image : block.project.images) {
    image.gnss_imu.has_position = false;
    image.gnss_imu.has_attitude = false;
  }
  std::vector<GroundPoint*> control;
  for (GroundPoint& point : block.project.ground_points) {
    if (point.role == GroundPointRole::CONTROL) control.push_back(&point);
  }
  ASSERT_GE(control.size(), 4u);
  const Eigen::Vector3d a = control.front()->position_in_mapping;
  const Eigen::Vector3d b = control.back()->position_in_mapping;
  for (size_t i = 0; i < control.size(); ++i) {
    const double t = static_cast<double>(i) / (control.size() - 1);
    control[i]->position_in_mapping = a + t * (b - a);
  }
  auto degeneracies = [&block] {
    const BundleAdjustmentOptions options = OneThread();
    // AdjustmentState keeps references: the config must outlive it.
    const BundleAdjustmentConfig config =
        *BundleAdjustmentConfig::FromCalibrationSet("0");
    AdjustmentState state(options, config, block.project);
    EXPECT_TRUE(BuildState(&state, block.tie_measurements, block.truth_eo));
    CheckDatumGeometry(&state);
    return state.summary.degeneracies;
  };
  const std::vector<std::string> on_a_line = degeneracies();
  ASSERT_EQ(on_a_line.size(), 1u);
  EXPECT_EQ(on_a_line[0].rfind(
                "the datum lies on a line: 0 GNSS positions and " +
                    std::to_string(control.size()) + " control points along ",
                0),
            0u)
      << on_a_line[0];
  control[1]->position_in_mapping +=
      0.3 * (b - a).norm() *
      (b - a).cross(Eigen::Vector3d::UnitZ()).normalized();
  EXPECT_TRUE(degeneracies().empty());
}

// r_i = 1 - (J (J^T J)^-1 J^T)_ii with J the whitened Jacobian Ceres itself
// evaluates (tangent space, constant blocks left out), inverted densely:
// a second computation beside the Schur-reduced one of AnalyseNormals.
TEST(NormalAnalysis, RedundancyNumbersEqualADenseInverseOfCeresJacobian) {
  const SyntheticBlock block = MakeSyntheticBlock(SmallBlockOptions());
  BundleAdjustmentOptions options = OneThread();
  // Every GCP, GNSS, IMU and GCP-image observation a snooping candidate:
  // the analysis keeps their rows for the exact correlations.
  options.snooping_threshold = 1e-9;
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("9");
  AdjustmentState state(options, config, block.project);
  bool ok = false;
  SolveSmallBlock(&state, block, &ok);
  ASSERT_TRUE(ok);
  NormalAnalysis analysis;
  ASSERT_TRUE(AnalyseNormals(&state, &analysis, true));

  // The free blocks only (Ceres gives constant blocks zero columns).
  ceres::Problem::EvaluateOptions evaluate;
  std::vector<double*> all_blocks;
  state.problem->GetParameterBlocks(&all_blocks);
  for (double* block_ptr : all_blocks) {
    if (!state.problem->IsParameterBlockConstant(block_ptr))
      evaluate.parameter_blocks.push_back(block_ptr);
  }
  std::vector<const Observation*> in_problem;
  for (const Observation& obs : state.observations) {
    if (obs.pass.residual_block == nullptr) continue;
    evaluate.residual_blocks.push_back(obs.pass.residual_block);
    in_problem.push_back(&obs);
  }
  ceres::CRSMatrix crs;
  double cost = 0.0;
  ASSERT_TRUE(state.problem->Evaluate(evaluate, &cost, nullptr, nullptr, &crs));
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k)
      j(r, crs.cols[k]) = crs.values[k];
  }
  const Eigen::MatrixXd n = j.transpose() * j;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(n);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::MatrixXd hat = j * ldlt.solve(j.transpose());

  int row = 0, compared = 0;
  double sum_r = 0.0;
  for (const Observation* obs : in_problem) {
    const int rows =
        state.problem->GetCostFunctionForResidualBlock(obs->pass.residual_block)
            ->num_residuals();
    ASSERT_TRUE(obs->pass.has_redundancy);
    for (int i = 0; i < std::min(rows, 3); ++i) {
      const double dense = 1.0 - hat(row + i, row + i);
      EXPECT_NEAR(obs->pass.redundancy[i], std::clamp(dense, 0.0, 1.0), 1e-6)
          << ObservationGroupName(obs->group) << " row " << row + i;
      sum_r += obs->pass.redundancy[i];
      ++compared;
    }
    row += rows;
  }
  EXPECT_GT(compared, 500);
  // Every pair of normalised residuals correlates within the bound the
  // several-per-round data snooping relies on, and the bound is attained
  // within a factor of two by some pair (it is not vacuous).
  double closest = 0.0;
  for (int a = 0; a < crs.num_rows; ++a) {
    for (int b = a + 1; b < crs.num_rows; ++b) {
      const double ra = 1.0 - hat(a, a), rb = 1.0 - hat(b, b);
      if (ra < 1e-6 || rb < 1e-6) continue;
      const double rho = std::abs(hat(a, b)) / std::sqrt(ra * rb);
      const double bound = NormalizedResidualCorrelationBound(ra, rb);
      ASSERT_LE(rho, bound + 1e-9) << "rows " << a << ", " << b;
      if (bound > 1e-3) closest = std::max(closest, rho / bound);
    }
  }
  EXPECT_GT(closest, 0.5);
  // The exact hat-matrix entries of the candidates (several-per-round
  // snooping) are the dense ones, for every pair.
  std::map<int, int> first_row;  // observation index -> row
  row = 0;
  for (const Observation* obs : in_problem) {
    first_row[static_cast<int>(obs - state.observations.data())] = row;
    row +=
        state.problem->GetCostFunctionForResidualBlock(obs->pass.residual_block)
            ->num_residuals();
  }
  // Both ways of solving: the dense inverse of a small block, and the
  // sparse factor that blocks above max_dense_inverse_parameters use.
  for (const bool sparse : {false, true}) {
    options.max_dense_inverse_parameters = sparse ? 0 : 1500;
    NormalAnalysis again;
    ASSERT_TRUE(AnalyseNormals(&state, &again, true));
    EXPECT_EQ(again.factor != nullptr, sparse);
    int pairs = 0;
    for (const auto& [a, rows_a] : again.candidate_rows) {
      for (const auto& [c, rows_c] : again.candidate_rows) {
        const Eigen::MatrixXd h = HatMatrixBlock(again, c, a);
        const Eigen::MatrixXd dense =
            hat.block(first_row.at(c), first_row.at(a), h.rows(), h.cols());
        ASSERT_LT((h - dense).cwiseAbs().maxCoeff(), 1e-8)
            << ObservationGroupName(state.observations[c].group) << " vs "
            << ObservationGroupName(state.observations[a].group)
            << (sparse ? " (sparse)" : " (dense)");
        ++pairs;
      }
    }
    EXPECT_GT(pairs, 1000);
  }
  // The sum of the redundancy numbers is the redundancy n - u.
  EXPECT_NEAR(sum_r, crs.num_rows - crs.num_cols, 1e-6 * crs.num_rows);

  // A tie point's covariance: the point block of the dense inverse.
  const Eigen::MatrixXd q =
      ldlt.solve(Eigen::MatrixXd::Identity(crs.num_cols, crs.num_cols));
  std::map<const double*, int> column;
  int c = 0;
  for (double* block_ptr : evaluate.parameter_blocks) {
    column[block_ptr] = c;
    c += state.problem->ParameterBlockTangentSize(block_ptr);
  }
  ASSERT_EQ(c, crs.num_cols);
  int points = 0;
  for (size_t p = 0; p < state.points.size() && points < 20; ++p) {
    if (!state.points[p].active || !state.point_covariance_valid[p]) continue;
    const int at = column.at(state.points[p].xyz);
    const Eigen::Matrix3d dense = q.block<3, 3>(at, at);
    EXPECT_LT((state.point_covariances[p] - dense).cwiseAbs().maxCoeff(),
              1e-6 * dense.cwiseAbs().maxCoeff());
    ++points;
  }
  EXPECT_EQ(points, 20);
}

// The snooping-step tests' set-up: the small block (as the test changed
// it) solved with calibration set 6 and analysed, tie points not snooped.
class SnoopingStepTest : public ::testing::Test {
 protected:
  SnoopingStepTest()
      : block_(MakeSyntheticBlock(SmallBlockOptions())),
        options_(SnoopingOptions()),
        config_(*BundleAdjustmentConfig::FromCalibrationSet("6")) {}
  static BundleAdjustmentOptions SnoopingOptions() {
    BundleAdjustmentOptions options = OneThread();
    options.snoop_tie_points = false;
    return options;
  }
  void SolveAndAnalyse() {
    state_ =
        std::make_unique<AdjustmentState>(options_, config_, block_.project);
    bool ok = false;
    SolveSmallBlock(state_.get(), block_, &ok);
    ASSERT_TRUE(ok);
    ASSERT_TRUE(AnalyseNormals(state_.get(), &analysis_, false));
  }
  SyntheticBlock block_;
  const BundleAdjustmentOptions options_;
  const BundleAdjustmentConfig config_;
  std::unique_ptr<AdjustmentState> state_;
  NormalAnalysis analysis_;
};

TEST_F(SnoopingStepTest, SnoopingRoundRejectsThePlantedGnssBlunder) {
  Image& bad = block_.project.images[3];
  bad.gnss_imu.position_in_mapping.x() += 2.0;  // 20 sigma
  ASSERT_NO_FATAL_FAILURE(SolveAndAnalyse());
  AdjustmentState& state = *state_;
  NormalAnalysis& analysis = analysis_;
  ASSERT_EQ(SnoopingRound(&state, analysis, 1), 1);
  ASSERT_EQ(state.summary.rejected.size(), 1u);
  const RejectedObservation& r = state.summary.rejected[0];
  EXPECT_EQ(r.group, ObservationGroup::GNSS);
  EXPECT_EQ(r.image, bad.name);
  EXPECT_EQ(r.component, 0);
  EXPECT_GT(std::abs(r.normalized_residual), 10.0);
  // Re-solved without it, nothing is above the threshold any more.
  ASSERT_TRUE(SolvePass(&state, false, "after"));
  ASSERT_TRUE(AnalyseNormals(&state, &analysis, false));
  const int second = SnoopingRound(&state, analysis, 2);
  EXPECT_EQ(second, 0);
}

// Several per round, but never two observations of one point or one image
// in the same round: rejecting a GCP's coordinates together with one of its
// rays, or an image's GNSS position with its IMU attitude, can leave the
// point or image undetermined, which the correlations (computed with both
// present) cannot show. Four observations made to look like blunders with a
// redundancy of 0.99 (their correlation bound, 0.01, would let all four go
// together): the round takes the GCP's coordinates and the GNSS position and
// leaves the ray and the attitude for the next round.
TEST_F(SnoopingStepTest, OneObservationPerPointAndImageInARound) {
  ASSERT_NO_FATAL_FAILURE(SolveAndAnalyse());
  AdjustmentState& state = *state_;
  NormalAnalysis& analysis = analysis_;
  // A GCP's coordinates and one of its rays; GNSS and IMU of another image.
  auto find = [&state](auto predicate) {
    for (size_t k = 0; k < state.observations.size(); ++k) {
      if (predicate(state.observations[k])) return static_cast<int>(k);
    }
    return -1;
  };
  const int gcp = find(
      [](const Observation& o) { return o.group == ObservationGroup::GCP; });
  ASSERT_GE(gcp, 0);
  const Observation& control = state.observations[gcp];
  const int ray = find([&](const Observation& o) {
    return o.group == ObservationGroup::CONTROL_IMAGE &&
           o.point == control.point;
  });
  ASSERT_GE(ray, 0);
  const int gnss = find([&](const Observation& o) {
    return o.group == ObservationGroup::GNSS &&
           o.image != state.observations[ray].image;
  });
  ASSERT_GE(gnss, 0);
  const int imu = find([&](const Observation& o) {
    return o.group == ObservationGroup::IMU &&
           o.image == state.observations[gnss].image;
  });
  ASSERT_GE(imu, 0);
  const std::map<int, double> planted = {
      {gcp, 50.0}, {gnss, 45.0}, {ray, 40.0}, {imu, 35.0}};
  for (Observation& obs : state.observations) {
    obs.pass.normalized.setZero();
    obs.pass.redundancy.setConstant(0.99);
  }
  for (const auto& [k, w] : planted) {
    state.observations[k].pass.normalized[0] = w;
    analysis.candidate_rows.erase(k);  // the bound, not exact values
  }
  ASSERT_EQ(SnoopingRound(&state, analysis, 1), 2);
  EXPECT_FALSE(state.observations[gcp].pass.active);
  EXPECT_FALSE(state.observations[gnss].pass.active);
  EXPECT_TRUE(state.observations[ray].pass.active);
  EXPECT_TRUE(state.observations[imu].pass.active);
}

// Variance components scale the passes' sigmas (Observation::pass), never
// the input: a tie sigma stated at twice the simulated noise comes back as
// the noise, over seeds, while every observation's input stays as BuildState
// set it and the groups not estimated keep their sigma.
TEST(BlunderDetection, VarianceComponentsScalePassSigmasNotTheInput) {
  constexpr double kTrueSigmaMm = 0.006;
  double sum_estimate_um = 0.0;
  constexpr int kSeeds = 5;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    SyntheticBlockOptions block_options = SmallBlockOptions();
    block_options.image_sigma_mm = kTrueSigmaMm;
    block_options.seed = static_cast<unsigned>(seed);
    SyntheticBlock block = MakeSyntheticBlock(block_options);
    block.project.stochastic.image_sigma_mm = 2.0 * kTrueSigmaMm;
    BundleAdjustmentOptions options = OneThread();
    options.estimate_tie_point_sigma = true;
    const BundleAdjustmentConfig config =
        *BundleAdjustmentConfig::FromCalibrationSet("6");
    AdjustmentState state(options, config, block.project);
    ASSERT_TRUE(BuildState(&state, block.tie_measurements, {}));
    const std::vector<Observation> input = state.observations;
    InitializeOrientations(&state);
    InitializePoints(&state);
    UpdatePointActivity(&state);
    ASSERT_TRUE(SolvePass(&state, false, "test"));
    ASSERT_TRUE(EstimateVarianceComponents(&state));
    ASSERT_GE(state.summary.num_variance_component_iterations, 2);

    const double estimate_um = state.summary.tie_sigma_um;
    // About 2,000 tie coordinates: the estimate's own sigma is ~2 %.
    EXPECT_GT(estimate_um, 0.9 * kTrueSigmaMm * 1e3) << "seed " << seed;
    EXPECT_LT(estimate_um, 1.1 * kTrueSigmaMm * 1e3) << "seed " << seed;
    sum_estimate_um += estimate_um;
    ASSERT_EQ(state.observations.size(), input.size());
    for (size_t k = 0; k < input.size(); ++k) {
      const Observation& now = state.observations[k];
      const Observation& before = input[k];
      ASSERT_EQ(now.group, before.group);
      ASSERT_EQ(now.value, before.value);
      ASSERT_EQ(now.sigma, before.sigma);
      if (now.group == ObservationGroup::TIE_IMAGE) {
        ASSERT_NEAR(now.pass.sigma[0], estimate_um * 1e-3, 1e-12);
      } else {
        ASSERT_EQ(now.pass.sigma, before.sigma);
      }
    }
  }
  const double mean_um = sum_estimate_um / kSeeds;
  EXPECT_GT(mean_um, 0.95 * kTrueSigmaMm * 1e3);
  EXPECT_LT(mean_um, 1.05 * kTrueSigmaMm * 1e3);
}

TEST(AdjustmentResult, CountsAndSigmaZeroFromTheSolvedProblem) {
  const SyntheticBlock block = MakeSyntheticBlock(SmallBlockOptions());
  const BundleAdjustmentOptions options = OneThread();
  const BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("6");
  AdjustmentState state(options, config, block.project);
  bool ok = false;
  SolveSmallBlock(&state, block, &ok);
  ASSERT_TRUE(ok);
  NormalAnalysis analysis;
  ASSERT_TRUE(AnalyseNormals(&state, &analysis, false));
  BundleAdjustmentResult result;
  Finish(&state, &analysis, &result);
  // Rows and free parameters as Ceres counts them.
  EXPECT_EQ(state.summary.num_residuals, state.problem->NumResiduals());
  int free = 0;
  std::vector<double*> blocks;
  state.problem->GetParameterBlocks(&blocks);
  for (double* b : blocks) {
    if (!state.problem->IsParameterBlockConstant(b))
      free += state.problem->ParameterBlockTangentSize(b);
  }
  EXPECT_EQ(state.summary.num_parameters, free);
  double cost = 0.0;
  state.problem->Evaluate(
      ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  EXPECT_NEAR(state.summary.sigma0,
              std::sqrt(2.0 * cost / (state.problem->NumResiduals() - free)),
              1e-9);
  EXPECT_NEAR(
      state.summary.sum_of_redundancy_numbers, state.summary.redundancy, 1e-6);
  EXPECT_EQ(result.images.size(), block.project.images.size());
  EXPECT_EQ(static_cast<int>(result.check_points.size()),
            SmallBlockOptions().num_icps);
  for (const AdjustedImage& image : result.images) {
    ASSERT_TRUE(image.sigma.has_value());
    EXPECT_GT(image.sigma->minCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace internal
}  // namespace aat

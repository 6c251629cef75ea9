// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/bundle_adjuster.h"

#include "adjustment/adjustment_problem.h"
#include "adjustment/adjustment_result.h"
#include "adjustment/adjustment_setup.h"
#include "adjustment/adjustment_state.h"
#include "adjustment/blunder_detection.h"
#include "adjustment/cost_functors.h"
#include "adjustment/initial_values.h"
#include "adjustment/normal_analysis.h"
#include "core/logging.h"
#include "core/timer.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>

namespace aat {

void EigenQuaternionFromRotation(const Eigen::Matrix3d& rotation,
                                 double* q_xyzw) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  q_xyzw[0] = q.x();
  q_xyzw[1] = q.y();
  q_xyzw[2] = q.z();
  q_xyzw[3] = q.w();
}

Eigen::Matrix3d RotationFromEigenQuaternion(const double* q_xyzw) {
  return RotationFromEigenQuaternion<double>(q_xyzw);
}

const char* ObservationGroupName(ObservationGroup group) {
  switch (group) {
    case ObservationGroup::TIE_IMAGE:
      return "image_tie";
    case ObservationGroup::CONTROL_IMAGE:
      return "image_control";
    case ObservationGroup::GCP:
      return "gcp";
    case ObservationGroup::GNSS:
      return "gnss";
    case ObservationGroup::IMU:
      return "imu";
    case ObservationGroup::PRIOR:
      return "prior";
  }
  return "?";
}

namespace {

using internal::AdjustmentState;
using internal::FormatDouble;
using internal::NormalAnalysis;
using internal::Observation;

// The procedure of the header's comment on the state set up from the
// project (adjustment_state.h lists the steps).
BundleAdjustmentSummary RunAdjustment(
    AdjustmentState* state,
    const std::vector<ImageMeasurement>& tie_measurements,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations,
    BundleAdjustmentResult* result) {
  const auto start = Clock::now();
  if (!BuildState(state, tie_measurements, initial_orientations))
    return state->summary;
  VLOG(1) << "adjustment: set-up in " << FormatDouble(SecondsSince(start))
          << " s";
  if (!HasDatum(*state)) {
    state->summary.message =
        "no datum: the block has no GNSS positions and fewer than three "
        "control points";
    state->summary.degeneracies.push_back(state->summary.message);
    return state->summary;
  }
  CheckSeparability(state);
  CheckConnectivity(state);
  CheckDatumGeometry(state);
  if (state->options.strict && !state->summary.degeneracies.empty()) {
    state->summary.message =
        "degenerate (strict): " + state->summary.degeneracies.front();
    state->summary.total_time_s = SecondsSince(start);
    return state->summary;
  }

  // Initial values.
  if (state->options.boresight_yaw_search &&
      state->config.boresight.IsEstimated() && state->config.use_imu) {
    const auto search_start = Clock::now();
    SearchBoresightYaw(state);
    VLOG(1) << "adjustment: boresight yaw search in "
            << FormatDouble(SecondsSince(search_start)) << " s";
  }
  const auto init_start = Clock::now();
  InitializeOrientations(state);
  InitializePoints(state);
  UpdatePointActivity(state);
  VLOG(1) << "adjustment: initial orientations and points in "
          << FormatDouble(SecondsSince(init_start)) << " s";

  // Robust pass, rejection, plain pass.
  bool has_ties = false;
  for (const Observation& obs : state->observations) {
    has_ties |= obs.group == ObservationGroup::TIE_IMAGE;
  }
  if (has_ties && state->options.tie_point_loss != LossType::TRIVIAL) {
    // A plain pass first: from direct georeferencing every residual is large
    // and a redescending loss started there can settle a point on its
    // blunder (all other rays down-weighted); from the least-squares
    // solution the robust pass only has the blunders to down-weight.
    if (!SolvePass(state, false, "initial least squares", true))
      return state->summary;
    if (!SolvePass(state, true, "robust", true)) return state->summary;
    RejectTieOutliers(state);
  }
  if (!SolvePass(state, false, "least squares")) return state->summary;

  // Variance component of the tie points (their sigma re-estimated).
  const bool estimate_components =
      (has_ties && state->options.estimate_tie_point_sigma) ||
      state->options.estimate_gnss_imu_sigmas;
  if (estimate_components && !EstimateVarianceComponents(state)) {
    return state->summary;
  }

  // Data snooping; the analysis of the last round is the final one.
  NormalAnalysis analysis;
  bool analysed = false;
  const bool want_analysis =
      state->options.compute_covariance || state->options.data_snooping;
  double covariance_time = 0.0;
  if (state->options.data_snooping &&
      !DataSnooping(state, &analysis, &analysed, &covariance_time)) {
    return state->summary;
  }
  // The tie sigma again on the cleaned block (snooping removes the tails).
  if (estimate_components) {
    const int passes = state->summary.num_passes;
    if (!EstimateVarianceComponents(state)) return state->summary;
    if (state->summary.num_passes != passes) analysed = false;
  }
  if (!analysed && want_analysis) {
    analysis = NormalAnalysis();
    const auto t0 = Clock::now();
    analysed = AnalyseNormals(
        state, &analysis, state->options.compute_point_covariance);
    covariance_time += SecondsSince(t0);
  }
  state->summary.covariance_time_s = covariance_time;
  const auto finish_start = Clock::now();
  Finish(state,
         analysed && state->options.compute_covariance ? &analysis : nullptr,
         result);
  VLOG(1) << "adjustment: results in "
          << FormatDouble(SecondsSince(finish_start)) << " s";
  state->summary.success = state->last_pass_converged;
  if (!state->last_pass_converged) {
    state->summary.message = "the solver did not converge";
  }
  if (state->options.strict && !state->summary.degeneracies.empty()) {
    state->summary.success = false;
    state->summary.message =
        "degenerate (strict): " + state->summary.degeneracies.front();
  }
  state->summary.total_time_s = SecondsSince(start);
  return state->summary;
}

}  // namespace

BundleAdjuster::BundleAdjuster(const BundleAdjustmentOptions& options,
                               const BundleAdjustmentConfig& config)
    : options_(options), config_(config) {
  THROW_CHECK(options_.Check());
}

BundleAdjustmentSummary BundleAdjuster::Solve(
    const Project& project,
    const std::vector<ImageMeasurement>& tie_measurements,
    BundleAdjustmentResult* result,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations) const {
  std::vector<std::string> notes;
  const BundleAdjustmentConfig config = config_.ResolveAuto(project, &notes);
  for (const std::string& note : notes) LOG(INFO) << "adjustment: " << note;
  AdjustmentState state(options_, config, project);
  BundleAdjustmentSummary summary =
      RunAdjustment(&state, tie_measurements, initial_orientations, result);
  summary.notes.insert(summary.notes.begin(), notes.begin(), notes.end());
  return summary;
}

}  // namespace aat
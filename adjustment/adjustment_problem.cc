// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/adjustment_problem.h"

#include "adjustment/adjustment_state.h"
#include "adjustment/cost_functors.h"
#include "adjustment/initial_values.h"
#include "adjustment/reprojection_cost_function.h"
#include "core/logging.h"
#include "core/timer.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <iomanip>
#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_set>

namespace aat {
namespace internal {

namespace {

// The residual block of one active observation (a robust `loss` on tie
// image coordinates; *loss_used set when it is taken).
void AddResidual(AdjustmentState* state,
                 ceres::LossFunction* loss,
                 Observation* observation,
                 bool* loss_used) {
  Observation& obs = *observation;
  ceres::Problem& problem = *state->problem;
  const LeverArm& lever = state->project.lever_arm;
  switch (obs.group) {
    case ObservationGroup::TIE_IMAGE:
    case ObservationGroup::CONTROL_IMAGE: {
      ImageBlock& image = state->images[obs.image];
      const bool use_loss = loss && obs.group == ObservationGroup::TIE_IMAGE;
      *loss_used |= use_loss;
      const Camera& camera = state->cameras[image.camera].certificate;
      if (camera.rolling_shutter_readout_s > 0.0) {
        obs.pass.residual_block = problem.AddResidualBlock(
            RollingShutterReprojectionCostFunctor::Create(
                obs.value.head<2>(),
                obs.pass.sigma[0],
                RollingShutterReprojectionCostFunctor::RowTime(
                    obs.value.head<2>(),
                    camera.HeightMm(),
                    camera.rolling_shutter_readout_s),
                image.velocity),
            use_loss ? loss : nullptr,
            state->cameras[image.camera].params,
            image.center,
            image.rotation,
            state->points[obs.point].xyz,
            image.rate);
        break;
      }
      obs.pass.residual_block = problem.AddResidualBlock(
          new ReprojectionCostFunction(obs.value.head<2>(), obs.pass.sigma[0]),
          use_loss ? loss : nullptr,
          state->cameras[image.camera].params,
          image.center,
          image.rotation,
          state->points[obs.point].xyz);
      break;
    }
    case ObservationGroup::GCP:
      obs.pass.residual_block = problem.AddResidualBlock(
          GcpCostFunctor::Create(obs.value, obs.pass.sigma),
          nullptr,
          state->points[obs.point].xyz);
      break;
    case ObservationGroup::GNSS: {
      ImageBlock& image = state->images[obs.image];
      StripBlock& strip = state->strips[image.strip];
      std::vector<double*> blocks = {image.center,
                                     image.rotation,
                                     state->mounting,
                                     state->lever_arm,
                                     state->gnss_shift,
                                     strip.gnss_shift,
                                     strip.gnss_drift,
                                     state->time_offset};
      obs.pass.residual_block = problem.AddResidualBlock(
          GnssPositionCostFunctor::Create(obs.value,
                                          obs.pass.sigma,
                                          lever.offset_m,
                                          lever.frame,
                                          image.image->time_s - strip.t0_s,
                                          image.velocity),
          nullptr,
          blocks);
      break;
    }
    case ObservationGroup::IMU: {
      ImageBlock& image = state->images[obs.image];
      StripBlock& strip = state->strips[image.strip];
      obs.pass.residual_block = problem.AddResidualBlock(
          ImuAttitudeCostFunctor::Create(obs.value,
                                         obs.pass.sigma,
                                         image.image->gnss_imu.mapping_from_nav,
                                         image.image->time_s - strip.t0_s),
          nullptr,
          image.rotation,
          state->mounting,
          strip.attitude_shift,
          strip.attitude_drift);
      break;
    }
    case ObservationGroup::PRIOR: {
      ceres::CostFunction* cost = nullptr;
      if (obs.joint_prior) {
        auto* joint =
            new ceres::DynamicAutoDiffCostFunction<CorrelatedPriorFunctor, 4>(
                new CorrelatedPriorFunctor(*obs.joint_prior));
        for (int size : obs.prior_block_sizes) joint->AddParameterBlock(size);
        joint->SetNumResiduals(obs.size);
        obs.pass.residual_block =
            problem.AddResidualBlock(joint, nullptr, obs.prior_blocks);
        break;
      }
      if (obs.prior_is_boresight) {
        Eigen::Vector3d sigma;
        for (int i = 0; i < 3; ++i) {
          sigma[i] = obs.prior_weight[i] > 0 ? 1.0 / obs.prior_weight[i] : 1e12;
        }
        cost = BoresightPriorCostFunctor::Create(
            state->project.nominal_body_from_camera, obs.prior_value, sigma);
      } else if (obs.size == 1) {
        cost = ParameterPriorCostFunctor<1>::Create(obs.prior_value,
                                                    obs.prior_weight);
      } else if (obs.size == 3) {
        cost = ParameterPriorCostFunctor<3>::Create(obs.prior_value,
                                                    obs.prior_weight);
      } else {
        cost = ParameterPriorCostFunctor<kNumCameraParams>::Create(
            obs.prior_value, obs.prior_weight);
      }
      obs.pass.residual_block =
          problem.AddResidualBlock(cost, nullptr, obs.prior_block);
      break;
    }
  }
}

// Manifolds (quaternions, the fixed intrinsics) and constant blocks as the
// configuration says; the point blocks listed.
void SetManifoldsAndConstants(AdjustmentState* state) {
  ceres::Problem& problem = *state->problem;
  auto set_constant = [&problem](double* block, bool constant) {
    if (constant && problem.HasParameterBlock(block)) {
      problem.SetParameterBlockConstant(block);
    }
  };
  for (ImageBlock& image : state->images) {
    if (!problem.HasParameterBlock(image.rotation)) continue;
    problem.SetManifold(image.rotation, new ceres::EigenQuaternionManifold);
    set_constant(image.center, image.constant);
    set_constant(image.rotation, image.constant);
    set_constant(
        image.rate,
        image.constant || !state->config.rolling_shutter.IsEstimated());
  }
  if (problem.HasParameterBlock(state->mounting)) {
    problem.SetManifold(state->mounting, new ceres::EigenQuaternionManifold);
  }
  set_constant(state->mounting, !state->config.boresight.IsEstimated());
  set_constant(state->lever_arm, !state->config.lever_arm.IsEstimated());
  set_constant(state->gnss_shift, !state->config.gnss_shift.IsEstimated());
  set_constant(state->time_offset, !state->config.time_offset.IsEstimated());
  for (StripBlock& strip : state->strips) {
    set_constant(strip.gnss_shift,
                 !state->config.strip_gnss_shift.IsEstimated());
    set_constant(strip.gnss_drift,
                 !state->config.strip_gnss_drift.IsEstimated());
    set_constant(strip.attitude_shift,
                 !state->config.strip_attitude_shift.IsEstimated());
    set_constant(strip.attitude_drift,
                 !state->config.strip_attitude_drift.IsEstimated());
  }
  for (CameraBlock& camera : state->cameras) {
    if (!problem.HasParameterBlock(camera.params)) continue;
    if (static_cast<int>(camera.constant_indices.size()) == kNumCameraParams) {
      problem.SetParameterBlockConstant(camera.params);
    } else if (!camera.constant_indices.empty()) {
      problem.SetManifold(
          camera.params,
          new ceres::SubsetManifold(kNumCameraParams, camera.constant_indices));
    }
  }
  state->point_blocks.clear();
  for (PointBlock& point : state->points) {
    if (point.active && problem.HasParameterBlock(point.xyz)) {
      state->point_blocks.insert(point.xyz);
    }
  }
}

}  // namespace

void BuildProblem(AdjustmentState* state, bool robust) {
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  state->problem = std::make_unique<ceres::Problem>(problem_options);
  ceres::LossFunction* loss = nullptr;
  if (robust) {
    const double a = state->options.tie_point_loss_scale;
    if (state->options.tie_point_loss == LossType::HUBER)
      loss = new ceres::HuberLoss(a);
    if (state->options.tie_point_loss == LossType::CAUCHY)
      loss = new ceres::CauchyLoss(a);
  }
  bool loss_used = false;
  for (Observation& obs : state->observations) {
    obs.pass.residual_block = nullptr;
    if (!obs.pass.active ||
        (obs.point >= 0 && !state->points[obs.point].active))
      continue;
    AddResidual(state, loss, &obs, &loss_used);
  }
  if (loss && !loss_used) delete loss;
  SetManifoldsAndConstants(state);
}

bool SolvePass(AdjustmentState* state,
               bool robust,
               const std::string& label,
               bool preliminary) {
  const auto build_start = Clock::now();
  BuildProblem(state, robust);
  const double build_s = SecondsSince(build_start);
  ceres::Solver::Options solver_options = state->options.solver_options;
  if (state->summary.num_passes > 0) {
    // Warm start from the previous pass: close to the solution, where
    // Levenberg-Marquardt with a wide trust region is Gauss-Newton.
    solver_options.initial_trust_region_radius =
        std::max(solver_options.initial_trust_region_radius, 1e8);
  }
  if (preliminary) {
    // A start for the next pass or a search for blunders: the final passes
    // converge tightly from there.
    solver_options.function_tolerance =
        std::max(solver_options.function_tolerance,
                 state->options.preliminary_function_tolerance);
    solver_options.parameter_tolerance =
        std::max(solver_options.parameter_tolerance, 1e-8);
    solver_options.max_num_iterations =
        std::min(solver_options.max_num_iterations, 50);
  }
  solver_options.num_threads =
      state->options.num_threads > 0
          ? state->options.num_threads
          : std::max(1u, std::thread::hardware_concurrency());
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<double*> blocks;
  state->problem->GetParameterBlocks(&blocks);
  // Tie points are eliminated (Schur complement); control points stay with
  // the orientation: their coordinate observations have three rows, and rows
  // of one size (two) on the eliminated blocks let Ceres use its compiled
  // <2, 3, 3> Schur eliminator.
  std::unordered_set<const double*> control_blocks;
  for (const PointBlock& point : state->points) {
    if (point.kind == AdjustedPointKind::CONTROL)
      control_blocks.insert(point.xyz);
  }
  for (double* block : blocks) {
    const bool eliminated = state->point_blocks.count(block) > 0 &&
                            control_blocks.count(block) == 0;
    ordering->AddElementToGroup(block, eliminated ? 0 : 1);
  }
  solver_options.linear_solver_ordering = ordering;
  ceres::Solver::Summary ceres_summary;
  const double ordering_s = SecondsSince(build_start) - build_s;
  const auto start = Clock::now();
  ceres::Solve(solver_options, state->problem.get(), &ceres_summary);
  state->summary.solve_time_s += SecondsSince(start);
  state->summary.num_iterations +=
      static_cast<int>(ceres_summary.iterations.size());
  ++state->summary.num_passes;
  state->summary.initial_cost = ceres_summary.initial_cost;
  state->summary.final_cost = ceres_summary.final_cost;
  state->last_final_cost = ceres_summary.final_cost;
  state->last_pass_converged =
      ceres_summary.termination_type == ceres::CONVERGENCE ||
      ceres_summary.termination_type == ceres::USER_SUCCESS;
  VLOG(1) << "adjustment pass '" << label
          << "': " << ceres_summary.BriefReport() << "; times: build "
          << FormatDouble(build_s) << " s, ordering "
          << FormatDouble(ordering_s) << " s, preprocessor "
          << FormatDouble(ceres_summary.preprocessor_time_in_seconds)
          << " s, minimizer "
          << FormatDouble(ceres_summary.minimizer_time_in_seconds)
          << " s (residuals "
          << FormatDouble(ceres_summary.residual_evaluation_time_in_seconds)
          << " s, jacobians "
          << FormatDouble(ceres_summary.jacobian_evaluation_time_in_seconds)
          << " s, linear solver "
          << FormatDouble(ceres_summary.linear_solver_time_in_seconds)
          << " s), postprocessor "
          << FormatDouble(ceres_summary.postprocessor_time_in_seconds) << " s";
  if (VLOG_IS_ON(1)) {
    std::ostringstream costs;
    for (const ceres::IterationSummary& it : ceres_summary.iterations) {
      costs << " " << std::setprecision(7) << it.cost;
    }
    VLOG(1) << "adjustment pass '" << label << "': cost per iteration"
            << costs.str();
  }
  if (!ceres_summary.IsSolutionUsable()) {
    state->summary.message =
        "solver failed in " + label + ": " + ceres_summary.message;
    return false;
  }
  const auto evaluate_start = Clock::now();
  EvaluateResiduals(state);
  VLOG(1) << "adjustment pass '" << label << "': residuals evaluated in "
          << FormatDouble(SecondsSince(evaluate_start)) << " s";
  return true;
}

void EvaluateResiduals(AdjustmentState* state) {
  for (Observation& obs : state->observations) {
    obs.pass.whitened.setZero();
    obs.pass.has_redundancy = false;
    if (obs.pass.residual_block == nullptr) continue;
    double cost = 0.0;
    std::vector<double> residuals(
        state->problem->GetCostFunctionForResidualBlock(obs.pass.residual_block)
            ->num_residuals());
    state->problem->EvaluateResidualBlock(
        obs.pass.residual_block, false, &cost, residuals.data(), nullptr);
    for (int i = 0; i < std::min(obs.size, 3); ++i)
      obs.pass.whitened[i] = residuals[i];
  }
}

void RejectTieOutliers(AdjustmentState* state) {
  for (Observation& obs : state->observations) {
    if (obs.group != ObservationGroup::TIE_IMAGE ||
        obs.pass.residual_block == nullptr) {
      continue;
    }
    int component = 0;
    const double worst =
        obs.pass.whitened.head<2>().cwiseAbs().maxCoeff(&component);
    if (worst > state->options.tie_point_rejection_threshold) {
      obs.pass.active = false;
      RejectedObservation rejected;
      rejected.group = obs.group;
      rejected.image = state->ObservationImage(obs);
      rejected.point = state->ObservationPoint(obs);
      rejected.component = component;
      rejected.normalized_residual = obs.pass.whitened[component];
      rejected.stage = "robust pass";
      state->summary.rejected.push_back(rejected);
    }
  }
  UpdatePointActivity(state, "robust pass");
}

}  // namespace internal
}  // namespace aat

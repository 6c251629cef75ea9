// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/blunder_detection.h"

#include "adjustment/adjustment_problem.h"
#include "adjustment/adjustment_state.h"
#include "adjustment/initial_values.h"
#include "adjustment/normal_analysis.h"
#include "core/logging.h"
#include "core/timer.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace aat {
namespace internal {

bool EstimateVarianceComponents(AdjustmentState* state) {
  // Automatic tie points only: measured image coordinates of check points
  // entering as tie points keep their stated sigma.
  auto is_automatic_tie = [&](const Observation& obs) {
    return obs.group == ObservationGroup::TIE_IMAGE &&
           state->points[obs.point].kind == AdjustedPointKind::TIE;
  };
  // The groups re-weighted: 0 automatic ties, 1 GNSS, 2 IMU.
  auto group_of = [&](const Observation& obs) {
    if (state->options.estimate_tie_point_sigma && is_automatic_tie(obs))
      return 0;
    if (state->options.estimate_gnss_imu_sigmas) {
      if (obs.group == ObservationGroup::GNSS) return 1;
      if (obs.group == ObservationGroup::IMU) return 2;
    }
    return -1;
  };
  // Fewer redundancy than this in a group: its estimate would be noise.
  constexpr double kMinGroupRedundancy = 3.0;
  for (int iteration = 1;
       iteration <= state->options.max_variance_component_iterations;
       ++iteration) {
    // Degeneracy messages of the intermediate analyses are not kept.
    const auto degeneracies = state->summary.degeneracies;
    const auto warnings = state->summary.warnings;
    NormalAnalysis analysis;
    const bool analysed = AnalyseNormals(state, &analysis, false);
    state->summary.degeneracies = degeneracies;
    state->summary.warnings = warnings;
    if (!analysed) return true;
    double vtpv[3] = {0.0, 0.0, 0.0}, redundancy[3] = {0.0, 0.0, 0.0};
    for (const Observation& obs : state->observations) {
      const int g = group_of(obs);
      if (g < 0 || obs.pass.residual_block == nullptr ||
          !obs.pass.has_redundancy || !obs.pass.active) {
        continue;
      }
      for (int i = 0; i < std::min(obs.size, 3); ++i) {
        vtpv[g] += obs.pass.whitened[i] * obs.pass.whitened[i];
        redundancy[g] += obs.pass.redundancy[i];
      }
    }
    double factor[3] = {1.0, 1.0, 1.0};
    bool changed = false;
    for (int g = 0; g < 3; ++g) {
      if (redundancy[g] < kMinGroupRedundancy) continue;
      factor[g] = std::sqrt(vtpv[g] / redundancy[g]);
      changed |= std::abs(factor[g] - 1.0) >= 0.01;
      VLOG(1) << "variance component " << iteration << ": group " << g
              << " sigma x " << factor[g] << " (redundancy " << redundancy[g]
              << ")";
    }
    ++state->summary.num_variance_component_iterations;
    if (!changed) return true;
    state->summary.tie_sigma_um *= factor[0];
    state->summary.gnss_sigma_factor *= factor[1];
    state->summary.imu_sigma_factor *= factor[2];
    for (Observation& obs : state->observations) {
      const int g = group_of(obs);
      if (g >= 0) obs.pass.sigma *= factor[g];
    }
    if (!SolvePass(
            state, false, "variance component " + std::to_string(iteration)))
      return false;
  }
  return true;
}

int SnoopingRound(AdjustmentState* state, int round) {
  const std::string stage = "data snooping round " + std::to_string(round);
  int rejected = 0;
  auto reject = [&](Observation& obs, int component) {
    obs.pass.active = false;
    RejectedObservation r;
    r.group = obs.group;
    r.image = state->ObservationImage(obs);
    r.point = obs.group == ObservationGroup::GNSS ||
                      obs.group == ObservationGroup::IMU
                  ? std::string()
                  : state->ObservationPoint(obs);
    r.component = component;
    r.normalized_residual = obs.pass.normalized[component];
    r.redundancy_number = obs.pass.redundancy[component];
    r.stage = stage;
    state->summary.rejected.push_back(r);
    ++rejected;
  };
  // The worst of the GCP, GNSS, IMU and GCP-image observations.
  Observation* worst = nullptr;
  int worst_component = 0;
  double worst_value = state->options.snooping_threshold;
  std::unordered_map<int, std::pair<Observation*, int>> worst_tie;  // by point
  for (Observation& obs : state->observations) {
    if (obs.pass.residual_block == nullptr || !obs.pass.has_redundancy)
      continue;
    if (obs.group == ObservationGroup::PRIOR) continue;
    const int n = std::min(obs.size, 3);
    int component = 0;
    const double value =
        obs.pass.normalized.head(n).cwiseAbs().maxCoeff(&component);
    if (obs.group == ObservationGroup::TIE_IMAGE) {
      if (!state->options.snoop_tie_points ||
          value <= state->options.tie_point_snooping_threshold) {
        continue;
      }
      auto it = worst_tie.find(obs.point);
      if (it == worst_tie.end() ||
          value >
              std::abs(it->second.first->pass.normalized[it->second.second])) {
        worst_tie[obs.point] = {&obs, component};
      }
      continue;
    }
    if (value > worst_value) {
      worst_value = value;
      worst = &obs;
      worst_component = component;
    }
  }
  if (worst != nullptr) reject(*worst, worst_component);
  for (auto& [point, entry] : worst_tie) reject(*entry.first, entry.second);
  if (rejected > 0) UpdatePointActivity(state, stage);
  return rejected;
}

bool DataSnooping(AdjustmentState* state,
                  NormalAnalysis* analysis,
                  bool* analysed,
                  double* analysis_time_s) {
  for (int round = 1; round <= state->options.max_snooping_iterations;
       ++round) {
    // Degeneracy messages of the intermediate rounds are not kept.
    const auto degeneracies = state->summary.degeneracies;
    const auto warnings = state->summary.warnings;
    *analysis = NormalAnalysis();
    const auto t0 = Clock::now();
    *analysed = AnalyseNormals(
        state, analysis, state->options.compute_point_covariance);
    *analysis_time_s += SecondsSince(t0);
    if (!*analysed) break;
    const int rejected = SnoopingRound(state, round);
    if (rejected == 0) break;
    state->summary.degeneracies = degeneracies;
    state->summary.warnings = warnings;
    *analysed = false;
    if (!SolvePass(state, false, "snooping round " + std::to_string(round))) {
      return false;
    }
  }
  return true;
}

}  // namespace internal
}  // namespace aat

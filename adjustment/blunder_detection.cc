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
#include <unordered_set>
#include <vector>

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

double NormalizedResidualCorrelationBound(double r1, double r2) {
  if (!(r1 > 0.0) || !(r2 > 0.0)) return 1.0;
  const double q1 = std::max(0.0, 1.0 - r1), q2 = std::max(0.0, 1.0 - r2);
  return std::min(1.0, std::sqrt(q1 * q2 / (r1 * r2)));
}

namespace {

// S^-1 g^T of an observation's rows (its columns scattered to their place).
Eigen::MatrixXd SolveRows(const NormalAnalysis& analysis,
                          const ObservationRows& rows) {
  Eigen::MatrixXd b =
      Eigen::MatrixXd::Zero(analysis.num_other_columns, rows.g.rows());
  for (size_t k = 0; k < rows.columns.size(); ++k)
    b.row(rows.columns[k]) = rows.g.col(k).transpose();
  return SolveReduced(analysis, b);
}

// H_ca (rows of c x rows of a) with x_a = SolveRows(a).
Eigen::MatrixXd HatEntries(const ObservationRows& c,
                           const ObservationRows& a,
                           const Eigen::MatrixXd& x_a) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(c.g.rows(), a.g.rows());
  for (size_t k = 0; k < c.columns.size(); ++k)
    h += c.g.col(k) * x_a.row(c.columns[k]);
  if (c.point >= 0 && c.point == a.point) h += c.jp_npp_inv * a.jp.transpose();
  return h;
}

// A GCP, GNSS, IMU or GCP-image observation above the critical value.
struct Candidate {
  int index = -1;  // in state->observations
  Observation* obs = nullptr;
  int component = 0;
  double value = 0.0;                     // |w| of that component
  const ObservationRows* rows = nullptr;  // of the analysis, if any
  Eigen::MatrixXd x;                      // S^-1 g^T once taken
};

// The most the observations `taken` can have shifted the |w| of
// `candidate`: the sum over their components of |rho| |w|, rho exact where
// both have rows (*exact counts those pairs), else bounded (*bounded); stops
// once candidate.value - shift <= `threshold`.
double MaxShift(const Candidate& candidate,
                const std::vector<Candidate*>& taken,
                double threshold,
                int* exact,
                int* bounded) {
  const double r = candidate.obs->pass.redundancy[candidate.component];
  double shift = 0.0;
  for (const Candidate* other : taken) {
    const ObservationPass& pass = other->obs->pass;
    const int n = std::min(other->obs->size, 3);
    if (candidate.rows != nullptr && other->rows != nullptr) {
      const Eigen::MatrixXd h =
          HatEntries(*candidate.rows, *other->rows, other->x);
      for (int k = 0; k < n; ++k) {
        const double rk = pass.redundancy[k];
        if (!(rk > 0.0) || !(r > 0.0)) continue;
        shift += std::abs(h(candidate.component, k)) / std::sqrt(rk * r) *
                 std::abs(pass.normalized[k]);
      }
      ++*exact;
    } else {
      for (int k = 0; k < n; ++k) {
        shift += NormalizedResidualCorrelationBound(pass.redundancy[k], r) *
                 std::abs(pass.normalized[k]);
      }
      ++*bounded;
    }
    if (candidate.value - shift <= threshold) break;
  }
  return shift;
}

}  // namespace

Eigen::MatrixXd HatMatrixBlock(const NormalAnalysis& analysis, int c, int a) {
  const auto rows_c = analysis.candidate_rows.find(c);
  const auto rows_a = analysis.candidate_rows.find(a);
  THROW_CHECK(rows_c != analysis.candidate_rows.end() &&
              rows_a != analysis.candidate_rows.end());
  return HatEntries(
      rows_c->second, rows_a->second, SolveRows(analysis, rows_a->second));
}

int SnoopingRound(AdjustmentState* state,
                  const NormalAnalysis& analysis,
                  int round) {
  const BundleAdjustmentOptions& options = state->options;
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
  // GCP, GNSS, IMU and GCP-image observations above the critical value.
  std::vector<Candidate> candidates;
  std::unordered_map<int, std::pair<Observation*, int>> worst_tie;  // by point
  for (size_t index = 0; index < state->observations.size(); ++index) {
    Observation& obs = state->observations[index];
    if (obs.pass.residual_block == nullptr || !obs.pass.has_redundancy)
      continue;
    if (obs.group == ObservationGroup::PRIOR) continue;
    const int n = std::min(obs.size, 3);
    int component = 0;
    const double value =
        obs.pass.normalized.head(n).cwiseAbs().maxCoeff(&component);
    if (obs.group == ObservationGroup::TIE_IMAGE) {
      if (!options.snoop_tie_points ||
          value <= options.tie_point_snooping_threshold) {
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
    if (value > options.snooping_threshold) {
      Candidate candidate;
      candidate.index = static_cast<int>(index);
      candidate.obs = &obs;
      candidate.component = component;
      candidate.value = value;
      const auto rows = analysis.candidate_rows.find(candidate.index);
      if (rows != analysis.candidate_rows.end()) candidate.rows = &rows->second;
      candidates.push_back(std::move(candidate));
    }
  }
  // The strongest first; equal ones in observation order.
  std::stable_sort(
      candidates.begin(),
      candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.value > b.value; });
  std::vector<Candidate*> taken;
  // Images and points of the observations taken: removing two observations
  // of one point or one image together can leave it undetermined (a GCP's
  // coordinates and its only ray), which the correlations, computed with
  // both present, cannot show; such a candidate waits for the next round.
  std::unordered_set<int> taken_images, taken_points;
  int exact = 0, bounded = 0, deferred = 0;
  for (Candidate& candidate : candidates) {
    if (!taken.empty() && !options.snoop_several_per_round) break;
    const Observation& obs = *candidate.obs;
    if ((obs.image >= 0 && taken_images.count(obs.image)) ||
        (obs.point >= 0 && taken_points.count(obs.point))) {
      ++deferred;
      continue;
    }
    const double shift = MaxShift(
        candidate, taken, options.snooping_threshold, &exact, &bounded);
    if (candidate.value - shift <= options.snooping_threshold) continue;
    if (candidate.rows != nullptr) {
      // For the candidates after it (rows exist only when several are
      // taken per round).
      candidate.x = SolveRows(analysis, *candidate.rows);
    }
    taken.push_back(&candidate);
    if (obs.image >= 0) taken_images.insert(obs.image);
    if (obs.point >= 0) taken_points.insert(obs.point);
    reject(*candidate.obs, candidate.component);
  }
  const int others = rejected;
  for (auto& [point, entry] : worst_tie) reject(*entry.first, entry.second);
  VLOG(1) << stage << ": " << others << " of " << candidates.size()
          << " GCP / GNSS / IMU / GCP-image candidates rejected (" << exact
          << " correlations exact, " << bounded << " bounded, " << deferred
          << " sharing an image or point with one taken), " << rejected - others
          << " tie observations";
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
    const int rejected = SnoopingRound(state, *analysis, round);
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

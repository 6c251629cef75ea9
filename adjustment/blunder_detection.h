// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Blunder detection and variance components (internal; adjustment_state.h).

#include "adjustment/adjustment_state.h"

namespace aat {
namespace internal {

// The largest |rho| two normalised residuals with redundancy numbers r1 and
// r2 can have, whatever the block: in whitened units the residuals are
// v = (I - H) e with the hat matrix H = J N^-1 J', a symmetric projection;
// so is I - H, hence |H_12| <= sqrt(H_11 H_22) = sqrt((1 - r1)(1 - r2)),
// and rho_12 = -H_12 / sqrt(r1 r2). 1 where either r is not positive.
double NormalizedResidualCorrelationBound(double r1, double r2);

// The hat-matrix entries H_ca = g_c S^-1 g_a^T (+ the shared point's part),
// rows of observation c x rows of observation a, from the analysis'
// candidate rows of both (THROW_CHECK that it has them).
Eigen::MatrixXd HatMatrixBlock(const NormalAnalysis& analysis, int c, int a);

// One round of Baarda's data snooping on `analysis` (the last one, of the
// current solution): the worst GCP / GNSS / IMU / GCP-image observation
// above options.snooping_threshold is rejected and, with
// options.snoop_several_per_round, every further one (in the order of |w|)
// whose |w| minus the most the ones already rejected in this round can have
// shifted it (sum over their components of |rho| |w|) is still above the
// threshold and it shares no image and no object point with them; rho is
// the correlation of the two normalised residuals, exact from the analysis'
// candidate rows (H_ac / sqrt(r_a r_c)), else its bound
// (NormalizedResidualCorrelationBound). With options.snoop_tie_points, the
// worst tie observation of each point above its threshold too. Returns how
// many.
int SnoopingRound(AdjustmentState* state,
                  const NormalAnalysis& analysis,
                  int round);

// Rounds of data snooping (SnoopingRound, re-solving after each) until no
// observation is rejected or options.max_snooping_iterations; `analysis` is
// the last round's (*analysed: valid for the current solution), its time
// added to *analysis_time_s. False if a pass failed.
bool DataSnooping(AdjustmentState* state,
                  NormalAnalysis* analysis,
                  bool* analysed,
                  double* analysis_time_s);

// Variance component estimation of the tie sigma (and, if asked, of the GNSS
// and IMU sigma), re-solving until the factors settle; false if a pass
// failed.
bool EstimateVarianceComponents(AdjustmentState* state);

}  // namespace internal
}  // namespace aat

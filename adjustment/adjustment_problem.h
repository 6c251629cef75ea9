// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The Ceres problem of the adjustment and its solver passes (internal;
// adjustment_state.h).

#include "adjustment/adjustment_state.h"

#include <string>

namespace aat {
namespace internal {

// A new problem of the active observations of active points (a robust loss
// on the tie points if `robust`), with manifolds and constant blocks as the
// configuration says.
void BuildProblem(AdjustmentState* state, bool robust);

// Builds and solves one pass, then evaluates the residuals; false (with
// summary.message) when the solution is unusable. `preliminary`: looser
// tolerances (the initial and the robust pass).
bool SolvePass(AdjustmentState* state,
               bool robust,
               const std::string& label,
               bool preliminary = false);

// Observation::whitened of every observation in the problem.
void EvaluateResiduals(AdjustmentState* state);

// Rejects tie observations whose standardised residual exceeds
// options.tie_point_rejection_threshold (after the robust pass).
void RejectTieOutliers(AdjustmentState* state);

}  // namespace internal
}  // namespace aat

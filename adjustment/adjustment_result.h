// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The summary and the adjusted block of an adjustment (internal;
// adjustment_state.h).

#include "adjustment/adjustment_state.h"

namespace aat {
namespace internal {

// Counts, sigma0, residual statistics, the calibration with its sigma and
// correlations (from `analysis`, null: no covariance), and, if `result`,
// the adjusted images, points and check-point predictions.
void Finish(AdjustmentState* state,
            const NormalAnalysis* analysis,
            BundleAdjustmentResult* result);

}  // namespace internal
}  // namespace aat

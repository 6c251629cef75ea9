// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Blunder detection and variance components (internal; adjustment_state.h).

#include "adjustment/adjustment_state.h"

namespace aat {
namespace internal {

// One round of Baarda's data snooping on the last analysis: the worst GCP /
// GNSS / IMU / GCP-image observation above options.snooping_threshold and
// (options.snoop_tie_points) the worst tie observation of each point above
// its threshold are rejected; returns how many.
int SnoopingRound(AdjustmentState* state, int round);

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

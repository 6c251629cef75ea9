// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Analysis of the normal equations at the solution (internal;
// adjustment_state.h): the reduced normal matrix (points eliminated), its
// inverse (sparse on the pattern of its Cholesky factor or dense; rank
// deficiencies named), redundancy numbers and normalised residuals of every
// observation, point and check-point covariances.

#include "adjustment/adjustment_state.h"

namespace aat {
namespace internal {

// Fills `analysis`; sets Observation::redundancy, normalized, has_redundancy,
// the point covariances (all if `want_point_covariance`, else control
// points only) and the check points' intersections and covariances. False
// when there is nothing to analyse or the matrix is singular and too large
// to name its null space.
bool AnalyseNormals(AdjustmentState* state,
                    NormalAnalysis* analysis,
                    bool want_point_covariance);

}  // namespace internal
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The adjustment state built from the project (internal; adjustment_state.h):
// parameter blocks at their a-priori values, the observations with the one
// rule that resolves their sigma (an option's override, else the
// observation's own sigma where BundleAdjustmentOptions::
// use_observation_sigmas, else the project's stochastic model), and the
// priors of the calibration groups in PRIOR mode.

#include "adjustment/adjustment_state.h"

#include <map>
#include <set>
#include <utility>
#include <vector>

namespace aat {
namespace internal {

// Fills `state` from its project: cameras, strips, images (with the caller's
// initial orientations), control and tie points, image / GCP / GNSS / IMU
// observations and the priors (AddPriors). False, with summary.message set,
// when an image has neither GNSS/IMU nor an initial orientation.
bool BuildState(
    AdjustmentState* state,
    const std::vector<ImageMeasurement>& tie_measurements,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations);

// The PRIOR observations of the groups in PRIOR mode (the joint
// calibration prior first).
void AddPriors(AdjustmentState* state);

// The joint prior of config.calibration_prior; `covered` receives the
// (block, component) pairs it constrains.
void AddJointCalibrationPrior(AdjustmentState* state,
                              std::set<std::pair<const double*, int>>* covered);

}  // namespace internal
}  // namespace aat

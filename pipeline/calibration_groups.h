// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The --calibration argument of `aat adjust` and `aat run`, read by one
// parser for both: a named set (0, 6, 9, auto;
// BundleAdjustmentConfig::FromCalibrationSet) or a calibration-groups YAML
// file (docs/project-file.md):
//
//   set: "9"                         # optional base set (0, 6, 9, auto); default 0
//   boresight: free                  # a group: free | fixed | prior
//   principal_point: {mode: prior, sigma: [0.005]}   # sigma in group units
//   use_gnss: true                   # observation groups, default true
//   use_imu: true
//
// Group keys: boresight (rad), gnss_shift (m), lever_arm (m), time_offset
// (s), camera_constant (mm), principal_point (mm), radial_distortion,
// decentring_distortion, strip_gnss_shift (m), strip_gnss_drift (m/s),
// strip_attitude_shift (rad), strip_attitude_drift (rad/s), rolling_shutter
// (rad/s).

#include "adjustment/bundle_adjuster.h"

#include <string>

namespace aat {

// Throws std::invalid_argument naming the file and the key for an unknown
// set, key or mode, a malformed value, a YAML syntax error or a missing
// file. The control-point selection is left to the caller.
BundleAdjustmentConfig CalibrationConfig(const std::string& calibration);

}  // namespace aat

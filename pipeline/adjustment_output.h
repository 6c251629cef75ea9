// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Report files of an integrated adjustment, shared by `aat adjust` (its
// output folder) and `aat run` (DIR/adjustment/):
//
//   adjustment.json          summary (sigma0, redundancy, times), residual
//                            groups, per-image GNSS/IMU residuals, the
//                            calibration with sigma, correlations,
//                            degeneracies, rejected observations
//   gnss_imu_residuals.csv   one row per image with a GNSS or IMU
//                            observation (columns below)
//
// Residuals are predicted minus observed, as in the cost functors
// (adjustment/cost_functors.h): GNSS along the mapping-frame axes in m
// (X east, Y north, Z up), IMU roll, pitch, yaw in the project's angle unit.

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"
#include "evaluation/plausibility.h"
#include "io/json_writer.h"

#include <optional>
#include <set>
#include <string>
#include <vector>

namespace aat {

// The control points a `--control` value selects in `project`: "all" ->
// std::nullopt (every CONTROL point), "none" -> the empty set, else the
// comma-separated names, each trimmed of blanks at its ends as the project
// readers trim theirs (empty names skipped). Throws std::runtime_error
// naming the flag for a name that is no ground point of the project or a
// check point (which never enters an adjustment). Shared by adjust, run and
// evaluate, which check it before any work is done.
std::optional<std::set<std::string>> ControlPointSelection(
    const std::string& control, const Project& project);

// The estimated calibration parameters as a JSON array of {name, unit,
// value, a_priori, sigma, estimated (sigma > 0)}: the "calibration" of
// adjustment.json and of each adjusted column of report.json.
void WriteCalibrationEstimates(
    const std::vector<CalibrationParameterEstimate>& estimates,
    JsonWriter* json);

// What the report says about how the adjustment was asked for.
struct AdjustmentRequestInfo {
  std::string project_path;
  std::string calibration_set;  // "0", "6", "9", "auto" or a file
  std::string control;          // "all", "none" or names
};

// adjustment.json. `tie_names[id - 1]` names tie point `id` in the list of
// rejected observations (ids beyond it are written as "tie <id>").
// `plausibility` (evaluation/plausibility.h) is written as
// "plausibility_warnings" and, when not empty, `plausibility_failure` (the
// reason --strict failed) as "plausibility_failure".
std::string AdjustmentJson(
    const AdjustmentRequestInfo& request,
    const Project& project,
    const BundleAdjustmentSummary& summary,
    const std::vector<std::string>& tie_names,
    const std::vector<PlausibilityWarning>& plausibility = {},
    const std::string& plausibility_failure = "");

// gnss_imu_residuals.csv, one row per summary.image_residuals entry:
//   image, strip,
//   vX, vY, vZ, v_norm            GNSS residual, m (empty without GNSS or
//                                 when rejected)
//   wX, wY, wZ                    its normalised residuals (Baarda's w)
//   v_roll, v_pitch, v_yaw        IMU residual, angle unit of the project
//   w_roll, w_pitch, w_yaw
// A comment line first names the frame and units.
std::string GnssImuResidualsCsv(const Project& project,
                                const BundleAdjustmentSummary& summary);

// Writes `dir`/orientation.csv (EO with sigma) and `dir`/calibration.yaml
// (the adjusted calibration with the sigmas of its estimated parameters, in
// the project's angle unit, and their correlations when the covariance was
// computed); `dir` is created if missing.
void WriteOrientationAndCalibration(const std::string& dir,
                                    const Project& project,
                                    const BundleAdjustmentSummary& summary,
                                    const BundleAdjustmentResult& result);

// Writes both files into `dir` (created if missing), each atomically.
void WriteAdjustmentReports(
    const std::string& dir,
    const AdjustmentRequestInfo& request,
    const Project& project,
    const BundleAdjustmentSummary& summary,
    const std::vector<std::string>& tie_names,
    const std::vector<PlausibilityWarning>& plausibility = {},
    const std::string& plausibility_failure = "");

}  // namespace aat

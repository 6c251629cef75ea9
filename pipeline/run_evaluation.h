// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The evaluation of `aat evaluate` as a callable (implemented in
// evaluate_command.cc), so that `aat run` writes the same report.json /
// report.html: direct sensor orientation (DSO) under the project's
// calibration versus the integrated sensor orientation (ISO) at the check
// points, stereo-model y-parallaxes, calibration versus truth.

#include <Eigen/Core>
#include <iosfwd>
#include <string>

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"

namespace aat {

struct EvaluationRequest {
  // Written into the report only (the project is passed in loaded).
  std::string project_path;
  std::string calibration_path;
  // ISO when no precomputed adjustment is given: "0" holds the project's
  // calibration, "6" or "9" re-estimates that set.
  std::string iso_calibration = "0";
  // ISO control points: none, all or comma-separated names.
  std::string control = "none";
  bool strict = false;
  // Also report.html (scripts/make_report.py).
  bool write_html = true;
};

// An integrated adjustment computed elsewhere (by `aat run`) that the report
// uses as its ISO instead of adjusting again. Check points must have entered
// as tie points (non_control_points_as_tie_points).
struct PrecomputedIso {
  const BundleAdjustmentSummary* summary = nullptr;
  const BundleAdjustmentResult* result = nullptr;
  std::string calibration_set;
  std::string control;
};

// Headline figures of a report.
struct EvaluationHeadline {
  std::string report_json;
  std::string report_html;  // "" when not written
  int num_dso_check_points = 0;
  Eigen::Vector3d dso_icp_rms_m = Eigen::Vector3d::Zero();
  int num_iso_check_points = 0;
  Eigen::Vector3d iso_icp_rms_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d iso_icp_predicted_rms_m = Eigen::Vector3d::Zero();
  double iso_sigma0_um = 0.0;
};

// Evaluates `project` (its calibration is the one under evaluation; its
// tie_measurements are the tie points) and writes out_dir/report.json (and
// report.html); prints the summary lines to `out`. Throws when the ISO
// adjustment fails.
EvaluationHeadline RunEvaluation(const Project& project,
                                 const EvaluationRequest& request,
                                 const std::string& out_dir,
                                 std::ostream& out,
                                 const PrecomputedIso* iso_input = nullptr);

}  // namespace aat

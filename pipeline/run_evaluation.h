// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The evaluation of `aat evaluate` as a callable, so that `aat run` writes
// the same report.json / report.html: direct sensor orientation (DSO) under the project's
// calibration versus the integrated sensor orientation (ISO) at the check
// points, stereo-model y-parallaxes, calibration versus truth.

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"
#include "evaluation/plausibility.h"

#include <Eigen/Core>

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace aat {

struct EvaluationRequest {
  // Written into the report only (the project is passed in loaded).
  std::string project_path;
  std::string calibration_path;
  // ISO when no precomputed adjustment is given: "0" holds the project's
  // calibration, "6" or "9" re-estimates that set.
  std::string iso_calibration = "0";
  // Control points of the "AAT with n GCPs" column: all, none (no such
  // column) or comma-separated names. The ISO column never uses any.
  std::string control = "all";
  bool strict = false;
  // Also report.html (scripts/make_report.py).
  bool write_html = true;
};

// An integrated adjustment computed elsewhere (by `aat run`) that the report
// uses instead of adjusting again: as its ISO column when it used no control
// points, else as the "AAT with n GCPs" column, and then (when `config` and
// `options` are given) the ISO column is the same adjustment without control
// points. Check points never enter either.
struct PrecomputedIso {
  const BundleAdjustmentSummary* summary = nullptr;
  const BundleAdjustmentResult* result = nullptr;
  std::string calibration_set;
  std::string control;
  const BundleAdjustmentConfig* config = nullptr;
  const BundleAdjustmentOptions* options = nullptr;
  const std::map<ImageId, ExteriorOrientation>* initial_orientations = nullptr;
  // The GNSS/IMU priors (direct georeferencing as read) the plausibility
  // checks compare the attitudes with (evaluation/plausibility.h); unset:
  // PriorExteriorOrientations(project).
  const std::map<ImageId, ExteriorOrientation>* prior_orientations = nullptr;
};

// Headline figures of a report.
struct EvaluationHeadline {
  std::string report_json;
  std::string report_html;  // "" when not written
  std::string geopackage;   // the GIS layers (pipeline/geopackage.h)
  int num_dso_check_points = 0;
  Eigen::Vector3d dso_icp_rms_m = Eigen::Vector3d::Zero();
  int num_iso_check_points = 0;
  Eigen::Vector3d iso_icp_rms_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d iso_icp_predicted_rms_m = Eigen::Vector3d::Zero();
  double iso_sigma0_um = 0.0;
  std::string iso_label;  // "ISO (no GCPs)" or "AAT with n GCPs"
  // The AAT column, when control points were used (else 0 points).
  std::string aat_label;
  int num_aat_check_points = 0;
  Eigen::Vector3d aat_icp_rms_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d aat_icp_predicted_rms_m = Eigen::Vector3d::Zero();
  // Plausibility of every adjustment of the report (evaluation/
  // plausibility.h), each message prefixed with the adjustment's label
  // ("ISO (no GCPs): ..."); report.json has them as plausibility_warnings.
  std::vector<PlausibilityWarning> plausibility;
};

// Evaluates `project` (its calibration is the one under evaluation; its
// tie_measurements are the tie points) and writes out_dir/report.json (and
// report.html); prints the summary lines to `out`. Throws when the ISO
// adjustment fails. Plausibility warnings never throw here (the caller
// decides what --strict makes of EvaluationHeadline::plausibility).
EvaluationHeadline RunEvaluation(const Project& project,
                                 const EvaluationRequest& request,
                                 const std::string& out_dir,
                                 std::ostream& out,
                                 const PrecomputedIso* iso_input = nullptr);

// `aat evaluate`: loads request.project_path (its calibration replaced by
// request.calibration_path when given), runs RunEvaluation into `out_dir`
// with the summary lines to `out` and logs the plausibility warnings to
// `warnings`. With request.strict a warning throws once the report is
// written.
EvaluationHeadline EvaluateProject(const EvaluationRequest& request,
                                   const std::string& out_dir,
                                   std::ostream& out,
                                   std::ostream& warnings);

}  // namespace aat

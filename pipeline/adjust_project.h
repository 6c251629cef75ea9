// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// `aat adjust` (pipeline/adjust_command.cc maps its flags): the integrated
// bundle adjustment of a project (adjustment/bundle_adjuster.h) and its
// output folder.
//
// Tie points: `tie_points_path`, else the project's `tie_points` file, else
// tie_measurements.csv beside project.yaml when it exists (columns image,
// point, col, row, optional sigma_px; io/tie_measurements_io.h), else the
// project's tie measurements.
//
// Outputs in out_dir (each written atomically): orientation.csv (with
// sigma), calibration.yaml (with sigma and correlations), points.csv and
// points.ply (adjusted object points), adjustment.json and
// gnss_imu_residuals.csv (pipeline/adjustment_output.h).

#include "adjustment/bundle_adjuster.h"

#include <iosfwd>
#include <string>

namespace aat {

struct AdjustProjectRequest {
  std::string project_path;
  std::string out_dir;
  // Free calibration groups: a named set or a groups file
  // (pipeline/calibration_groups.h).
  std::string calibration = "9";
  // Control points: all, none or names (ControlPointSelection).
  std::string control = "all";
  // Intersect the image measurements of check points (and deselected GCPs)
  // as tie points.
  bool check_points_as_tie_points = false;
  std::string tie_points_path;
  // With options.strict a plausibility warning (evaluation/plausibility.h)
  // fails too.
  BundleAdjustmentOptions options;
};

// Adjusts the project and writes the outputs; the adjustment's summary goes
// to `out`, the plausibility warnings to `warning_log`. Bad input throws
// (InputError); a failed adjustment, or with options.strict a plausibility
// warning, throws std::runtime_error once every output is written.
void AdjustProject(const AdjustProjectRequest& request,
                   std::ostream& out,
                   std::ostream& warning_log);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// `aat adjust`: the integrated bundle adjustment (issue 4; adjustment/
// bundle_adjuster.h, pipeline/adjust_project.h). The flags become an
// AdjustProjectRequest (BundleAdjustmentOptions, the calibration groups and
// control points) here and nowhere else.
//
//   aat adjust project.yaml [--calibration 6|9|auto|FILE] [--control all|none|ID,ID]
//              [--strict] [--tie-points FILE] --out DIR
//
// --calibration FILE is a YAML file selecting the free parameter groups:
//
//   set: "9"                         # optional base: a named set (0, 6, 9, auto)
//   boresight: free                  # free | fixed | prior
//   principal_point: {mode: prior, sigma: [0.005]}   # sigma in group units
//   strip_gnss_drift: free
//   use_gnss: true                   # observation groups
//   use_imu: true
//
// Group keys: boresight (rad), gnss_shift (m), lever_arm (m), time_offset (s),
// camera_constant (mm), principal_point (mm), radial_distortion,
// decentring_distortion, strip_gnss_shift (m), strip_gnss_drift (m/s),
// strip_attitude_shift (rad), strip_attitude_drift (rad/s).
//
// Tie points: --tie-points FILE, else the project's `tie_points` file, else
// `tie_measurements.csv` beside project.yaml when it exists (columns image,
// point, col, row, optional sigma_px; docs/project-file.md).
//
// Outputs in DIR (each written atomically): orientation.csv (with sigma),
// calibration.yaml (with sigma and correlations), points.csv and points.ply
// (adjusted object points), adjustment.json (summary, residual groups,
// per-image GNSS/IMU residuals, calibration, degeneracies, rejected
// observations) and gnss_imu_residuals.csv (pipeline/adjustment_output.h).

#include "pipeline/adjust_project.h"
#include "pipeline/commands.h"

#include <iostream>
#include <memory>
#include <string>

namespace aat {
namespace {

struct AdjustArgs {
  AdjustProjectRequest request;
  bool no_snooping = false;
  bool estimate_tie_sigma = false;
  double snooping_threshold = 3.29;
  int threads = 0;
};

}  // namespace

void AddAdjustCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "adjust",
      "Integrated bundle adjustment: image coordinates, GCPs, GNSS/IMU and "
      "system self-calibration with precision and blunder detection");
  auto args = std::make_shared<AdjustArgs>();
  AdjustProjectRequest& request = args->request;
  cmd->add_option("project", request.project_path, "project.yaml")->required();
  cmd->add_option("--out", request.out_dir, "Output folder")->required();
  cmd->add_option("--calibration",
                  request.calibration,
                  "Free calibration parameters: 0, 6 (boresight + GNSS shift), "
                  "9 (6 + dc, dx0, dy0), auto (what the block determines: "
                  "adjustment/bundle_adjuster.h) or a YAML file of parameter "
                  "groups")
      ->capture_default_str();
  cmd->add_option("--control",
                  request.control,
                  "Control points: all, none or comma-separated names of "
                  "control points (a check point is refused)")
      ->capture_default_str();
  cmd->add_option("--tie-points",
                  request.tie_points_path,
                  "Tie measurements CSV (image, point, col, row); default: the "
                  "project's, else tie_measurements.csv beside project.yaml");
  cmd->add_flag("--strict",
                request.options.strict,
                "Treat a degenerate block (no datum, rank deficiency, |rho| > "
                "0.95 between calibration parameters) or a plausibility "
                "warning (evaluation/plausibility.h) as an error");
  cmd->add_flag("--check-points-as-tie-points",
                request.check_points_as_tie_points,
                "Intersect the image measurements of check points (and "
                "deselected GCPs) as tie points");
  cmd->add_flag("--estimate-tie-sigma",
                args->estimate_tie_sigma,
                "Estimate the sigma of the tie-point image coordinates "
                "(variance component) instead of using the project's image "
                "sigma for them");
  cmd->add_flag("--no-snooping",
                args->no_snooping,
                "Skip Baarda's data snooping of GCP/GNSS/IMU observations");
  cmd->add_option("--snooping-threshold",
                  args->snooping_threshold,
                  "Critical value of the normalised residual")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Solver threads (0: all cores)")
      ->capture_default_str();
  cmd->callback([args]() {
    BundleAdjustmentOptions& options = args->request.options;
    options.data_snooping = !args->no_snooping;
    options.estimate_tie_point_sigma = args->estimate_tie_sigma;
    options.snooping_threshold = args->snooping_threshold;
    options.num_threads = args->threads;
    options.compute_point_covariance = true;
    AdjustProject(args->request, std::cout, std::cerr);
  });
}

}  // namespace aat

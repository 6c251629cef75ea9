// SPDX-License-Identifier: BSD-3-Clause
// `aat adjust`: the integrated bundle adjustment (issue 4; adjustment/
// bundle_adjuster.h). The flags become BundleAdjustmentOptions/Config here and
// nowhere else.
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

#include "adjustment/bundle_adjuster.h"
#include "core/atomic_file.h"
#include "core/logging.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "matching/pairs.h"
#include "pipeline/adjustment_output.h"
#include "pipeline/calibration_groups.h"
#include "pipeline/commands.h"
#include "pipeline/plausibility_output.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;

struct AdjustArgs {
  std::string project_path;
  std::string out_dir;
  std::string calibration = "9";
  std::string control = "all";
  std::string tie_points_path;
  bool strict = false;
  bool check_points_as_tie_points = false;
  bool no_snooping = false;
  bool estimate_tie_sigma = false;
  double snooping_threshold = 3.29;
  int threads = 0;
};

BundleAdjustmentConfig ConfigFromArgs(const AdjustArgs& args) {
  // The set or groups file (pipeline/calibration_groups.h, shared with `aat
  // run`).
  std::optional<BundleAdjustmentConfig> config =
      CalibrationConfig(args.calibration);
  config->control_points = ControlPointSelection(args.control);
  config->non_control_points_as_tie_points = args.check_points_as_tie_points;
  return *config;
}

// Reads tie_measurements.csv (image, point, col, row[, sigma_px]); tie point
// names get ids 1, 2, ... in order of appearance (`names[id - 1]`).
std::vector<ImageMeasurement> ReadTieMeasurements(
    const std::string& path,
    const Project& project,
    std::vector<std::string>* names) {
  const CsvTable table =
      CsvTable::Read(path, {"image", "point", "col", "row", "sigma_px"});
  std::map<std::string, PointId> ids;
  std::vector<ImageMeasurement> measurements;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    const std::string image_name = table.GetString(r, "image");
    const Image* image = project.FindImage(image_name);
    if (image == nullptr) table.Fail(r, "image", "unknown image " + image_name);
    const std::string point = table.GetString(r, "point");
    auto it = ids.find(point);
    if (it == ids.end()) {
      it = ids.emplace(point, static_cast<PointId>(names->size() + 1)).first;
      names->push_back(point);
    }
    const Camera& camera = project.CameraOf(*image);
    ImageMeasurement m;
    m.image_id = image->image_id;
    m.point_id = it->second;
    m.xy_mm = camera.ImageFromPixel(
        Eigen::Vector2d(table.GetDouble(r, "col"), table.GetDouble(r, "row")));
    const std::optional<double> sigma_px =
        table.GetOptionalDouble(r, "sigma_px");
    if (sigma_px) m.sigma_mm = *sigma_px * camera.pixel_pitch_mm;
    measurements.push_back(m);
  }
  return measurements;
}

const char* KindName(AdjustedPointKind kind) {
  switch (kind) {
    case AdjustedPointKind::TIE:
      return "tie";
    case AdjustedPointKind::CONTROL:
      return "control";
    case AdjustedPointKind::CHECK_AS_TIE:
      return "check";
  }
  return "?";
}

std::string PointName(const AdjustedPoint& point,
                      const std::vector<std::string>& tie_names) {
  if (point.kind != AdjustedPointKind::TIE) return point.name;
  if (point.point_id >= 1 && point.point_id <= tie_names.size()) {
    return tie_names[point.point_id - 1];
  }
  return "T" + std::to_string(point.point_id);
}

std::string Number(double value) { return FormatDouble(value); }

std::string PointsCsv(const Project& project,
                      const BundleAdjustmentResult& result,
                      const std::vector<std::string>& tie_names) {
  std::string out =
      "point,kind,X,Y,Z,X_m,Y_m,Z_m,sigma_X,sigma_Y,sigma_Z,rays\n";
  for (const AdjustedPoint& p : result.points) {
    const Eigen::Vector3d crs =
        project.frame ? project.frame->CrsFromMapping(p.position_in_mapping)
                      : p.position_in_mapping;
    out += QuoteCsvField(PointName(p, tie_names)) + "," + KindName(p.kind);
    for (int i = 0; i < 3; ++i) out += "," + Number(crs[i]);
    for (int i = 0; i < 3; ++i) out += "," + Number(p.position_in_mapping[i]);
    for (int i = 0; i < 3; ++i) {
      out += ",";
      if (p.covariance) out += Number(std::sqrt((*p.covariance)(i, i)));
    }
    out += "," + std::to_string(p.num_rays) + "\n";
  }
  return out;
}

// ASCII PLY of the adjusted points in the mapping frame; control points red,
// check points blue, tie points grey.
std::string PointsPly(const BundleAdjustmentResult& result) {
  std::string out =
      "ply\nformat ascii 1.0\ncomment aat adjusted points, mapping frame m\n";
  out += "element vertex " + std::to_string(result.points.size()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "end_header\n";
  for (const AdjustedPoint& p : result.points) {
    const Eigen::Vector3d& x = p.position_in_mapping;
    out += Number(x.x()) + " " + Number(x.y()) + " " + Number(x.z());
    out += p.kind == AdjustedPointKind::CONTROL        ? " 255 0 0\n"
           : p.kind == AdjustedPointKind::CHECK_AS_TIE ? " 0 0 255\n"
                                                       : " 160 160 160\n";
  }
  return out;
}

void RunAdjust(const AdjustArgs& args) {
  const Project project = LoadProject(args.project_path);
  const BundleAdjustmentConfig config = ConfigFromArgs(args);
  BundleAdjustmentOptions options;
  options.strict = args.strict;
  options.data_snooping = !args.no_snooping;
  options.estimate_tie_point_sigma = args.estimate_tie_sigma;
  options.snooping_threshold = args.snooping_threshold;
  options.num_threads = args.threads;
  options.compute_point_covariance = true;

  // Tie points: --tie-points, else the project's `tie_points` file, else
  // tie_measurements.csv beside project.yaml. The file is read here (rather
  // than taken from project.tie_measurements) to keep the point names; ids are
  // given in order of first appearance, as io does.
  std::vector<std::string> tie_names;
  std::vector<ImageMeasurement> ties = project.tie_measurements;
  std::string tie_path = args.tie_points_path;
  if (tie_path.empty()) tie_path = project.tie_points_path;
  if (tie_path.empty()) {
    const fs::path beside = fs::path(project.base_dir) / "tie_measurements.csv";
    if (fs::exists(beside)) tie_path = beside.string();
  }
  if (!tie_path.empty())
    ties = ReadTieMeasurements(tie_path, project, &tie_names);

  const BundleAdjuster adjuster(options, config);
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      adjuster.Solve(project, ties, &result);
  std::cout << summary.BriefReport();
  // Plausibility (evaluation/plausibility.h) against the priors the adjuster
  // started from (direct georeferencing); with --strict a warning fails the
  // command once every output is written.
  const std::vector<PlausibilityWarning> warnings = CheckPlausibility(
      project, ties, summary, result, PriorExteriorOrientations(project));
  LogPlausibility(warnings, std::cerr);
  const std::optional<std::string> failure =
      args.strict ? StrictPlausibilityFailure(warnings) : std::nullopt;

  // Everything is computed before the output folder is touched.
  fs::create_directories(args.out_dir);
  const std::string dir = args.out_dir + "/";
  WriteAdjustmentReports(args.out_dir,
                         {args.project_path, args.calibration, args.control},
                         project,
                         summary,
                         tie_names,
                         warnings,
                         failure.value_or(""));
  if (!result.images.empty()) {
    WriteOrientationAndCalibration(args.out_dir, project, summary, result);
    WriteFileAtomically(dir + "points.csv",
                        PointsCsv(project, result, tie_names));
    WriteFileAtomically(dir + "points.ply", PointsPly(result));
  }
  if (!summary.success) {
    throw std::runtime_error("adjustment failed: " + summary.message +
                             " (details in " + dir + "adjustment.json)");
  }
  if (failure) {
    throw std::runtime_error(*failure + " (outputs written to " + args.out_dir +
                             ", details in " + dir + "adjustment.json)");
  }
  std::cout << "adjust: " << result.images.size() << " images -> "
            << args.out_dir << std::endl;
}

}  // namespace

void AddAdjustCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "adjust",
      "Integrated bundle adjustment: image coordinates, GCPs, GNSS/IMU and "
      "system self-calibration with precision and blunder detection");
  auto args = std::make_shared<AdjustArgs>();
  cmd->add_option("project", args->project_path, "project.yaml")->required();
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  cmd->add_option("--calibration",
                  args->calibration,
                  "Free calibration parameters: 0, 6 (boresight + GNSS shift), "
                  "9 (6 + dc, dx0, dy0), auto (what the block determines: "
                  "adjustment/bundle_adjuster.h) or a YAML file of parameter "
                  "groups")
      ->capture_default_str();
  cmd->add_option("--control",
                  args->control,
                  "Control points: all, none or a comma-separated list of ids")
      ->capture_default_str();
  cmd->add_option("--tie-points",
                  args->tie_points_path,
                  "Tie measurements CSV (image, point, col, row); default: the "
                  "project's, else tie_measurements.csv beside project.yaml");
  cmd->add_flag("--strict",
                args->strict,
                "Treat a degenerate block (no datum, rank deficiency, |rho| > "
                "0.95 between calibration parameters) or a plausibility "
                "warning (evaluation/plausibility.h) as an error");
  cmd->add_flag("--check-points-as-tie-points",
                args->check_points_as_tie_points,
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
  cmd->callback([args]() { RunAdjust(*args); });
}

}  // namespace aat

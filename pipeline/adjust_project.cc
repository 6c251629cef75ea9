// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/adjust_project.h"

#include "core/atomic_file.h"
#include "io/csv.h"
#include "io/image_measurements_reader.h"
#include "io/project_io.h"
#include "matching/pairs.h"
#include "pipeline/adjustment_output.h"
#include "pipeline/calibration_groups.h"
#include "pipeline/plausibility_output.h"

#include <cmath>
#include <filesystem>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;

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

}  // namespace

void AdjustProject(const AdjustProjectRequest& request,
                   std::ostream& out,
                   std::ostream& warning_log) {
  const Project project = LoadProject(request.project_path);
  // The set or groups file (pipeline/calibration_groups.h, shared with `aat
  // run`).
  std::optional<BundleAdjustmentConfig> config =
      CalibrationConfig(request.calibration);
  config->control_points = ControlPointSelection(request.control, project);
  config->non_control_points_as_tie_points = request.check_points_as_tie_points;
  const BundleAdjustmentOptions& options = request.options;

  // Tie points: --tie-points, else the project's `tie_points` file, else
  // tie_measurements.csv beside project.yaml. The file is read here (rather
  // than taken from project.tie_measurements) to keep the point names; ids are
  // given in order of first appearance, as io does.
  std::vector<std::string> tie_names;
  std::vector<ImageMeasurement> ties = project.tie_measurements;
  std::string tie_path = request.tie_points_path;
  if (tie_path.empty()) tie_path = project.tie_points_path;
  if (tie_path.empty()) {
    const fs::path beside = fs::path(project.base_dir) / "tie_measurements.csv";
    if (fs::exists(beside)) tie_path = beside.string();
  }
  if (!tie_path.empty())
    ties = ReadTieMeasurements(tie_path, project, &tie_names);

  const BundleAdjuster adjuster(options, *config);
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      adjuster.Solve(project, ties, &result);
  out << summary.BriefReport();
  // Plausibility (evaluation/plausibility.h) against the priors the adjuster
  // started from (direct georeferencing); with --strict a warning fails the
  // command once every output is written.
  const std::vector<PlausibilityWarning> warnings = CheckPlausibility(
      project, ties, summary, result, PriorExteriorOrientations(project));
  LogPlausibility(warnings, warning_log);
  const std::optional<std::string> failure =
      options.strict ? StrictPlausibilityFailure(warnings) : std::nullopt;

  // Everything is computed before the output folder is touched.
  fs::create_directories(request.out_dir);
  const std::string dir = request.out_dir + "/";
  WriteAdjustmentReports(
      request.out_dir,
      {request.project_path, request.calibration, request.control},
      project,
      summary,
      tie_names,
      warnings,
      failure.value_or(""));
  if (!result.images.empty()) {
    WriteOrientationAndCalibration(request.out_dir, project, summary, result);
    WriteFileAtomically(dir + "points.csv",
                        PointsCsv(project, result, tie_names));
    WriteFileAtomically(dir + "points.ply", PointsPly(result));
  }
  if (!summary.success) {
    throw std::runtime_error("adjustment failed: " + summary.message +
                             " (details in " + dir + "adjustment.json)");
  }
  if (failure) {
    throw std::runtime_error(*failure + " (outputs written to " +
                             request.out_dir + ", details in " + dir +
                             "adjustment.json)");
  }
  out << "adjust: " << result.images.size() << " images -> " << request.out_dir
      << std::endl;
}

}  // namespace aat

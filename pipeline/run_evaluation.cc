// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/run_evaluation.h"

#include "adjustment/bundle_adjuster.h"
#include "core/atomic_file.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "evaluation/tie_point_report.h"
#include "io/json_writer.h"
#include "io/project_io.h"
#include "matching/pairs.h"
#include "pipeline/adjustment_output.h"
#include "pipeline/geopackage.h"
#include "pipeline/plausibility_output.h"
#include "simulation/truth.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <locale>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace aat {
namespace {

namespace fs = std::filesystem;

void WriteAccuracy(const CheckPointAccuracy& a, JsonWriter* json) {
  json->BeginObject();
  json->Key("num_points").Value(a.num_points);
  json->Key("num_failed").Value(a.num_failed);
  json->Key("rms_m").Value(a.rms_m);
  json->Key("mean_m").Value(a.mean_m);
  json->Key("max_abs_m").Value(a.max_abs_m);
  json->Key("predicted_rms_m").Value(a.predicted_rms_m);
  json->Key("sigma0_um").Value(a.sigma0_um);
  json->Key("redundancy").Value(a.redundancy);
  json->Key("points").BeginArray();
  for (const CheckPointError& p : a.points) {
    json->BeginObject();
    json->Key("name").Value(p.name);
    json->Key("known_m").Value(p.known_in_mapping);
    json->Key("error_m").Value(p.error_m);
    json->Key("predicted_sigma_m").Value(p.predicted_sigma_m);
    json->Key("rays").Value(p.num_rays);
    if (p.model_index >= 0) json->Key("model").Value(p.model_index);
    json->EndObject();
  }
  json->EndArray();
  json->EndObject();
}

void WriteModels(const StereoModelsReport& r, JsonWriter* json) {
  json->BeginObject();
  json->Key("num_models").Value(static_cast<int>(r.models.size()));
  json->Key("num_models_with_parallax").Value(r.num_models_with_parallax);
  json->Key("sigma0_rel_um").Value(r.sigma0_rel_um);
  json->Key("thresholds_um").BeginArray();
  for (double t : r.thresholds_um) json->Value(t);
  json->EndArray();
  json->Key("share_above").BeginArray();
  for (double s : r.share_above) json->Value(s);
  json->EndArray();
  json->Key("check_points");
  WriteAccuracy(r.check_points, json);
  json->Key("models").BeginArray();
  for (const StereoModel& m : r.models) {
    json->BeginObject();
    json->Key("strip").Value(m.strip_id);
    json->Key("left").Value(static_cast<int>(m.left));
    json->Key("right").Value(static_cast<int>(m.right));
    json->Key("tie_points").Value(m.num_tie_points);
    json->Key("check_points").Value(m.num_check_points);
    if (m.rms_y_parallax_um)
      json->Key("rms_y_parallax_um").Value(*m.rms_y_parallax_um);
    json->EndObject();
  }
  json->EndArray();
  json->EndObject();
}

// The mean image residuals of the tie points on a grid of image regions
// (evaluation/tie_point_report.h).
void WriteRegionResiduals(const TiePointReport& r, JsonWriter* json) {
  json->BeginObject();
  json->Key("grid").Value(r.residual_grid);
  json->Key("rows_top_to_bottom").BeginArray();
  for (int row = 0; row < r.residual_grid; ++row) {
    json->BeginArray();
    for (int col = 0; col < r.residual_grid; ++col) {
      const RegionResidual& region =
          r.residuals_by_region[row * r.residual_grid + col];
      json->BeginObject();
      json->Key("count").Value(region.count);
      json->Key("mean_vx_um").Value(region.mean_um.x());
      json->Key("mean_vy_um").Value(region.mean_um.y());
      json->EndObject();
    }
    json->EndArray();
  }
  json->EndArray();
  json->EndObject();
}

// The tie-point quality of an adjustment (evaluation/tie_point_report.h).
void WriteTiePointReport(const TiePointReport& r, JsonWriter* json) {
  std::map<ImageId, std::string> names;
  for (const ImageTiePoints& image : r.images)
    names[image.image_id] = image.name;
  json->BeginObject();
  json->Key("grid").Value(r.grid);
  json->Key("num_points").Value(r.num_points);
  json->Key("images").BeginArray();
  for (const ImageTiePoints& image : r.images) {
    json->BeginObject();
    json->Key("image").Value(image.name);
    json->Key("strip").Value(image.strip_id);
    json->Key("num_points").Value(image.num_points);
    json->Key("points_per_region").BeginArray();
    for (int n : image.points_per_region) json->Value(n);
    json->EndArray();
    json->Key("num_covered_regions").Value(image.num_covered_regions);
    json->Key("residual_rms_um").Value(image.residual_rms_um);
    json->Key("weak").Value(image.weak);
    json->EndObject();
  }
  json->EndArray();
  json->Key("rays_histogram").BeginArray();
  for (const auto& [rays, count] : r.rays_histogram)
    json->BeginArray().Value(rays).Value(count).EndArray();
  json->EndArray();
  json->Key("angle_bin_edges_deg").BeginArray();
  for (double edge : r.angles.upper_edges_deg) json->Value(edge);
  json->EndArray();
  json->Key("angle_histogram").BeginArray();
  for (int n : r.angles.counts) json->Value(n);
  json->EndArray();
  json->Key("median_angle_deg").Value(r.angles.median_deg);
  json->Key("links").BeginArray();
  for (const TiePointLink& link : r.links) {
    json->BeginObject();
    json->Key("a").Value(names.at(link.image_a));
    json->Key("b").Value(names.at(link.image_b));
    json->Key("num_points").Value(link.num_points);
    json->Key("same_strip").Value(link.same_strip);
    json->Key("weak").Value(link.weak);
    json->EndObject();
  }
  json->EndArray();
  json->Key("strip_links").BeginArray();
  for (const StripLink& link : r.strip_links) {
    json->BeginObject();
    json->Key("a").Value(link.strip_a);
    json->Key("b").Value(link.strip_b);
    json->Key("num_points").Value(link.num_points);
    json->Key("weak").Value(link.weak);
    json->EndObject();
  }
  json->EndArray();
  json->Key("warnings").BeginArray();
  for (const std::string& w : r.warnings) json->Value(w);
  json->EndArray();
  json->EndObject();
}

// Image footprints on the ground plane `ground_z` (for the strip map).
void WriteFootprints(const Project& project,
                     const OrientedBlock& block,
                     double ground_z,
                     JsonWriter* json) {
  json->BeginArray();
  for (const Image& image : project.images) {
    const auto eo = block.eos.find(image.image_id);
    if (eo == block.eos.end()) continue;
    json->BeginObject();
    json->Key("image").Value(image.name);
    json->Key("strip").Value(image.strip_id);
    json->Key("center_m").Value(eo->second.center_in_mapping);
    json->Key("corners_m").BeginArray();
    for (const Eigen::Vector3d& ground : FootprintOnPlane(
             eo->second, block.cameras.at(image.camera_id), ground_z)) {
      json->BeginArray().Value(ground.x()).Value(ground.y()).EndArray();
    }
    json->EndArray();
    json->EndObject();
  }
  json->EndArray();
}

// A calibration "held" in the ISO is tied to its values with the covariance
// of the calibration file (sigma and correlations, when it has them) instead
// of being fixed, so the predicted accuracy includes the calibration's own
// uncertainty, correlations included; groups without sigmas stay fixed.
void HoldCalibration(const std::optional<CalibrationPrecision>& precision,
                     AngleUnit angle_unit,
                     BundleAdjustmentConfig* config) {
  if (!precision) return;
  // The file's sigmas are in its parameters' units: angles in the project's
  // angle unit, the rest as the adjustment uses them.
  Eigen::VectorXd sigma = precision->sigma;
  for (size_t i = 0; i < precision->names.size(); ++i) {
    const std::string& name = precision->names[i];
    const bool angle = name.rfind("boresight_", 0) == 0 ||
                       name.find(".attitude_") != std::string::npos;
    if (angle) sigma[i] *= RadiansPerUnit(angle_unit);
  }
  HoldCalibrationWithCovariance(
      precision->names, sigma, precision->correlation, config);
}

// Ground points that are control in a run of `config` (its selection, else
// every CONTROL point).
int NumControlPoints(const Project& project,
                     const BundleAdjustmentConfig& config) {
  int n = 0;
  for (const GroundPoint& p : project.ground_points) {
    if (p.role == GroundPointRole::CONTROL &&
        (!config.control_points || config.control_points->count(p.name))) {
      ++n;
    }
  }
  return n;
}

// One integrated adjustment of the report: ISO (GNSS/IMU + tie points, no
// GCPs: the seed's definition, table 8) or AAT with n GCPs.
struct AdjustedColumn {
  std::string key;    // "iso" or "aat"
  std::string label;  // "ISO (no GCPs)", "AAT with 2 GCPs"
  std::string calibration_set;
  std::string control;  // "none", "all" or names
  int num_gcps = 0;
  BundleAdjustmentSummary own_summary;
  BundleAdjustmentResult own_result;
  const BundleAdjustmentSummary* summary = nullptr;
  const BundleAdjustmentResult* result = nullptr;
  OrientedBlock block;
  CheckPointAccuracy icp;
  StereoModelsReport models;
  TiePointReport tie_points;
  std::vector<std::string> notes;  // how the column was made
  std::vector<PlausibilityWarning> plausibility;
};

std::string AatLabel(int num_gcps) {
  return "AAT with " + std::to_string(num_gcps) +
         (num_gcps == 1 ? " GCP" : " GCPs");
}

using Columns = std::vector<std::unique_ptr<AdjustedColumn>>;

// Solves `column`'s adjustment of the project's tie measurements.
void Solve(const Project& project,
           AdjustedColumn* column,
           const BundleAdjustmentConfig& config,
           const BundleAdjustmentOptions& ba_options,
           const std::map<ImageId, ExteriorOrientation>& initial) {
  BundleAdjuster adjuster(ba_options, config);
  column->own_summary = adjuster.Solve(
      project, project.tie_measurements, &column->own_result, initial);
  column->summary = &column->own_summary;
  column->result = &column->own_result;
}

// The integrated adjustments of `aat evaluate`: ISO without GCPs (the seed's
// table 8) and, where control points are used, AAT with them. Check points
// never enter either (BundleAdjustmentConfig::
// non_control_points_as_tie_points stays false); their accuracy is a forward
// intersection as for DSO.
Columns OwnColumns(const Project& project, const EvaluationRequest& args) {
  Columns columns;
  auto config =
      BundleAdjustmentConfig::FromCalibrationSet(args.iso_calibration);
  if (!config) {
    throw std::invalid_argument("--iso-calibration: unknown set '" +
                                args.iso_calibration + "' (0, 6 or 9)");
  }
  if (args.iso_calibration == "0" && !args.calibration_path.empty()) {
    HoldCalibration(ReadCalibrationPrecision(args.calibration_path),
                    project.angle_unit,
                    &*config);
  }
  // Checked before the first adjustment runs.
  const std::optional<std::set<std::string>> control_points =
      ControlPointSelection(args.control, project);
  BundleAdjustmentOptions ba_options;
  ba_options.compute_point_covariance = false;
  ba_options.strict = args.strict;
  auto iso = std::make_unique<AdjustedColumn>();
  iso->key = "iso";
  iso->label = "ISO (no GCPs)";
  iso->calibration_set = args.iso_calibration;
  iso->control = "none";
  BundleAdjustmentConfig iso_config = *config;
  iso_config.control_points = std::set<std::string>();
  Solve(project, iso.get(), iso_config, ba_options, {});
  columns.push_back(std::move(iso));
  if (args.control != "none") {
    BundleAdjustmentConfig aat_config = *config;
    aat_config.control_points = control_points;
    const int n = NumControlPoints(project, aat_config);
    if (n > 0) {
      auto aat = std::make_unique<AdjustedColumn>();
      aat->key = "aat";
      aat->label = AatLabel(n);
      aat->calibration_set = args.iso_calibration;
      aat->control = args.control;
      aat->num_gcps = n;
      Solve(project, aat.get(), aat_config, ba_options, {});
      columns.push_back(std::move(aat));
    }
  }
  return columns;
}

// The columns of an adjustment computed by the caller (PrecomputedIso).
Columns PrecomputedColumns(const Project& project,
                           const PrecomputedIso* iso_input) {
  Columns columns;
  // The caller's adjustment is the AAT column when it used control points;
  // the ISO column is then the same adjustment without them, groups that
  // need control (GNSS shift, camera constant) decided by `auto`.
  const int n = iso_input->config
                    ? NumControlPoints(project, *iso_input->config)
                    : iso_input->summary->num_control_points;
  auto given = std::make_unique<AdjustedColumn>();
  given->calibration_set = iso_input->calibration_set;
  given->control = n > 0 ? iso_input->control : "none";
  given->num_gcps = n;
  given->summary = iso_input->summary;
  given->result = iso_input->result;
  if (n == 0) {
    given->key = "iso";
    given->label = "ISO (no GCPs)";
    columns.push_back(std::move(given));
  } else {
    given->key = "aat";
    given->label = AatLabel(n);
    if (iso_input->config != nullptr && iso_input->options != nullptr) {
      BundleAdjustmentConfig iso_config = *iso_input->config;
      iso_config.control_points = std::set<std::string>();
      std::vector<std::string> held;
      for (auto [group, name] :
           {std::pair{&iso_config.gnss_shift, "GNSS shift"},
            std::pair{&iso_config.camera_constant, "camera constant"}}) {
        if (group->mode == ParameterMode::FREE ||
            group->mode == ParameterMode::AUTO) {
          group->mode = ParameterMode::AUTO;
          held.push_back(name);
        }
      }
      BundleAdjustmentOptions ba_options = *iso_input->options;
      ba_options.compute_point_covariance = false;
      auto iso = std::make_unique<AdjustedColumn>();
      iso->key = "iso";
      iso->label = "ISO (no GCPs)";
      iso->calibration_set = iso_input->calibration_set;
      iso->control = "none";
      if (!held.empty()) {
        std::string list;
        for (const std::string& h : held)
          list += (list.empty() ? "" : ", ") + h;
        iso->notes.push_back(
            "without control points the " + list +
            " cannot be determined and stay at the a-priori calibration; "
            "the prediction does not include its error");
      }
      Solve(project,
            iso.get(),
            iso_config,
            ba_options,
            iso_input->initial_orientations
                ? *iso_input->initial_orientations
                : std::map<ImageId, ExteriorOrientation>());
      columns.push_back(std::move(iso));
    }
    columns.push_back(std::move(given));
  }
  return columns;
}

// Check points, stereo models and plausibility of every column.
void EvaluateColumns(const Project& project,
                     const PrecomputedIso* iso_input,
                     const EvaluationOptions& options,
                     Columns* columns,
                     std::ostream& out) {
  // A derived ISO column that cannot be solved (a block whose only datum
  // is its control points) is left out with the reason; the caller's own
  // adjustment, or a column asked for, failing is an error.
  if (iso_input != nullptr && columns->size() > 1 &&
      !columns->front()->summary->success) {
    out << "evaluate: " << columns->front()->label
        << ": not computed: " << columns->front()->summary->message
        << std::endl;
    columns->erase(columns->begin());
  }
  for (const auto& column : *columns) {
    if (!column->summary->success) {
      throw std::runtime_error(
          column->label +
          ": integrated adjustment failed: " + column->summary->message);
    }
    column->block = BlockOf(*column->result);
    column->icp =
        EvaluateAdjustedCheckPoints(project, *column->result, options);
    column->models = EvaluateStereoModels(
        project, column->block, project.tie_measurements, options);
    column->tie_points = ComputeTiePointReport(
        project, column->block, *column->summary, *column->result);
  }
  // Plausibility of each adjustment, its attitudes against the GNSS/IMU
  // priors by direct georeferencing.
  const std::map<ImageId, ExteriorOrientation> priors =
      iso_input != nullptr && iso_input->prior_orientations != nullptr
          ? *iso_input->prior_orientations
          : PriorExteriorOrientations(project);
  for (const auto& column : *columns) {
    column->plausibility = CheckPlausibility(project,
                                             project.tie_measurements,
                                             *column->summary,
                                             *column->result,
                                             priors);
  }
}

// One column of report.json.
void WriteColumn(const AdjustedColumn& column, JsonWriter* json) {
  const BundleAdjustmentSummary& iso = *column.summary;
  json->Key(column.key).BeginObject();
  json->Key("label").Value(column.label);
  json->Key("calibration_set").Value(column.calibration_set);
  json->Key("control").Value(column.control);
  json->Key("num_control_points").Value(column.num_gcps);
  json->Key("sigma0").Value(iso.sigma0);
  json->Key("sigma0_um").Value(iso.sigma0_um);
  json->Key("tie_sigma_um").Value(iso.tie_sigma_um);
  json->Key("tie_sigma_estimated")
      .Value(iso.num_variance_component_iterations > 0);
  json->Key("redundancy").Value(iso.redundancy);
  json->Key("groups").BeginArray();
  for (const ResidualGroupStatistics& g : iso.groups) {
    json->BeginObject();
    json->Key("group").Value(ObservationGroupName(g.group));
    json->Key("observations").Value(g.num_observations);
    json->Key("sigma0").Value(g.sigma0);
    json->Key("redundancy").Value(g.redundancy);
    json->EndObject();
  }
  json->EndArray();
  json->Key("warnings").BeginArray();
  for (const std::string& w : iso.warnings) json->Value(w);
  json->EndArray();
  json->Key("notes").BeginArray();
  for (const std::string& n : column.notes) json->Value(n);
  json->EndArray();
  json->Key("check_points");
  WriteAccuracy(column.icp, json);
  json->Key("stereo_models");
  WriteModels(column.models, json);
  json->Key("residuals_by_region");
  WriteRegionResiduals(column.tie_points, json);
  json->Key("tie_points");
  WriteTiePointReport(column.tie_points, json);
  json->Key("covariance_computed").Value(iso.covariance_computed);
  // What could not be determined, and how `auto` chose the parameters.
  json->Key("degeneracies").BeginArray();
  for (const std::string& d : iso.degeneracies) json->Value(d);
  json->EndArray();
  json->Key("calibration_decisions").BeginArray();
  for (const std::string& n : iso.notes) json->Value(n);
  json->EndArray();
  json->Key("calibration");
  WriteCalibrationEstimates(iso.calibration, json);
  // The correlations of the estimated calibration parameters (empty without
  // covariance): the names in the order of the matrix's rows.
  json->Key("calibration_correlation").BeginObject();
  json->Key("names").BeginArray();
  for (const std::string& name : iso.calibration_correlation_names)
    json->Value(name);
  json->EndArray();
  json->Key("matrix").Value(iso.calibration_correlation);
  json->EndObject();
  json->Key("summary").Value(iso.BriefReport());
  json->EndObject();
}

// A system calibration in report.json.
void WriteCalibration(const SystemCalibration& c, JsonWriter* json) {
  json->BeginObject();
  json->Key("boresight_rpy_mgon")
      .Value(Eigen::Vector3d(c.boresight_rpy_rad.unaryExpr(
          [](double a) { return RadToMgon(a); })));
  json->Key("gnss_shift_m").Value(c.gnss_shift_m);
  json->Key("time_offset_s").Value(c.time_offset_s);
  json->Key("interior_corrections_um").BeginObject();
  for (const auto& [id, corr] : c.interior_corrections) {
    json->Key(std::to_string(id))
        .Value(Eigen::Vector3d(
            corr[kParamC] * 1e3, corr[kParamX0] * 1e3, corr[kParamY0] * 1e3));
  }
  json->EndObject();
  json->EndObject();
}

// DSO: GNSS/IMU plus the calibration, held fixed.
struct DsoEvaluation {
  OrientedBlock block;
  CheckPointAccuracy icp;
  StereoModelsReport models;
};

// The text of report.json.
std::string ReportJson(const Project& project,
                       const EvaluationRequest& args,
                       const DsoEvaluation& dso,
                       const Columns& columns,
                       const std::optional<SystemCalibration>& truth,
                       const std::optional<MatchAccuracyReport>& tie_truth,
                       double ground_z) {
  std::ostringstream text;
  text.imbue(std::locale::classic());
  JsonWriter json(&text);
  json.BeginObject();
  json.Key("project").Value(fs::absolute(args.project_path).string());
  json.Key("calibration_file").Value(args.calibration_path);
  json.Key("angle_unit").Value(AngleUnitName(project.angle_unit));
  json.Key("num_images").Value(static_cast<int>(project.images.size()));
  json.Key("image_sigma_um").Value(project.stochastic.image_sigma_mm * 1e3);
  // Plausibility warnings of every adjustment (scripts/make_report.py shows
  // them first).
  json.Key("plausibility_warnings").BeginArray();
  for (const auto& column : columns) {
    for (const PlausibilityWarning& w : column->plausibility)
      WritePlausibilityJsonObject(w, &json, column->label);
  }
  json.EndArray();
  json.Key("dso").BeginObject();
  json.Key("check_points");
  WriteAccuracy(dso.icp, &json);
  json.Key("stereo_models");
  WriteModels(dso.models, &json);
  json.EndObject();
  for (const auto& column : columns) WriteColumn(*column, &json);
  // The calibration under evaluation and, when the simulator left one, the
  // truth (seed tables 4 and 5).
  json.Key("calibration_used");
  WriteCalibration(project.calibration, &json);
  if (truth) {
    json.Key("calibration_truth");
    WriteCalibration(*truth, &json);
  }
  if (tie_truth) {
    // The tie measurements against the simulator's truth
    // (simulation/truth.h EvaluateTieMeasurementAccuracy).
    json.Key("tie_points_against_truth").BeginObject();
    json.Key("images").Value(tie_truth->num_images);
    json.Key("image_pairs").Value(tie_truth->num_verified_pairs);
    json.Key("measurements_compared")
        .Value(static_cast<long long>(tie_truth->num_matches));
    json.Key("inliers").Value(static_cast<long long>(tie_truth->num_inliers));
    json.Key("outliers").Value(static_cast<long long>(tie_truth->num_outliers));
    json.Key("outside_the_image")
        .Value(static_cast<long long>(tie_truth->num_outside));
    json.Key("outlier_threshold_px")
        .Value(MatchAccuracyOptions().outlier_threshold_px);
    json.Key("outlier_share").Value(tie_truth->OutlierShare());
    json.Key("rms_px").Value(tie_truth->rms_px);
    json.Key("median_px").Value(tie_truth->median_px);
    json.EndObject();
  }
  json.Key("footprints");
  WriteFootprints(project, dso.block, ground_z, &json);
  json.EndObject();
  return text.str();
}

// The headline figures; the headline's ISO is the column without GCPs when
// there is one.
EvaluationHeadline Headline(const std::string& report_json,
                            const DsoEvaluation& dso,
                            const Columns& columns) {
  const AdjustedColumn& headline_column = *columns.front();
  EvaluationHeadline headline;
  headline.report_json = report_json;
  headline.num_dso_check_points = dso.icp.num_points;
  headline.dso_icp_rms_m = dso.icp.rms_m;
  const CheckPointAccuracy& iso_icp = headline_column.icp;
  headline.num_iso_check_points = iso_icp.num_points;
  headline.iso_icp_rms_m = iso_icp.rms_m;
  headline.iso_icp_predicted_rms_m = iso_icp.predicted_rms_m;
  headline.iso_sigma0_um = headline_column.summary->sigma0_um;
  headline.iso_label = headline_column.label;
  for (const auto& column : columns) {
    for (PlausibilityWarning w : column->plausibility) {
      w.message = column->label + ": " + w.message;
      headline.plausibility.push_back(w);
    }
    if (column->key == "aat") {
      headline.num_aat_check_points = column->icp.num_points;
      headline.aat_icp_rms_m = column->icp.rms_m;
      headline.aat_icp_predicted_rms_m = column->icp.predicted_rms_m;
      headline.aat_label = column->label;
    }
  }
  return headline;
}

// The summary lines of the report.
void PrintSummary(const std::string& report_json,
                  const DsoEvaluation& dso,
                  const Columns& columns,
                  std::ostream& out) {
  out << "evaluate: " << report_json << "\n";
  const std::ios_base::fmtflags flags = out.flags();
  const std::streamsize precision = out.precision();
  out << std::fixed << std::setprecision(3);
  auto icp_line = [&](const std::string& label,
                      const CheckPointAccuracy& icp,
                      bool predicted) {
    out << "  " << label << ": ";
    if (icp.num_points == 0) {
      out << "no check points\n";
      return;
    }
    out << "ICP RMS X/Y/Z [m] " << icp.rms_m.transpose();
    if (predicted) out << ", predicted " << icp.predicted_rms_m.transpose();
    out << " (" << icp.num_points << " ICPs)\n";
  };
  icp_line("DSO", dso.icp, false);
  out << "  DSO models: sigma0,rel " << dso.models.sigma0_rel_um
      << " um, share > 10 um: "
      << (dso.models.share_above.empty() ? 0.0 : dso.models.share_above[0])
      << "\n";
  for (const auto& column : columns) {
    icp_line(column->label, column->icp, true);
    out << "  " << column->label << ": sigma0 " << column->summary->sigma0
        << ", tie sigma " << column->summary->tie_sigma_um << " um"
        << (column->summary->num_variance_component_iterations > 0
                ? " (estimated)"
                : " (stated)")
        << "\n";
  }
  out.flags(flags);
  out.precision(precision);
}

// report.html by scripts/make_report.py; "" (with a warning) when it could
// not be written.
std::string WriteReportHtml(const std::string& out_dir,
                            const std::string& report_json,
                            std::ostream& out) {
  const std::string html = (fs::path(out_dir) / "report.html").string();
  const std::string command = "/usr/bin/python3 '" AAT_SCRIPTS_DIR
                              "/make_report.py' '" +
                              report_json + "' '" + html + "'";
  if (std::system(command.c_str()) != 0) {
    LOG(WARNING) << "report.html not written (python3 with matplotlib "
                    "needed): "
                 << command;
  } else {
    out << "  report: " << html << "\n";
    return html;
  }
  return "";
}

}  // namespace

EvaluationHeadline RunEvaluation(const Project& project,
                                 const EvaluationRequest& args,
                                 const std::string& out_dir,
                                 std::ostream& out,
                                 const PrecomputedIso* iso_input) {
  std::optional<SystemCalibration> truth;
  const fs::path truth_path =
      fs::path(project.base_dir) / "truth" / "calibration.yaml";
  if (fs::exists(truth_path)) {
    truth = ReadCalibrationYaml(truth_path.string(), project);
  }
  // A rendered block (truth/terrain.yaml): the tie measurements against the
  // true pixels. A truth that cannot be read is said, not fatal: the
  // report is about the block, not the simulator.
  std::optional<MatchAccuracyReport> tie_truth;
  if (fs::exists(fs::path(project.base_dir) / "truth" / "terrain.yaml") &&
      !project.tie_measurements.empty()) {
    try {
      tie_truth = EvaluateTieMeasurementAccuracy(project,
                                                 LoadSimulationTruth(project),
                                                 project.tie_measurements,
                                                 MatchAccuracyOptions());
      out << "evaluate: tie measurements against the truth: "
          << tie_truth->num_matches << " compared in "
          << tie_truth->num_verified_pairs << " image pairs, RMS "
          << tie_truth->rms_px << " px (within "
          << MatchAccuracyOptions().outlier_threshold_px << " px), median "
          << tie_truth->median_px << " px, outliers "
          << 100.0 * tie_truth->OutlierShare() << " % ("
          << tie_truth->num_outside << " outside the image)" << std::endl;
    } catch (const std::exception& e) {
      out << "evaluate: tie points not compared with the truth: " << e.what()
          << std::endl;
    }
  }
  EvaluationOptions options;
  DsoEvaluation dso;
  dso.block = DirectSensorOrientation(project, project.calibration);
  dso.icp = EvaluateCheckPoints(project, dso.block, options);
  dso.models = EvaluateStereoModels(
      project, dso.block, project.tie_measurements, options);
  Columns columns = iso_input == nullptr
                        ? OwnColumns(project, args)
                        : PrecomputedColumns(project, iso_input);
  EvaluateColumns(project, iso_input, options, &columns, out);
  // Everything is computed: now write.
  const double ground_z = FootprintGroundHeight(
      project, columns.empty() ? nullptr : columns.front()->result);
  const std::string text =
      ReportJson(project, args, dso, columns, truth, tie_truth, ground_z);
  fs::create_directories(out_dir);
  const std::string report_json = (fs::path(out_dir) / "report.json").string();
  EvaluationHeadline headline = Headline(report_json, dso, columns);
  WriteFileAtomically(report_json, text + "\n");
  std::vector<GisColumn> gis = {
      {"dso", &dso.block, nullptr, nullptr, nullptr, &dso.icp}};
  for (const auto& column : columns) {
    gis.push_back({column->key,
                   &column->block,
                   column->summary,
                   column->result,
                   &column->tie_points,
                   &column->icp});
  }
  headline.geopackage = (fs::path(out_dir) / "block.gpkg").string();
  WriteGeoPackage(headline.geopackage, project, gis, ground_z);
  PrintSummary(report_json, dso, columns, out);
  if (args.write_html)
    headline.report_html = WriteReportHtml(out_dir, report_json, out);
  return headline;
}

EvaluationHeadline EvaluateProject(const EvaluationRequest& request,
                                   const std::string& out_dir,
                                   std::ostream& out,
                                   std::ostream& warnings) {
  Project project = LoadProject(request.project_path);
  if (!request.calibration_path.empty()) {
    project.calibration =
        ReadCalibrationYaml(request.calibration_path, project);
  }
  const EvaluationHeadline headline =
      RunEvaluation(project, request, out_dir, out);
  LogPlausibility(headline.plausibility, warnings);
  if (request.strict) {
    if (const auto failure = StrictPlausibilityFailure(headline.plausibility))
      throw std::runtime_error(
          *failure + " (report written: " + headline.report_json + ")");
  }
  return headline;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// `aat evaluate`: direct versus integrated sensor orientation of a block under
// a system calibration (DESIGN.md section 4, seed tables 4-8), written as
// report.json and report.html.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <locale>
#include <map>
#include <sstream>
#include <string>

#include "adjustment/bundle_adjuster.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/project_io.h"
#include "pipeline/commands.h"
#include "pipeline/run_evaluation.h"
#include "io/json_writer.h"

namespace aat {
namespace {

namespace fs = std::filesystem;

struct EvaluateArgs {
  std::string project_path;
  std::string calibration_path;
  std::string out_dir;
  std::string iso_calibration = "0";  // "0": held; "6", "9": re-estimated
  std::string control = "none";
  bool strict = false;
  bool no_html = false;
};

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
    if (m.rms_y_parallax_um) json->Key("rms_y_parallax_um").Value(*m.rms_y_parallax_um);
    json->EndObject();
  }
  json->EndArray();
  json->EndObject();
}

// Mean image residuals (um) of the tie points on a grid of image regions:
// a systematic pattern reveals unmodelled distortion.
void WriteRegionResiduals(const Project& project,
                          const OrientedBlock& block,
                          const BundleAdjustmentResult& result,
                          JsonWriter* json) {
  constexpr int kGrid = 5;
  std::map<PointId, Eigen::Vector3d> points;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind == AdjustedPointKind::TIE) points[p.point_id] = p.position_in_mapping;
  }
  Eigen::Matrix<double, kGrid, kGrid> sum_x, sum_y, count;
  sum_x.setZero();
  sum_y.setZero();
  count.setZero();
  for (const ImageMeasurement& m : project.tie_measurements) {
    const auto p = points.find(m.point_id);
    const auto eo = block.eos.find(m.image_id);
    if (p == points.end() || eo == block.eos.end()) continue;
    const Image& image = project.images.at(m.image_id - 1);
    const Camera& camera = block.cameras.at(image.camera_id);
    Eigen::Vector2d xy;
    if (!camera.Project(eo->second.CameraFromMapping(p->second), &xy)) continue;
    const Eigen::Vector2d v = m.xy_mm - xy;
    const int col = std::clamp(
        static_cast<int>((m.xy_mm.x() / camera.WidthMm() + 0.5) * kGrid), 0,
        kGrid - 1);
    const int row = std::clamp(
        static_cast<int>((0.5 - m.xy_mm.y() / camera.HeightMm()) * kGrid), 0,
        kGrid - 1);
    sum_x(row, col) += v.x() * 1e3;
    sum_y(row, col) += v.y() * 1e3;
    count(row, col) += 1;
  }
  json->BeginObject();
  json->Key("grid").Value(kGrid);
  json->Key("rows_top_to_bottom").BeginArray();
  for (int r = 0; r < kGrid; ++r) {
    json->BeginArray();
    for (int c = 0; c < kGrid; ++c) {
      json->BeginObject();
      const double n = count(r, c);
      json->Key("count").Value(static_cast<int>(n));
      json->Key("mean_vx_um").Value(n > 0 ? sum_x(r, c) / n : 0.0);
      json->Key("mean_vy_um").Value(n > 0 ? sum_y(r, c) / n : 0.0);
      json->EndObject();
    }
    json->EndArray();
  }
  json->EndArray();
  json->EndObject();
}

// Image footprints on the mean ground height (for the strip map).
void WriteFootprints(const Project& project, const OrientedBlock& block,
                     JsonWriter* json) {
  double mean_z = 0.0;
  for (const GroundPoint& p : project.ground_points) {
    mean_z += p.position_in_mapping.z() / project.ground_points.size();
  }
  json->BeginArray();
  for (const Image& image : project.images) {
    const auto eo = block.eos.find(image.image_id);
    if (eo == block.eos.end()) continue;
    const Camera& camera = block.cameras.at(image.camera_id);
    json->BeginObject();
    json->Key("image").Value(image.name);
    json->Key("strip").Value(image.strip_id);
    json->Key("center_m").Value(eo->second.center_in_mapping);
    json->Key("corners_m").BeginArray();
    const double w = 0.5 * camera.WidthMm(), h = 0.5 * camera.HeightMm();
    for (const Eigen::Vector2d& corner :
         {Eigen::Vector2d(-w, h), Eigen::Vector2d(w, h), Eigen::Vector2d(w, -h),
          Eigen::Vector2d(-w, -h)}) {
      const Eigen::Vector3d ray =
          eo->second.mapping_from_camera * camera.RayFromImage(corner);
      const double s = (mean_z - eo->second.center_in_mapping.z()) / ray.z();
      const Eigen::Vector3d ground = eo->second.center_in_mapping + s * ray;
      json->BeginArray().Value(ground.x()).Value(ground.y()).EndArray();
    }
    json->EndArray();
    json->EndObject();
  }
  json->EndArray();
}

// ICP errors of the integrated adjustment: the check points enter as tie
// points only (image measurements, never coordinates) and are compared with
// their known coordinates; the prediction is their adjusted covariance.
CheckPointAccuracy IsoCheckPoints(const Project& project,
                                  const BundleAdjustmentResult& result) {
  CheckPointAccuracy accuracy;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind != AdjustedPointKind::CHECK_AS_TIE) continue;
    const GroundPoint* known = project.FindGroundPoint(p.name);
    if (known == nullptr || known->role != GroundPointRole::CHECK) continue;
    CheckPointError error;
    error.name = p.name;
    error.known_in_mapping = known->position_in_mapping;
    error.error_m = p.position_in_mapping - known->position_in_mapping;
    error.num_rays = p.num_rays;
    if (p.covariance) error.predicted_sigma_m = p.covariance->diagonal().cwiseSqrt();
    accuracy.points.push_back(error);
  }
  SummarizeCheckPoints(&accuracy);
  return accuracy;
}

// A calibration "held" in the ISO is tied to its values with the sigmas of
// the calibration file (when it has them) instead of being fixed, so the
// predicted accuracy includes the calibration's own uncertainty; groups
// without sigmas stay fixed. Correlations between the groups are ignored.
void TieHeldCalibration(const std::optional<CalibrationPrecision>& precision,
                        AngleUnit angle_unit,
                        BundleAdjustmentConfig* config) {
  if (!precision) return;
  // The file's sigmas are in its parameters' units: angles in the project's
  // angle unit, the rest as the adjustment uses them.
  std::map<std::string, double> sigma_of;
  for (size_t i = 0; i < precision->names.size(); ++i) {
    const std::string& name = precision->names[i];
    const bool angle = name.rfind("boresight_", 0) == 0;
    sigma_of[name] =
        precision->sigma[i] * (angle ? RadiansPerUnit(angle_unit) : 1.0);
  }
  TieCalibrationToPrior(sigma_of, config);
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
  EvaluationOptions options;

  // DSO: GNSS/IMU plus the calibration, held fixed.
  const OrientedBlock dso = DirectSensorOrientation(project, project.calibration);
  const CheckPointAccuracy dso_icp = EvaluateCheckPoints(project, dso, options);
  const StereoModelsReport dso_models =
      EvaluateStereoModels(project, dso, project.tie_measurements, options);

  // ISO: tie points + GNSS/IMU, no GCPs (or a named few); or the adjustment
  // of the caller.
  BundleAdjustmentResult own_result;
  BundleAdjustmentSummary own_summary;
  if (iso_input == nullptr) {
    auto config = BundleAdjustmentConfig::FromCalibrationSet(args.iso_calibration);
    if (!config) {
      throw std::invalid_argument("--iso-calibration: unknown set '" +
                                  args.iso_calibration + "' (0, 6 or 9)");
    }
    if (args.control == "none") {
      config->control_points = std::set<std::string>();
    } else if (args.control != "all") {
      std::set<std::string> names;
      std::stringstream ss(args.control);
      for (std::string name; std::getline(ss, name, ',');) names.insert(name);
      config->control_points = names;
    }
    config->non_control_points_as_tie_points = true;
    if (args.iso_calibration == "0" && !args.calibration_path.empty()) {
      TieHeldCalibration(ReadCalibrationPrecision(args.calibration_path),
                         project.angle_unit, &*config);
    }
    BundleAdjustmentOptions ba_options;
    ba_options.compute_point_covariance = true;
    ba_options.strict = args.strict;
    BundleAdjuster adjuster(ba_options, *config);
    own_summary = adjuster.Solve(project, project.tie_measurements, &own_result);
  }
  const BundleAdjustmentResult& iso_result =
      iso_input ? *iso_input->result : own_result;
  const BundleAdjustmentSummary& iso =
      iso_input ? *iso_input->summary : own_summary;
  if (!iso.success) {
    throw std::runtime_error("integrated adjustment failed: " + iso.message);
  }
  OrientedBlock iso_block;
  iso_block.cameras = iso_result.cameras;
  for (const AdjustedImage& image : iso_result.images) {
    iso_block.eos[image.image_id] = image.eo;
  }
  const CheckPointAccuracy iso_icp = IsoCheckPoints(project, iso_result);
  const StereoModelsReport iso_models =
      EvaluateStereoModels(project, iso_block, project.tie_measurements, options);

  // Everything is computed: now write.
  std::ostringstream text;
  text.imbue(std::locale::classic());
  JsonWriter json(&text);
  json.BeginObject();
  json.Key("project").Value(fs::absolute(args.project_path).string());
  json.Key("calibration_file").Value(args.calibration_path);
  json.Key("angle_unit").Value(AngleUnitName(project.angle_unit));
  json.Key("num_images").Value(static_cast<int>(project.images.size()));
  json.Key("image_sigma_um").Value(project.stochastic.image_sigma_mm * 1e3);
  json.Key("dso").BeginObject();
  json.Key("check_points");
  WriteAccuracy(dso_icp, &json);
  json.Key("stereo_models");
  WriteModels(dso_models, &json);
  json.EndObject();
  json.Key("iso").BeginObject();
  json.Key("calibration_set")
      .Value(iso_input ? iso_input->calibration_set : args.iso_calibration);
  json.Key("control").Value(iso_input ? iso_input->control : args.control);
  json.Key("sigma0_um").Value(iso.sigma0_um);
  json.Key("redundancy").Value(iso.redundancy);
  json.Key("warnings").BeginArray();
  for (const std::string& w : iso.warnings) json.Value(w);
  json.EndArray();
  json.Key("check_points");
  WriteAccuracy(iso_icp, &json);
  json.Key("stereo_models");
  WriteModels(iso_models, &json);
  json.Key("residuals_by_region");
  WriteRegionResiduals(project, iso_block, iso_result, &json);
  json.Key("calibration").BeginArray();
  for (const CalibrationParameterEstimate& c : iso.calibration) {
    json.BeginObject();
    json.Key("name").Value(c.name);
    json.Key("unit").Value(c.unit);
    json.Key("value").Value(c.value);
    json.Key("a_priori").Value(c.a_priori);
    json.Key("sigma").Value(c.sigma);
    json.EndObject();
  }
  json.EndArray();
  json.Key("summary").Value(iso.BriefReport());
  json.EndObject();
  // The calibration under evaluation and, when the simulator left one, the
  // truth (seed tables 4 and 5).
  auto write_calibration = [&](const SystemCalibration& c) {
    json.BeginObject();
    json.Key("boresight_rpy_mgon")
        .Value(Eigen::Vector3d(c.boresight_rpy_rad.unaryExpr(
            [](double a) { return RadToMgon(a); })));
    json.Key("gnss_shift_m").Value(c.gnss_shift_m);
    json.Key("time_offset_s").Value(c.time_offset_s);
    json.Key("interior_corrections_um").BeginObject();
    for (const auto& [id, corr] : c.interior_corrections) {
      json.Key(std::to_string(id))
          .Value(Eigen::Vector3d(corr[kParamC] * 1e3, corr[kParamX0] * 1e3,
                                 corr[kParamY0] * 1e3));
    }
    json.EndObject();
    json.EndObject();
  };
  json.Key("calibration_used");
  write_calibration(project.calibration);
  if (truth) {
    json.Key("calibration_truth");
    write_calibration(*truth);
  }
  json.Key("footprints");
  WriteFootprints(project, dso, &json);
  json.EndObject();

  fs::create_directories(out_dir);
  EvaluationHeadline headline;
  const std::string report_json = (fs::path(out_dir) / "report.json").string();
  headline.report_json = report_json;
  headline.num_dso_check_points = dso_icp.num_points;
  headline.dso_icp_rms_m = dso_icp.rms_m;
  headline.num_iso_check_points = iso_icp.num_points;
  headline.iso_icp_rms_m = iso_icp.rms_m;
  headline.iso_icp_predicted_rms_m = iso_icp.predicted_rms_m;
  headline.iso_sigma0_um = iso.sigma0_um;
  WriteFileAtomically(report_json, text.str() + "\n");
  out << "evaluate: " << report_json << "\n";
  const std::ios_base::fmtflags flags = out.flags();
  const std::streamsize precision = out.precision();
  out << std::fixed << std::setprecision(3)
            << "  DSO  ICP RMS X/Y/Z [m]: " << dso_icp.rms_m.transpose()
            << "  (" << dso_icp.num_points << " ICPs, sigma0 "
            << dso_icp.sigma0_um << " um)\n"
            << "  DSO  models: sigma0,rel " << dso_models.sigma0_rel_um
            << " um, share > 10 um: "
            << (dso_models.share_above.empty() ? 0.0 : dso_models.share_above[0])
            << "\n"
            << "  ISO  ICP RMS X/Y/Z [m]: " << iso_icp.rms_m.transpose()
            << "  predicted " << iso_icp.predicted_rms_m.transpose()
            << "  (sigma0 " << iso.sigma0_um << " um)\n";
  out.flags(flags);
  out.precision(precision);
  if (args.write_html) {
    const std::string html = (fs::path(out_dir) / "report.html").string();
    const std::string command = "/usr/bin/python3 '" AAT_SCRIPTS_DIR
                                "/make_report.py' '" + report_json + "' '" +
                                html + "'";
    if (std::system(command.c_str()) != 0) {
      LOG(WARNING) << "report.html not written (python3 with matplotlib "
                      "needed): " << command;
    } else {
      out << "  report: " << html << "\n";
      headline.report_html = html;
    }
  }
  return headline;
}

namespace {

void RunEvaluate(const EvaluateArgs& args) {
  Project project = LoadProject(args.project_path);
  if (!args.calibration_path.empty()) {
    project.calibration = ReadCalibrationYaml(args.calibration_path, project);
  }
  EvaluationRequest request;
  request.project_path = args.project_path;
  request.calibration_path = args.calibration_path;
  request.iso_calibration = args.iso_calibration;
  request.control = args.control;
  request.strict = args.strict;
  request.write_html = !args.no_html;
  RunEvaluation(project, request, args.out_dir, std::cout);
}

}  // namespace

void AddEvaluateCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "evaluate",
      "Direct vs integrated sensor orientation at check points, stereo-model "
      "y-parallaxes, calibration vs truth (report.json, report.html)");
  auto args = std::make_shared<EvaluateArgs>();
  cmd->add_option("project", args->project_path, "project.yaml")->required();
  cmd->add_option("--calibration", args->calibration_path,
                  "System calibration YAML (e.g. from `aat adjust` on "
                  "calibration flights); default: the project's");
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  cmd->add_option("--iso-calibration", args->iso_calibration,
                  "ISO: 0 holds the calibration, 6 or 9 re-estimates that set")
      ->check(CLI::IsMember({"0", "6", "9"}));
  cmd->add_option("--control", args->control,
                  "ISO control points: none, all, or comma-separated names");
  cmd->add_flag("--strict", args->strict,
                "Degenerate calibration parameters are an error");
  cmd->add_flag("--no-html", args->no_html, "Write report.json only");
  cmd->callback([args]() { RunEvaluate(*args); });
}

}  // namespace aat

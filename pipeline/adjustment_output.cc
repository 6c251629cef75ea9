// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/adjustment_output.h"

#include "core/atomic_file.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/json_writer.h"
#include "io/project_io.h"
#include "pipeline/plausibility_output.h"

#include <filesystem>
#include <iomanip>
#include <locale>
#include <map>
#include <sstream>
#include <stdexcept>

namespace aat {

namespace fs = std::filesystem;

namespace {

// Three numbers as CSV fields (",a,b,c"), or three empty fields.
std::string Fields(const std::optional<Eigen::Vector3d>& v, double scale) {
  if (!v) return ",,,";
  std::string out;
  for (int i = 0; i < 3; ++i) out += "," + FormatDouble(scale * (*v)[i]);
  return out;
}

}  // namespace

std::optional<std::set<std::string>> ControlPointSelection(
    const std::string& control, const Project& project) {
  auto trimmed = [](const std::string& text) {
    const size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos) return std::string();
    const size_t last = text.find_last_not_of(" \t");
    return text.substr(first, last - first + 1);
  };
  const std::string value = trimmed(control);
  if (value == "all") return std::nullopt;
  std::set<std::string> names;
  if (value == "none") return names;
  std::stringstream ss(value);
  for (std::string item; std::getline(ss, item, ',');) {
    const std::string name = trimmed(item);
    if (name.empty()) continue;
    const GroundPoint* point = project.FindGroundPoint(name);
    if (point == nullptr) {
      throw std::runtime_error("--control: '" + name +
                               "' is no ground point of the project");
    }
    if (point->role != GroundPointRole::CONTROL) {
      throw std::runtime_error(
          "--control: '" + name +
          "' is a check point (check points never enter an adjustment)");
    }
    names.insert(name);
  }
  return names;
}

void WriteCalibrationEstimates(
    const std::vector<CalibrationParameterEstimate>& estimates,
    JsonWriter* json) {
  json->BeginArray();
  for (const CalibrationParameterEstimate& c : estimates) {
    json->BeginObject();
    json->Key("name").Value(c.name);
    json->Key("unit").Value(c.unit);
    json->Key("value").Value(c.value);
    json->Key("a_priori").Value(c.a_priori);
    json->Key("sigma").Value(c.sigma);
    json->Key("estimated").Value(c.sigma > 0.0);
    json->EndObject();
  }
  json->EndArray();
}

std::string AdjustmentJson(const AdjustmentRequestInfo& request,
                           const Project& project,
                           const BundleAdjustmentSummary& s,
                           const std::vector<std::string>& tie_names,
                           const std::vector<PlausibilityWarning>& plausibility,
                           const std::string& plausibility_failure) {
  std::ostringstream text;
  text.imbue(std::locale::classic());
  JsonWriter json(&text);
  json.BeginObject();
  json.Key("project").Value(fs::absolute(request.project_path).string());
  json.Key("calibration_set").Value(request.calibration_set);
  json.Key("control").Value(request.control);
  json.Key("success").Value(s.success);
  json.Key("message").Value(s.message);
  json.Key("num_images").Value(s.num_images);
  json.Key("num_tie_points").Value(s.num_tie_points);
  json.Key("num_control_points").Value(s.num_control_points);
  json.Key("num_dropped_points").Value(s.num_dropped_points);
  json.Key("num_observations").Value(s.num_residuals);
  json.Key("num_parameters").Value(s.num_parameters);
  json.Key("redundancy").Value(s.redundancy);
  json.Key("sigma0").Value(s.sigma0);
  json.Key("sigma0_um").Value(s.sigma0_um);
  json.Key("image_sigma_um").Value(s.image_sigma_um);
  json.Key("tie_sigma_um").Value(s.tie_sigma_um);
  json.Key("variance_component_iterations")
      .Value(s.num_variance_component_iterations);
  json.Key("sum_of_redundancy_numbers").Value(s.sum_of_redundancy_numbers);
  json.Key("tie_rms_px").Value(s.tie_rms_px);
  json.Key("initial_cost").Value(s.initial_cost);
  json.Key("final_cost").Value(s.final_cost);
  json.Key("num_passes").Value(s.num_passes);
  json.Key("num_iterations").Value(s.num_iterations);
  json.Key("solve_time_s").Value(s.solve_time_s);
  json.Key("covariance_time_s").Value(s.covariance_time_s);
  json.Key("total_time_s").Value(s.total_time_s);
  json.Key("covariance_computed").Value(s.covariance_computed);
  json.Key("residual_groups").BeginArray();
  for (const ResidualGroupStatistics& g : s.groups) {
    json.BeginObject();
    json.Key("group").Value(ObservationGroupName(g.group));
    json.Key("num_observations").Value(g.num_observations);
    json.Key("num_rejected").Value(g.num_rejected);
    json.Key("rms").Value(g.rms);
    json.Key("unit").Value(g.unit);
    json.Key("rms_normalized").Value(g.rms_normalized);
    json.EndObject();
  }
  json.EndArray();
  // Per image: GNSS residual (m, mapping frame), IMU residual (angle unit).
  json.Key("image_residuals").BeginArray();
  for (const ImageGnssImuResiduals& r : s.image_residuals) {
    json.BeginObject();
    json.Key("image").Value(r.image);
    json.Key("strip").Value(static_cast<long long>(r.strip_id));
    json.Key("gnss_m");
    r.gnss_m ? json.Value(*r.gnss_m) : json.Null();
    json.Key("gnss_normalized");
    r.gnss_normalized ? json.Value(*r.gnss_normalized) : json.Null();
    json.Key("imu");
    if (r.imu_rad) {
      json.Value(
          Eigen::Vector3d(FromRadians(r.imu_rad->x(), project.angle_unit),
                          FromRadians(r.imu_rad->y(), project.angle_unit),
                          FromRadians(r.imu_rad->z(), project.angle_unit)));
    } else {
      json.Null();
    }
    json.Key("imu_normalized");
    r.imu_normalized ? json.Value(*r.imu_normalized) : json.Null();
    json.EndObject();
  }
  json.EndArray();
  // Rolling shutter: each image's angular rate during the readout, deg/s in
  // the camera frame (x', y', z'); an empty object for global shutters.
  json.Key("shutter_rates_deg_s").BeginObject();
  for (const auto& [image, rate] : s.shutter_rates_rad_s) {
    json.Key(image).Value(Eigen::Vector3d(
        RadToDeg(rate.x()), RadToDeg(rate.y()), RadToDeg(rate.z())));
  }
  json.EndObject();
  json.Key("calibration");
  WriteCalibrationEstimates(s.calibration, &json);
  json.Key("correlation_parameters").BeginArray();
  for (const std::string& name : s.calibration_correlation_names)
    json.Value(name);
  json.EndArray();
  json.Key("correlation").Value(s.calibration_correlation);
  json.Key("notes").BeginArray();
  for (const std::string& n : s.notes) json.Value(n);
  json.EndArray();
  json.Key("degeneracies").BeginArray();
  for (const std::string& d : s.degeneracies) json.Value(d);
  json.EndArray();
  json.Key("warnings").BeginArray();
  for (const std::string& w : s.warnings) json.Value(w);
  json.EndArray();
  json.Key("rejected").BeginArray();
  for (const RejectedObservation& r : s.rejected) {
    json.BeginObject();
    json.Key("group").Value(ObservationGroupName(r.group));
    json.Key("image").Value(r.image);
    std::string point = r.point;
    if (r.group == ObservationGroup::TIE_IMAGE && point.rfind("tie ", 0) == 0) {
      const PointId id = std::stoull(point.substr(4));
      if (id >= 1 && id <= tie_names.size()) point = tie_names[id - 1];
    }
    json.Key("point").Value(point);
    json.Key("component").Value(r.component);
    json.Key("normalized_residual").Value(r.normalized_residual);
    json.Key("redundancy_number").Value(r.redundancy_number);
    json.Key("stage").Value(r.stage);
    json.Key("action").Value("removed");
    json.EndObject();
  }
  json.EndArray();
  json.Key("plausibility_warnings");
  WritePlausibilityJson(plausibility, &json);
  if (!plausibility_failure.empty())
    json.Key("plausibility_failure").Value(plausibility_failure);
  json.Key("angle_unit").Value(AngleUnitName(project.angle_unit));
  json.EndObject();
  text << "\n";
  return text.str();
}

std::string GnssImuResidualsCsv(const Project& project,
                                const BundleAdjustmentSummary& summary) {
  const std::string unit = AngleUnitName(project.angle_unit);
  std::string out =
      "# aat GNSS/IMU residuals (predicted - observed); GNSS: mapping frame "
      "X east, Y north, Z up, m; IMU: roll, pitch, yaw, " +
      unit + "; w: normalised residuals\n";
  out +=
      "image,strip,vX,vY,vZ,v_norm,wX,wY,wZ,v_roll,v_pitch,v_yaw,w_roll,"
      "w_pitch,w_yaw\n";
  const double angle_scale = FromRadians(1.0, project.angle_unit);
  for (const ImageGnssImuResiduals& r : summary.image_residuals) {
    out += QuoteCsvField(r.image) + "," + std::to_string(r.strip_id);
    out += Fields(r.gnss_m, 1.0);
    out += "," + (r.gnss_m ? FormatDouble(r.gnss_m->norm()) : std::string());
    out += Fields(r.gnss_normalized, 1.0);
    out += Fields(r.imu_rad, angle_scale);
    out += Fields(r.imu_normalized, 1.0);
    out += "\n";
  }
  return out;
}

void WriteAdjustmentReports(
    const std::string& dir,
    const AdjustmentRequestInfo& request,
    const Project& project,
    const BundleAdjustmentSummary& summary,
    const std::vector<std::string>& tie_names,
    const std::vector<PlausibilityWarning>& plausibility,
    const std::string& plausibility_failure) {
  fs::create_directories(dir);
  WriteFileAtomically(dir + "/adjustment.json",
                      AdjustmentJson(request,
                                     project,
                                     summary,
                                     tie_names,
                                     plausibility,
                                     plausibility_failure));
  WriteFileAtomically(dir + "/gnss_imu_residuals.csv",
                      GnssImuResidualsCsv(project, summary));
}

void WriteOrientationAndCalibration(const std::string& dir,
                                    const Project& project,
                                    const BundleAdjustmentSummary& summary,
                                    const BundleAdjustmentResult& result) {
  std::filesystem::create_directories(dir);
  std::vector<OrientationRow> rows;
  for (const AdjustedImage& image : result.images) {
    OrientationRow row;
    row.image_id = image.image_id;
    row.eo = image.eo;
    row.sigma = image.sigma;
    rows.push_back(row);
  }
  WriteOrientationTable(dir + "/orientation.csv", project, rows);
  CalibrationPrecision precision;
  std::vector<double> sigmas;
  for (const std::string& name : summary.calibration_correlation_names) {
    for (const CalibrationParameterEstimate& c : summary.calibration) {
      if (c.name != name) continue;
      const bool angle = c.unit == "rad" || c.unit == "rad/s";
      sigmas.push_back(angle ? FromRadians(c.sigma, project.angle_unit)
                             : c.sigma);
    }
  }
  precision.names = summary.calibration_correlation_names;
  precision.sigma =
      Eigen::Map<const Eigen::VectorXd>(sigmas.data(), sigmas.size());
  precision.correlation = summary.calibration_correlation;
  WriteCalibrationYaml(dir + "/calibration.yaml",
                       project,
                       result.calibration,
                       summary.covariance_computed ? &precision : nullptr);
  // Control points: given minus adjusted coordinates (mapping frame), the
  // rays that entered and whether data snooping rejected the coordinate
  // observation or image measurements.
  std::map<std::string, std::string> rejected;
  for (const RejectedObservation& r : summary.rejected) {
    if (r.group == ObservationGroup::GCP) {
      rejected[r.point] += "coordinates;";
    } else if (r.group == ObservationGroup::CONTROL_IMAGE) {
      rejected[r.point] += r.image + ";";
    }
  }
  std::ostringstream csv;
  csv.imbue(std::locale::classic());
  csv << "# control points: given - adjusted, mapping frame, m\n"
      << "point,rays,dx_m,dy_m,dz_m,rejected\n"
      << std::fixed << std::setprecision(4);
  for (const AdjustedPoint& p : result.points) {
    if (p.kind != AdjustedPointKind::CONTROL) continue;
    const GroundPoint* given = project.FindGroundPoint(p.name);
    if (given == nullptr) continue;
    const Eigen::Vector3d d =
        given->position_in_mapping - p.position_in_mapping;
    csv << p.name << "," << p.num_rays << "," << d.x() << "," << d.y() << ","
        << d.z() << "," << rejected[p.name] << "\n";
  }
  WriteFileAtomically(dir + "/control_points.csv", csv.str());
}

}  // namespace aat

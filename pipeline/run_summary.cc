// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/run_summary.h"

#include "io/csv.h"
#include "pipeline/plausibility_output.h"

#include <yaml-cpp/yaml.h>

#include <iomanip>
#include <locale>
#include <map>
#include <sstream>

namespace aat {
namespace {

std::string Vec(const Eigen::Vector3d& v, int digits) {
  return "[" + FormatFixed(v.x(), digits) + ", " + FormatFixed(v.y(), digits) +
         ", " + FormatFixed(v.z(), digits) + "]";
}

}  // namespace

// DIR/summary.yaml: the headline figures (read back when the later stages
// are skipped) and the calibration against the simulator's truth.
std::string SummaryYaml(
    const RunPipelineSummary& s,
    const BundleAdjustmentSummary& adjustment,
    const std::optional<SystemCalibration>& truth,
    const std::vector<std::pair<std::string, Eigen::Vector3d>>&
        gnss_residuals) {
  std::string y = "# aat run: headline figures\n";
  y += "num_images: " + std::to_string(s.num_images) + "\n";
  y += "num_oriented_images: " + std::to_string(s.num_oriented_images) + "\n";
  y += "num_tie_points: " + std::to_string(s.num_tie_points) + "\n";
  y += "sigma0: " + FormatFixed(s.sigma0, 6) + "\n";
  y += "sigma0_um: " + FormatFixed(s.sigma0_um, 4) + "\n";
  y += "tie_sigma_um: " + FormatFixed(s.tie_sigma_um, 4) + "\n";
  y += "tie_sigma_px: " + FormatFixed(s.tie_sigma_px, 4) + "\n";
  y += std::string("tie_sigma_estimated: ") +
       (s.tie_sigma_estimated ? "true" : "false") + "\n";
  y += "# a-posteriori sigma0 per observation group (v'Pv / redundancy)\n";
  y += "group_sigma0:\n";
  for (const auto& [group, sigma0] : s.group_sigma0)
    y += "  " + group + ": " + FormatFixed(sigma0, 4) + "\n";
  y += "reprojection_rms_px: " + FormatFixed(s.reprojection_rms_px, 4) + "\n";
  y += "num_check_points: " + std::to_string(s.num_check_points) + "\n";
  // Figures that were not computed are null, with the reason, never zeros.
  const bool icps = s.num_check_points > 0;
  auto icp_figure = [&](const char* key,
                        bool computed,
                        const Eigen::Vector3d& v,
                        const char* why_not) {
    y += std::string(key) + ": " +
         (computed ? Vec(v, 5) : std::string("null  # ") + why_not) + "\n";
  };
  icp_figure("dso_icp_rms_m", icps, s.dso_icp_rms_m, "no check points");
  y += std::string("has_iso: ") + (s.has_iso ? "true" : "false") + "\n";
  const char* no_iso = icps ? "no ISO adjustment" : "no check points";
  icp_figure("iso_icp_rms_m", icps && s.has_iso, s.iso_icp_rms_m, no_iso);
  icp_figure("iso_icp_predicted_rms_m",
             icps && s.has_iso,
             s.iso_icp_predicted_rms_m,
             no_iso);
  y += "aat_label: '" + s.aat_label + "'\n";
  const char* no_aat =
      icps ? "no adjustment with control points" : "no check points";
  icp_figure(
      "aat_icp_rms_m", icps && !s.aat_label.empty(), s.aat_icp_rms_m, no_aat);
  icp_figure("aat_icp_predicted_rms_m",
             icps && !s.aat_label.empty(),
             s.aat_icp_predicted_rms_m,
             no_aat);
  y += "report_json: '" + s.report_json + "'\n";
  y += "report_html: '" + s.report_html + "'\n";
  y += "geopackage: '" + s.geopackage + "'\n";
  y += "colmap_dir: '" + s.colmap_dir + "'\n";
  y += PlausibilityYaml(s.warnings, s.success ? "" : s.message);
  y += "# value, sigma and truth in the parameter's unit (rad, m, s, mm)\n";
  y += "calibration:\n";
  for (const CalibrationParameterEstimate& c : adjustment.calibration) {
    y += "  - {name: " + c.name + ", unit: '" + c.unit +
         "', value: " + FormatDouble(c.value) +
         ", sigma: " + FormatDouble(c.sigma);
    if (truth) {
      std::optional<double> t;
      const std::map<std::string, double> known = {
          {"boresight_roll", truth->boresight_rpy_rad.x()},
          {"boresight_pitch", truth->boresight_rpy_rad.y()},
          {"boresight_yaw", truth->boresight_rpy_rad.z()},
          {"gnss_shift_x", truth->gnss_shift_m.x()},
          {"gnss_shift_y", truth->gnss_shift_m.y()},
          {"gnss_shift_z", truth->gnss_shift_m.z()},
          {"time_offset", truth->time_offset_s}};
      const auto it = known.find(c.name);
      if (it != known.end()) y += ", truth: " + FormatDouble(it->second);
    }
    y += "}\n";
  }
  y += "gnss_residuals:\n";
  for (const ResidualGroupStatistics& g : adjustment.groups) {
    if (g.group != ObservationGroup::GNSS) continue;
    y += "  rms_m: " +
         Vec(g.rms.size() == 3 ? Eigen::Vector3d(g.rms)
                               : Eigen::Vector3d::Zero(),
             4) +
         "\n";
  }
  // Per image: adjusted projection centre minus the GNSS-derived one (a-priori
  // calibration; includes any estimated GNSS shift), mapping frame, m.
  y += "  per_image_m:\n";
  for (const auto& [name, d] : gnss_residuals) {
    y += "    '" + name + "': " + Vec(d, 4) + "\n";
  }
  return y;
}

void ReadSummaryYaml(const std::string& path, RunPipelineSummary* s) {
  const YAML::Node n = YAML::LoadFile(path);
  // null (not computed): zeros in memory, where num_check_points, has_iso
  // and aat_label say what was computed.
  auto vec = [&](const char* key) {
    if (!n[key] || n[key].IsNull()) return Eigen::Vector3d::Zero().eval();
    const auto v = n[key].as<std::vector<double>>();
    return Eigen::Vector3d(v.at(0), v.at(1), v.at(2));
  };
  s->num_images = n["num_images"].as<int>();
  s->num_oriented_images = n["num_oriented_images"].as<int>();
  s->num_tie_points = n["num_tie_points"].as<int>();
  s->sigma0 = n["sigma0"].as<double>();
  s->sigma0_um = n["sigma0_um"].as<double>();
  s->tie_sigma_um = n["tie_sigma_um"].as<double>();
  s->reprojection_rms_px = n["reprojection_rms_px"].as<double>();
  s->num_check_points = n["num_check_points"].as<int>();
  s->dso_icp_rms_m = vec("dso_icp_rms_m");
  s->has_iso = !n["has_iso"] || n["has_iso"].as<bool>();
  s->iso_icp_rms_m = vec("iso_icp_rms_m");
  s->iso_icp_predicted_rms_m = vec("iso_icp_predicted_rms_m");
  if (n["tie_sigma_px"]) s->tie_sigma_px = n["tie_sigma_px"].as<double>();
  if (n["tie_sigma_estimated"])
    s->tie_sigma_estimated = n["tie_sigma_estimated"].as<bool>();
  if (n["group_sigma0"]) {
    for (const auto& g : n["group_sigma0"])
      s->group_sigma0[g.first.as<std::string>()] = g.second.as<double>();
  }
  if (n["aat_label"]) {
    s->aat_label = n["aat_label"].as<std::string>();
    s->aat_icp_rms_m = vec("aat_icp_rms_m");
    s->aat_icp_predicted_rms_m = vec("aat_icp_predicted_rms_m");
  }
  s->report_json = n["report_json"].as<std::string>();
  s->report_html = n["report_html"].as<std::string>();
  if (n["geopackage"]) s->geopackage = n["geopackage"].as<std::string>();
  s->colmap_dir = n["colmap_dir"].as<std::string>();
  s->warnings = PlausibilityFromYaml(n["warnings"]);
}

std::string RunPipelineSummary::BriefReport() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed;
  s << "run: " << (success ? "done" : "FAILED: " + message) << " in "
    << std::setprecision(1) << total_seconds << " s\n";
  s << "  images oriented: " << num_oriented_images << " of " << num_images
    << ", tie points: " << num_tie_points << "\n";
  s << std::setprecision(3) << "  sigma0: " << sigma0 << " (" << sigma0_um
    << " um a posteriori), reprojection RMS " << reprojection_rms_px
    << " px, tie sigma " << tie_sigma_um << " um = " << tie_sigma_px << " px ("
    << (tie_sigma_estimated ? "estimated" : "stated") << ")\n";
  if (!group_sigma0.empty()) {
    s << "  sigma0 by group:";
    for (const auto& [group, value] : group_sigma0)
      s << " " << group << " " << value;
    s << "\n";
  }
  if (num_check_points > 0) {
    s << "  ICP RMS X/Y/Z [m]: DSO " << dso_icp_rms_m.transpose();
    if (has_iso) {
      s << " | ISO (no GCPs) " << iso_icp_rms_m.transpose() << " (predicted "
        << iso_icp_predicted_rms_m.transpose() << ")";
    } else {
      s << " | ISO (no GCPs) not determinable (no datum without GCPs)";
    }
    if (!aat_label.empty()) {
      s << " | " << aat_label << " " << aat_icp_rms_m.transpose()
        << " (predicted " << aat_icp_predicted_rms_m.transpose() << ")";
    }
    s << ", " << num_check_points << " ICPs\n";
  } else {
    s << "  check points: none\n";
  }
  if (!report_json.empty()) s << "  report: " << report_json << "\n";
  if (!report_html.empty()) s << "  report: " << report_html << "\n";
  if (!geopackage.empty()) s << "  GIS layers: " << geopackage << "\n";
  if (!colmap_dir.empty()) s << "  COLMAP model: " << colmap_dir << "\n";
  for (const PlausibilityWarning& w : warnings)
    s << "  " << PlausibilitySeverityName(w.severity) << ": " << w.code << ": "
      << w.message << "\n";
  return s.str();
}

}  // namespace aat

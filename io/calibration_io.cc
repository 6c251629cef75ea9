// SPDX-License-Identifier: BSD-3-Clause
// Calibration YAML reader/writer (docs/project-file.md, "Calibration YAML").
#include "core/atomic_file.h"
#include "core/logging.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "io/yaml_utils.h"

#include <cmath>
#include <set>

namespace aat {

namespace {

// Keys of the interior corrections, in CameraParam order, with their units.
const char* const kInteriorKeys[kNumCameraParams] = {
    "dc_mm", "dx0_mm", "dy0_mm", "dk1", "dk2", "dk3", "dp1", "dp2"};

std::string Vec(const Eigen::VectorXd& v) { return YamlFlowSequence(v); }

// The angle unit of a calibration file: its own `angle_unit`, else the
// project's.
AngleUnit FileAngleUnit(const YamlReader& yaml,
                        const YAML::Node& root,
                        AngleUnit fallback) {
  const YAML::Node node = root["angle_unit"];
  if (!node.IsDefined()) return fallback;
  const std::string name = yaml.String(node, "angle_unit");
  const std::optional<AngleUnit> unit = ParseAngleUnit(name);
  if (!unit) {
    yaml.Fail(node,
              "angle_unit",
              "unknown angle unit '" + name + "' (known: deg, gon, rad)");
  }
  return *unit;
}

}  // namespace

void WriteCalibrationYaml(const std::string& path,
                          const Project& project,
                          const SystemCalibration& calibration,
                          const CalibrationPrecision* precision) {
  const AngleUnit unit = project.angle_unit;
  const double per_rad = 1.0 / RadiansPerUnit(unit);
  std::string out;
  out +=
      "# aat system calibration (docs/project-file.md, \"Calibration YAML\")\n";
  out += "angle_unit: " + AngleUnitName(unit) + "\n";
  out += "# boresight misalignment (droll, dpitch, dyaw) about the body axes\n";
  out +=
      "boresight_rpy: " + Vec(per_rad * calibration.boresight_rpy_rad) + "\n";
  out += "gnss_shift_m: " + Vec(calibration.gnss_shift_m) + "\n";
  out += "lever_arm_correction_m: " + Vec(calibration.lever_arm_correction_m) +
         "\n";
  out += "time_offset_s: " + FormatDouble(calibration.time_offset_s) + "\n";
  out += "interior:";
  if (calibration.interior_corrections.empty()) out += " []";
  out += "\n";
  for (const auto& [camera_id, correction] : calibration.interior_corrections) {
    out += "  - camera: " + std::to_string(camera_id) + "\n";
    for (int k = 0; k < kNumCameraParams; ++k) {
      out += std::string("    ") + kInteriorKeys[k] + ": " +
             FormatDouble(correction[k]) + "\n";
    }
  }
  out += "strips:";
  if (calibration.strips.empty()) out += " []";
  out += "\n";
  for (const auto& [strip_id, s] : calibration.strips) {
    out += "  - strip: " + std::to_string(strip_id) + "\n";
    out += "    t0_s: " + FormatDouble(s.t0_s) + "\n";
    out += "    gnss_shift_m: " + Vec(s.gnss_shift_m) + "\n";
    out += "    gnss_drift_m_per_s: " + Vec(s.gnss_drift_m_per_s) + "\n";
    out += "    attitude_shift: " + Vec(per_rad * s.attitude_shift_rad) + "\n";
    out += "    attitude_drift_per_s: " +
           Vec(per_rad * s.attitude_drift_rad_per_s) + "\n";
  }
  if (precision != nullptr) {
    const int n = static_cast<int>(precision->names.size());
    THROW_CHECK_EQ(precision->sigma.size(), n);
    THROW_CHECK_EQ(precision->correlation.rows(), n);
    THROW_CHECK_EQ(precision->correlation.cols(), n);
    out += "precision:\n  parameters: [";
    for (int i = 0; i < n; ++i) {
      out += (i ? ", " : "") + YamlQuoted(precision->names[i]);
    }
    out += "]\n  sigma: " + Vec(precision->sigma) + "\n  correlation:\n";
    for (int i = 0; i < n; ++i) {
      out += "    - " + Vec(precision->correlation.row(i).transpose()) + "\n";
    }
  }
  WriteFileAtomically(path, out);
}

SystemCalibration ReadCalibrationYaml(const std::string& path,
                                      const Project& project) {
  const YamlReader yaml(path);
  const YAML::Node root = yaml.Load();
  yaml.CheckMap(root,
                "",
                {"angle_unit",
                 "boresight_rpy",
                 "gnss_shift_m",
                 "lever_arm_correction_m",
                 "time_offset_s",
                 "interior",
                 "strips",
                 "precision"});
  const AngleUnit unit = FileAngleUnit(yaml, root, project.angle_unit);
  const double rad_per_unit = RadiansPerUnit(unit);
  SystemCalibration c;
  if (const YAML::Node n = root["boresight_rpy"]; n.IsDefined()) {
    c.boresight_rpy_rad = rad_per_unit * yaml.Vector3(n, "boresight_rpy");
  }
  if (const YAML::Node n = root["gnss_shift_m"]; n.IsDefined()) {
    c.gnss_shift_m = yaml.Vector3(n, "gnss_shift_m");
  }
  if (const YAML::Node n = root["lever_arm_correction_m"]; n.IsDefined()) {
    c.lever_arm_correction_m = yaml.Vector3(n, "lever_arm_correction_m");
  }
  if (const YAML::Node n = root["time_offset_s"]; n.IsDefined()) {
    c.time_offset_s = yaml.Double(n, "time_offset_s");
  }
  if (const YAML::Node list = root["interior"];
      list.IsDefined() && !list.IsNull()) {
    if (!list.IsSequence()) yaml.Fail(list, "interior", "expected a list");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string f = "interior[" + std::to_string(i) + "]";
      const YAML::Node item = list[i];
      yaml.CheckMap(item,
                    f,
                    {"camera",
                     kInteriorKeys[0],
                     kInteriorKeys[1],
                     kInteriorKeys[2],
                     kInteriorKeys[3],
                     kInteriorKeys[4],
                     kInteriorKeys[5],
                     kInteriorKeys[6],
                     kInteriorKeys[7]});
      const YAML::Node id_node = yaml.Require(item, "camera", f + ".camera");
      const long long id = yaml.Integer(id_node, f + ".camera");
      if (id < 1 || project.cameras.count(static_cast<CameraId>(id)) == 0) {
        yaml.Fail(
            id_node, f + ".camera", "unknown camera id " + std::to_string(id));
      }
      const CameraId camera_id = static_cast<CameraId>(id);
      if (c.interior_corrections.count(camera_id) > 0) {
        yaml.Fail(id_node,
                  f + ".camera",
                  "camera " + std::to_string(id) + " appears twice");
      }
      Eigen::Matrix<double, kNumCameraParams, 1> correction =
          Eigen::Matrix<double, kNumCameraParams, 1>::Zero();
      for (int k = 0; k < kNumCameraParams; ++k) {
        if (const YAML::Node v = item[kInteriorKeys[k]]; v.IsDefined()) {
          correction[k] = yaml.Double(v, f + "." + kInteriorKeys[k]);
        }
      }
      c.interior_corrections[camera_id] = correction;
    }
  }
  if (const YAML::Node list = root["strips"];
      list.IsDefined() && !list.IsNull()) {
    if (!list.IsSequence()) yaml.Fail(list, "strips", "expected a list");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string f = "strips[" + std::to_string(i) + "]";
      const YAML::Node item = list[i];
      yaml.CheckMap(item,
                    f,
                    {"strip",
                     "t0_s",
                     "gnss_shift_m",
                     "gnss_drift_m_per_s",
                     "attitude_shift",
                     "attitude_drift_per_s"});
      const YAML::Node id_node = yaml.Require(item, "strip", f + ".strip");
      const long long id = yaml.Integer(id_node, f + ".strip");
      if (id < 1 || id > 1000000000) {
        yaml.Fail(id_node, f + ".strip", "must be an integer >= 1");
      }
      const StripId strip_id = static_cast<StripId>(id);
      if (c.strips.count(strip_id) > 0) {
        yaml.Fail(id_node,
                  f + ".strip",
                  "strip " + std::to_string(id) + " appears twice");
      }
      StripSystematics s;
      if (const YAML::Node v = item["t0_s"]; v.IsDefined()) {
        s.t0_s = yaml.Double(v, f + ".t0_s");
      }
      if (const YAML::Node v = item["gnss_shift_m"]; v.IsDefined()) {
        s.gnss_shift_m = yaml.Vector3(v, f + ".gnss_shift_m");
      }
      if (const YAML::Node v = item["gnss_drift_m_per_s"]; v.IsDefined()) {
        s.gnss_drift_m_per_s = yaml.Vector3(v, f + ".gnss_drift_m_per_s");
      }
      if (const YAML::Node v = item["attitude_shift"]; v.IsDefined()) {
        s.attitude_shift_rad =
            rad_per_unit * yaml.Vector3(v, f + ".attitude_shift");
      }
      if (const YAML::Node v = item["attitude_drift_per_s"]; v.IsDefined()) {
        s.attitude_drift_rad_per_s =
            rad_per_unit * yaml.Vector3(v, f + ".attitude_drift_per_s");
      }
      c.strips[strip_id] = s;
    }
  }
  // Validated here so that a broken precision block is reported even by
  // readers that only need the calibration.
  ReadCalibrationPrecision(path);
  return c;
}

std::optional<CalibrationPrecision> ReadCalibrationPrecision(
    const std::string& path) {
  const YamlReader yaml(path);
  const YAML::Node root = yaml.Load();
  const YAML::Node node = root.IsMap() ? root["precision"] : YAML::Node();
  if (!node.IsDefined() || node.IsNull()) return std::nullopt;
  yaml.CheckMap(node, "precision", {"parameters", "sigma", "correlation"});
  const YAML::Node names =
      yaml.Require(node, "parameters", "precision.parameters");
  if (!names.IsSequence()) {
    yaml.Fail(names, "precision.parameters", "expected a list of names");
  }
  CalibrationPrecision precision;
  std::set<std::string> seen;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string f = "precision.parameters[" + std::to_string(i) + "]";
    precision.names.push_back(yaml.String(names[i], f));
    if (!seen.insert(precision.names.back()).second) {
      yaml.Fail(names[i],
                f,
                "parameter '" + precision.names.back() + "' appears twice");
    }
  }
  const int n = static_cast<int>(precision.names.size());
  const YAML::Node sigma = yaml.Require(node, "sigma", "precision.sigma");
  precision.sigma = yaml.Vector(sigma, "precision.sigma", n);
  if ((precision.sigma.array() < 0.0).any()) {
    yaml.Fail(sigma, "precision.sigma", "must be >= 0");
  }
  const YAML::Node corr =
      yaml.Require(node, "correlation", "precision.correlation");
  precision.correlation = yaml.Matrix(corr, "precision.correlation", n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double r = precision.correlation(i, j);
      if (std::abs(r) > 1.0 + 1e-9 ||
          std::abs(r - precision.correlation(j, i)) > 1e-9 ||
          (i == j && std::abs(r - 1.0) > 1e-9)) {
        yaml.Fail(corr[i],
                  "precision.correlation",
                  "not a correlation matrix (symmetric, unit diagonal, "
                  "|rho| <= 1)");
      }
    }
  }
  return precision;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// project.yaml (docs/project-file.md): keys, paths, cameras, mounting,
// lever arm, stochastic model, strips.
#include "io/project_yaml.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"
#include "io/exif_reader.h"

#include <Eigen/LU>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <utility>

namespace aat {

namespace {

namespace fs = std::filesystem;

class ProjectYamlParser {
 public:
  ProjectYamlParser(const std::string& yaml_path, Project* project)
      : result_(yaml_path), project_(*project) {
    project_.path = yaml_path;
    project_.base_dir = fs::path(yaml_path).parent_path().string();
  }

  ProjectYaml Parse() && {
    ParseYaml();
    return std::move(result_);
  }

 private:
  static Eigen::Matrix3d DjiGimbalMounting() { return DjiGimbalFromCamera(); }

  std::string Resolve(const YAML::Node& node, const std::string& field) {
    const std::string value = result_.yaml.String(node, field);
    if (value.empty()) result_.yaml.Fail(node, field, "empty path");
    const fs::path path(value);
    if (path.is_absolute() || project_.base_dir.empty()) return path.string();
    return (fs::path(project_.base_dir) / path).string();
  }

  void ParseYaml() {
    result_.root = result_.yaml.Load();
    result_.yaml.CheckMap(result_.root,
                          "",
                          {"crs",
                           "angle_unit",
                           "origin",
                           "images",
                           "gnss_imu",
                           "geo",
                           "ground_points",
                           "image_measurements",
                           "gcp_list",
                           "check_points",
                           "tie_points",
                           "calibration",
                           "cameras",
                           "mounting",
                           "lever_arm",
                           "stochastic_model",
                           "strips"});
    const YAML::Node crs = result_.yaml.Require(result_.root, "crs", "crs");
    project_.crs = result_.yaml.String(crs, "crs");
    if (!MappingFrame::IsLocalCrs(project_.crs)) {
      try {
        result_.crs = std::make_unique<CrsTransformer>(project_.crs);
      } catch (const std::invalid_argument& e) {
        result_.yaml.Fail(crs,
                          "crs",
                          std::string(e.what()) +
                              " (use EPSG:xxxx, a PROJ CRS string, or local)");
      }
    }
    if (const YAML::Node unit = result_.root["angle_unit"]; unit.IsDefined()) {
      const std::string name = result_.yaml.String(unit, "angle_unit");
      const std::optional<AngleUnit> parsed = ParseAngleUnit(name);
      if (!parsed) {
        result_.yaml.Fail(
            unit,
            "angle_unit",
            "unknown angle unit '" + name + "' (known: deg, gon, rad)");
      }
      project_.angle_unit = *parsed;
    }
    if (const YAML::Node origin = result_.root["origin"]; origin.IsDefined()) {
      const Eigen::Vector3d value = result_.yaml.Vector3(origin, "origin");
      if (std::abs(value.x()) > 90.0 || std::abs(value.y()) > 360.0) {
        result_.yaml.Fail(origin,
                          "origin",
                          "expected [lat_deg, lon_deg, h_m] with |lat| <= 90");
      }
      result_.origin = value;
    }
    if (const YAML::Node n = result_.root["images"]; n.IsDefined()) {
      project_.images_dir = Resolve(n, "images");
      if (!fs::is_directory(project_.images_dir)) {
        result_.yaml.Fail(
            n, "images", "no such folder: " + project_.images_dir);
      }
    }
    const auto path_of = [this](const char* key, std::string* out) {
      if (const YAML::Node n = result_.root[key]; n.IsDefined()) {
        *out = Resolve(n, key);
        if (!fs::is_regular_file(*out))
          result_.yaml.Fail(n, key, "no such file: " + *out);
      }
    };
    path_of("gnss_imu", &project_.gnss_imu_path);
    path_of("ground_points", &project_.ground_points_path);
    path_of("image_measurements", &project_.measurements_path);
    path_of("gcp_list", &project_.gcp_list_path);
    path_of("tie_points", &project_.tie_points_path);
    path_of("calibration", &result_.calibration_path);
    if (const YAML::Node n = result_.root["geo"]; n.IsDefined()) {
      if (result_.yaml.String(n, "geo") == "none") {
        result_.geo_disabled = true;
      } else {
        path_of("geo", &result_.geo_path);
      }
      if (!result_.geo_disabled && !project_.gnss_imu_path.empty()) {
        result_.yaml.Fail(n, "geo", "give either gnss_imu or geo, not both");
      }
      if (!result_.geo_disabled && project_.images_dir.empty()) {
        result_.yaml.Fail(
            n, "geo", "needs images (the folder the file describes)");
      }
    }
    if (!project_.gcp_list_path.empty() &&
        (!project_.ground_points_path.empty() ||
         !project_.measurements_path.empty())) {
      result_.yaml.Fail(
          result_.root["gcp_list"],
          "gcp_list",
          "give either gcp_list or ground_points/image_measurements");
    }
    if (!project_.measurements_path.empty() &&
        project_.ground_points_path.empty()) {
      result_.yaml.Fail(result_.root["image_measurements"],
                        "image_measurements",
                        "needs ground_points");
    }
    if (project_.gnss_imu_path.empty() && project_.images_dir.empty()) {
      result_.yaml.Fail(
          result_.root, "gnss_imu", "give gnss_imu or images (or both)");
    }
    if (const YAML::Node cameras = result_.root["cameras"];
        cameras.IsDefined()) {
      if (!cameras.IsSequence() || cameras.size() == 0) {
        result_.yaml.Fail(
            cameras, "cameras", "expected a non-empty list of cameras");
      }
      for (size_t i = 0; i < cameras.size(); ++i) {
        ParseCamera(cameras[i], "cameras[" + std::to_string(i) + "]");
      }
    }
    if (const YAML::Node n = result_.root["mounting"]; n.IsDefined())
      ParseMounting(n);
    if (const YAML::Node n = result_.root["lever_arm"]; n.IsDefined())
      ParseLeverArm(n);
    if (const YAML::Node n = result_.root["stochastic_model"]; n.IsDefined()) {
      ParseStochasticModel(n);
    }
    if (const YAML::Node n = result_.root["strips"]; n.IsDefined()) {
      result_.yaml.CheckMap(
          n, "strips", {"max_heading_change_deg", "max_time_gap_s"});
      if (const YAML::Node v = n["max_heading_change_deg"]; v.IsDefined()) {
        project_.strip_options.max_heading_change_rad = DegToRad(
            result_.yaml.PositiveDouble(v, "strips.max_heading_change_deg"));
      }
      if (const YAML::Node v = n["max_time_gap_s"]; v.IsDefined()) {
        project_.strip_options.max_time_gap_s =
            result_.yaml.PositiveDouble(v, "strips.max_time_gap_s");
      }
    }
  }

  void ParseCamera(const YAML::Node& node, const std::string& field) {
    result_.yaml.CheckMap(node,
                          field,
                          {"id",
                           "name",
                           "camera_constant_mm",
                           "principal_point_mm",
                           "pixel_pitch_mm",
                           "image_size_px",
                           "distortion",
                           "rolling_shutter_readout_ms",
                           "sigma"});
    Camera camera;
    const YAML::Node id = result_.yaml.Require(node, "id", field + ".id");
    const long long id_value = result_.yaml.Integer(id, field + ".id");
    if (id_value < 1 || id_value >= static_cast<long long>(kInvalidCameraId)) {
      result_.yaml.Fail(id, field + ".id", "must be an integer >= 1");
    }
    camera.camera_id = static_cast<CameraId>(id_value);
    if (project_.cameras.count(camera.camera_id) > 0) {
      result_.yaml.Fail(
          id,
          field + ".id",
          "camera id " + std::to_string(id_value) + " appears twice");
    }
    if (const YAML::Node n = node["name"]; n.IsDefined()) {
      camera.name = result_.yaml.String(n, field + ".name");
    }
    camera.camera_constant_mm = result_.yaml.PositiveDouble(
        result_.yaml.Require(
            node, "camera_constant_mm", field + ".camera_constant_mm"),
        field + ".camera_constant_mm");
    if (const YAML::Node n = node["principal_point_mm"]; n.IsDefined()) {
      camera.principal_point_mm =
          result_.yaml.Vector(n, field + ".principal_point_mm", 2);
    }
    camera.pixel_pitch_mm = result_.yaml.PositiveDouble(
        result_.yaml.Require(node, "pixel_pitch_mm", field + ".pixel_pitch_mm"),
        field + ".pixel_pitch_mm");
    const std::string size_field = field + ".image_size_px";
    const YAML::Node size =
        result_.yaml.Require(node, "image_size_px", size_field);
    if (!size.IsSequence() || size.size() != 2) {
      result_.yaml.Fail(size, size_field, "expected [width, height]");
    }
    for (int i = 0; i < 2; ++i) {
      const long long v = result_.yaml.Integer(
          size[i], size_field + "[" + std::to_string(i) + "]");
      if (v < 1 || v > 1000000) {
        result_.yaml.Fail(size[i], size_field, "must be an integer > 0");
      }
      (i == 0 ? camera.width_px : camera.height_px) = static_cast<int>(v);
    }
    if (const YAML::Node r = node["rolling_shutter_readout_ms"];
        r.IsDefined()) {
      camera.rolling_shutter_readout_s =
          1e-3 * result_.yaml.NonNegativeDouble(
                     r, field + ".rolling_shutter_readout_ms");
    }
    if (const YAML::Node d = node["distortion"]; d.IsDefined()) {
      const std::string f = field + ".distortion";
      result_.yaml.CheckMap(d, f, {"k1", "k2", "k3", "p1", "p2"});
      double* targets[5] = {
          &camera.k1, &camera.k2, &camera.k3, &camera.p1, &camera.p2};
      const char* names[5] = {"k1", "k2", "k3", "p1", "p2"};
      for (int i = 0; i < 5; ++i) {
        if (const YAML::Node v = d[names[i]]; v.IsDefined()) {
          *targets[i] = result_.yaml.Double(v, f + "." + names[i]);
        }
      }
    }
    if (const YAML::Node s = node["sigma"]; s.IsDefined()) {
      const std::string f = field + ".sigma";
      result_.yaml.CheckMap(s,
                            f,
                            {"camera_constant_mm",
                             "principal_point_mm",
                             "k1",
                             "k2",
                             "k3",
                             "p1",
                             "p2"});
      if (const YAML::Node v = s["camera_constant_mm"]; v.IsDefined()) {
        camera.sigma[kParamC] =
            result_.yaml.NonNegativeDouble(v, f + ".camera_constant_mm");
      }
      if (const YAML::Node v = s["principal_point_mm"]; v.IsDefined()) {
        camera.sigma[kParamX0] = camera.sigma[kParamY0] =
            result_.yaml.NonNegativeDouble(v, f + ".principal_point_mm");
      }
      const char* names[5] = {"k1", "k2", "k3", "p1", "p2"};
      for (int i = 0; i < 5; ++i) {
        if (const YAML::Node v = s[names[i]]; v.IsDefined()) {
          camera.sigma[kParamK1 + i] =
              result_.yaml.NonNegativeDouble(v, f + "." + names[i]);
        }
      }
    }
    if (result_.first_camera_id == kInvalidCameraId) {
      result_.first_camera_id = camera.camera_id;
    }
    project_.cameras[camera.camera_id] = camera;
  }

  void ParseMounting(const YAML::Node& node) {
    result_.yaml.CheckMap(node, "mounting", {"preset", "body_from_camera"});
    const YAML::Node preset = node["preset"];
    const YAML::Node matrix = node["body_from_camera"];
    if (preset.IsDefined() == matrix.IsDefined()) {
      result_.yaml.Fail(
          node, "mounting", "give exactly one of preset, body_from_camera");
    }
    result_.mounting_given = true;
    if (preset.IsDefined()) {
      const std::string name = result_.yaml.String(preset, "mounting.preset");
      if (name == "aerial") {
        project_.nominal_body_from_camera = DefaultBodyFromCameraMounting();
      } else if (name == "dji_gimbal") {
        project_.nominal_body_from_camera = DjiGimbalMounting();
      } else {
        result_.yaml.Fail(
            preset,
            "mounting.preset",
            "unknown preset '" + name + "' (known: aerial, dji_gimbal)");
      }
      return;
    }
    const Eigen::Matrix3d r =
        result_.yaml.Matrix(matrix, "mounting.body_from_camera", 3, 3);
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        r.determinant() < 0.0) {
      result_.yaml.Fail(matrix,
                        "mounting.body_from_camera",
                        "not a proper rotation matrix (R^T R = I, det R = +1, "
                        "to 1e-6)");
    }
    project_.nominal_body_from_camera = r;
  }

  void ParseLeverArm(const YAML::Node& node) {
    result_.yaml.CheckMap(node, "lever_arm", {"offset_m", "frame", "sigma_m"});
    if (const YAML::Node n = node["offset_m"]; n.IsDefined()) {
      project_.lever_arm.offset_m =
          result_.yaml.Vector3(n, "lever_arm.offset_m");
    }
    if (const YAML::Node n = node["frame"]; n.IsDefined()) {
      const std::string frame = result_.yaml.String(n, "lever_arm.frame");
      if (frame == "body") {
        project_.lever_arm.frame = LeverArmFrame::BODY;
      } else if (frame == "camera") {
        project_.lever_arm.frame = LeverArmFrame::CAMERA;
      } else {
        result_.yaml.Fail(
            n,
            "lever_arm.frame",
            "unknown frame '" + frame + "' (known: body, camera)");
      }
    }
    if (const YAML::Node n = node["sigma_m"]; n.IsDefined()) {
      const Eigen::Vector3d sigma =
          result_.yaml.Vector3(n, "lever_arm.sigma_m");
      if ((sigma.array() < 0.0).any()) {
        result_.yaml.Fail(n, "lever_arm.sigma_m", "must be >= 0");
      }
      project_.lever_arm.sigma_m = sigma;
    }
  }

  Eigen::Vector3d PositiveVector3(const YAML::Node& node,
                                  const std::string& field) {
    const Eigen::Vector3d v = result_.yaml.Vector3(node, field);
    if (!(v.array() > 0.0).all()) result_.yaml.Fail(node, field, "must be > 0");
    return v;
  }

  void ParseStochasticModel(const YAML::Node& node) {
    const std::string f = "stochastic_model";
    result_.yaml.CheckMap(node,
                          f,
                          {"image_sigma_um",
                           "gcp_sigma_xy_m",
                           "gcp_sigma_z_m",
                           "gnss_sigma_m",
                           "imu_sigma_mgon",
                           "imu_sigma_deg",
                           "imu_sigma_urad"});
    StochasticModel& s = project_.stochastic;
    if (const YAML::Node n = node["image_sigma_um"]; n.IsDefined()) {
      s.image_sigma_mm =
          1e-3 * result_.yaml.PositiveDouble(n, f + ".image_sigma_um");
      result_.image_sigma_given = true;
    }
    if (const YAML::Node n = node["gcp_sigma_xy_m"]; n.IsDefined()) {
      s.gcp_sigma_xy_m = result_.yaml.PositiveDouble(n, f + ".gcp_sigma_xy_m");
    }
    if (const YAML::Node n = node["gcp_sigma_z_m"]; n.IsDefined()) {
      s.gcp_sigma_z_m = result_.yaml.PositiveDouble(n, f + ".gcp_sigma_z_m");
    }
    if (const YAML::Node n = node["gnss_sigma_m"]; n.IsDefined()) {
      s.gnss_sigma_m = PositiveVector3(n, f + ".gnss_sigma_m");
      result_.gnss_sigma_given = true;
    }
    int imu_keys = 0;
    const std::pair<const char*, double> imu_units[3] = {
        {"imu_sigma_mgon", MgonToRad(1.0)},
        {"imu_sigma_deg", DegToRad(1.0)},
        {"imu_sigma_urad", 1e-6}};
    for (const auto& [key, rad_per_unit] : imu_units) {
      if (const YAML::Node n = node[key]; n.IsDefined()) {
        if (++imu_keys > 1) {
          result_.yaml.Fail(n,
                            f + "." + key,
                            "give only one of imu_sigma_mgon, imu_sigma_deg, "
                            "imu_sigma_urad");
        }
        s.imu_sigma_rad = rad_per_unit * PositiveVector3(n, f + "." + key);
        result_.imu_sigma_given = true;
      }
    }
  }

  ProjectYaml result_;
  Project& project_;
};

}  // namespace

ProjectYaml ReadProjectYaml(const std::string& yaml_path, Project* project) {
  return ProjectYamlParser(yaml_path, project).Parse();
}

void ApplyCheckPoints(const ProjectYaml& settings, Project* project) {
  const YAML::Node node = settings.root["check_points"];
  if (!node) return;
  if (!node.IsSequence()) {
    settings.yaml.Fail(node, "check_points", "expected a list of point names");
  }
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string field = "check_points[" + std::to_string(i) + "]";
    const std::string name = settings.yaml.String(node[i], field);
    bool found = false;
    for (GroundPoint& point : project->ground_points) {
      if (point.name != name) continue;
      point.role = GroundPointRole::CHECK;
      found = true;
    }
    if (!found) {
      settings.yaml.Fail(node[i], field, "unknown ground point '" + name + "'");
    }
  }
}

}  // namespace aat

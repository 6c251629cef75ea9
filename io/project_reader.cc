// SPDX-License-Identifier: BSD-3-Clause
// LoadProject: project.yaml and the files it names (docs/project-file.md).
#include "core/geodesy.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "io/csv.h"
#include "io/exif_reader.h"
#include "io/gcp_list.h"
#include "io/geo_file.h"
#include "io/project_io.h"
#include "io/yaml_utils.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

namespace aat {

namespace {

namespace fs = std::filesystem;

// A position read before the mapping frame exists: its geodetic coordinates
// (for EPSG CRSs) and its coordinates in the project CRS.
struct PendingPosition {
  Eigen::Vector3d lat_lon_h = Eigen::Vector3d::Zero();
  Eigen::Vector3d in_crs = Eigen::Vector3d::Zero();
};

// The stochastic model of a drone folder read from EXIF/XMP, where the
// project does not give one (docs/project-file.md): consumer GNSS and
// gimbal/compass attitudes rather than the seed's survey-grade table 3.
// GNSS: DJI's hover accuracy specification (horizontal 1.5 m, vertical
// 0.5 m with the barometer); attitude: tilt of a stabilised gimbal 1 deg,
// heading from the magnetic compass 3 deg; image: half a pixel of the
// camera (SIFT keypoints on JPEGs).
constexpr double kExifGnssSigmaXyM = 1.5;
constexpr double kExifGnssSigmaZM = 0.5;
constexpr double kExifTiltSigmaDeg = 1.0;
constexpr double kExifHeadingSigmaDeg = 3.0;
constexpr double kExifImageSigmaPx = 0.5;

bool IsImageFileName(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) {
    return std::tolower(c);
  });
  return ext == ".jpg" || ext == ".jpeg";
}

class ProjectLoader {
 public:
  explicit ProjectLoader(const std::string& yaml_path) : yaml_(yaml_path) {
    project_.path = yaml_path;
    project_.base_dir = fs::path(yaml_path).parent_path().string();
  }

  Project Load() {
    ParseYaml();
    if (!project_.gnss_imu_path.empty()) {
      if (project_.cameras.empty()) {
        yaml_.Fail(root_,
                   "cameras",
                   "required key is missing (a GNSS/IMU file needs cameras)");
      }
      ReadGnssImu();
    } else if (!project_.images_dir.empty()) {
      if (geo_path_.empty() && !geo_disabled_) FindSideFiles();
      ReadImagesFromExif();
    }
    if (!mounting_given_) {
      // Gimbal angles read from EXIF were converted to the aerial mounting
      // (ReadImagesFromExif).
      project_.nominal_body_from_camera = DefaultBodyFromCameraMounting();
    }
    if (project_.cameras.empty()) {
      yaml_.Fail(root_,
                 "cameras",
                 "no camera: give `cameras` (required unless the images' "
                 "EXIF describes the camera)");
    }
    if (!project_.ground_points_path.empty()) ReadGroundPoints();
    if (!project_.gcp_list_path.empty()) ReadGcpListFile();
    ApplyCheckPoints();
    SetUpFrame();
    if (!project_.measurements_path.empty()) {
      ReadMeasurements(
          project_.measurements_path, false, &project_.measurements);
    }
    if (!project_.tie_points_path.empty()) {
      ReadMeasurements(
          project_.tie_points_path, true, &project_.tie_measurements);
    }
    if (!calibration_path_.empty()) {
      project_.calibration = ReadCalibrationYaml(calibration_path_, project_);
    }
    if (!project_.strip_options.from_column) {
      AssignStrips(project_.strip_options, &project_.images);
    }
    return std::move(project_);
  }

 private:
  static Eigen::Matrix3d DjiGimbalMounting() { return DjiGimbalFromCamera(); }

  std::string Resolve(const YAML::Node& node, const std::string& field) {
    const std::string value = yaml_.String(node, field);
    if (value.empty()) yaml_.Fail(node, field, "empty path");
    const fs::path path(value);
    if (path.is_absolute() || project_.base_dir.empty()) return path.string();
    return (fs::path(project_.base_dir) / path).string();
  }

  void ParseYaml() {
    root_ = yaml_.Load();
    yaml_.CheckMap(root_,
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
    const YAML::Node crs = yaml_.Require(root_, "crs", "crs");
    project_.crs = yaml_.String(crs, "crs");
    if (!MappingFrame::IsLocalCrs(project_.crs)) {
      try {
        transformer_ = std::make_unique<CrsTransformer>(project_.crs);
      } catch (const std::invalid_argument& e) {
        yaml_.Fail(crs,
                   "crs",
                   std::string(e.what()) +
                       " (use EPSG:xxxx, a PROJ CRS string, or local)");
      }
    }
    if (const YAML::Node unit = root_["angle_unit"]; unit.IsDefined()) {
      const std::string name = yaml_.String(unit, "angle_unit");
      const std::optional<AngleUnit> parsed = ParseAngleUnit(name);
      if (!parsed) {
        yaml_.Fail(unit,
                   "angle_unit",
                   "unknown angle unit '" + name + "' (known: deg, gon, rad)");
      }
      project_.angle_unit = *parsed;
    }
    if (const YAML::Node origin = root_["origin"]; origin.IsDefined()) {
      const Eigen::Vector3d value = yaml_.Vector3(origin, "origin");
      if (std::abs(value.x()) > 90.0 || std::abs(value.y()) > 360.0) {
        yaml_.Fail(origin,
                   "origin",
                   "expected [lat_deg, lon_deg, h_m] with |lat| <= 90");
      }
      origin_ = value;
    }
    if (const YAML::Node n = root_["images"]; n.IsDefined()) {
      project_.images_dir = Resolve(n, "images");
      if (!fs::is_directory(project_.images_dir)) {
        yaml_.Fail(n, "images", "no such folder: " + project_.images_dir);
      }
    }
    const auto path_of = [this](const char* key, std::string* out) {
      if (const YAML::Node n = root_[key]; n.IsDefined()) {
        *out = Resolve(n, key);
        if (!fs::is_regular_file(*out))
          yaml_.Fail(n, key, "no such file: " + *out);
      }
    };
    path_of("gnss_imu", &project_.gnss_imu_path);
    path_of("ground_points", &project_.ground_points_path);
    path_of("image_measurements", &project_.measurements_path);
    path_of("gcp_list", &project_.gcp_list_path);
    path_of("tie_points", &project_.tie_points_path);
    path_of("calibration", &calibration_path_);
    if (const YAML::Node n = root_["geo"]; n.IsDefined()) {
      if (yaml_.String(n, "geo") == "none") {
        geo_disabled_ = true;
      } else {
        path_of("geo", &geo_path_);
      }
      if (!geo_disabled_ && !project_.gnss_imu_path.empty()) {
        yaml_.Fail(n, "geo", "give either gnss_imu or geo, not both");
      }
      if (!geo_disabled_ && project_.images_dir.empty()) {
        yaml_.Fail(n, "geo", "needs images (the folder the file describes)");
      }
    }
    if (!project_.gcp_list_path.empty() &&
        (!project_.ground_points_path.empty() ||
         !project_.measurements_path.empty())) {
      yaml_.Fail(root_["gcp_list"],
                 "gcp_list",
                 "give either gcp_list or ground_points/image_measurements");
    }
    if (!project_.measurements_path.empty() &&
        project_.ground_points_path.empty()) {
      yaml_.Fail(root_["image_measurements"],
                 "image_measurements",
                 "needs ground_points");
    }
    if (project_.gnss_imu_path.empty() && project_.images_dir.empty()) {
      yaml_.Fail(root_, "gnss_imu", "give gnss_imu or images (or both)");
    }
    if (const YAML::Node cameras = root_["cameras"]; cameras.IsDefined()) {
      if (!cameras.IsSequence() || cameras.size() == 0) {
        yaml_.Fail(cameras, "cameras", "expected a non-empty list of cameras");
      }
      for (size_t i = 0; i < cameras.size(); ++i) {
        ParseCamera(cameras[i], "cameras[" + std::to_string(i) + "]");
      }
    }
    if (const YAML::Node n = root_["mounting"]; n.IsDefined()) ParseMounting(n);
    if (const YAML::Node n = root_["lever_arm"]; n.IsDefined())
      ParseLeverArm(n);
    if (const YAML::Node n = root_["stochastic_model"]; n.IsDefined()) {
      ParseStochasticModel(n);
    }
    if (const YAML::Node n = root_["strips"]; n.IsDefined()) {
      yaml_.CheckMap(n, "strips", {"max_heading_change_deg", "max_time_gap_s"});
      if (const YAML::Node v = n["max_heading_change_deg"]; v.IsDefined()) {
        project_.strip_options.max_heading_change_rad =
            DegToRad(yaml_.PositiveDouble(v, "strips.max_heading_change_deg"));
      }
      if (const YAML::Node v = n["max_time_gap_s"]; v.IsDefined()) {
        project_.strip_options.max_time_gap_s =
            yaml_.PositiveDouble(v, "strips.max_time_gap_s");
      }
    }
  }

  void ParseCamera(const YAML::Node& node, const std::string& field) {
    yaml_.CheckMap(node,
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
    const YAML::Node id = yaml_.Require(node, "id", field + ".id");
    const long long id_value = yaml_.Integer(id, field + ".id");
    if (id_value < 1 || id_value >= static_cast<long long>(kInvalidCameraId)) {
      yaml_.Fail(id, field + ".id", "must be an integer >= 1");
    }
    camera.camera_id = static_cast<CameraId>(id_value);
    if (project_.cameras.count(camera.camera_id) > 0) {
      yaml_.Fail(id,
                 field + ".id",
                 "camera id " + std::to_string(id_value) + " appears twice");
    }
    if (const YAML::Node n = node["name"]; n.IsDefined()) {
      camera.name = yaml_.String(n, field + ".name");
    }
    camera.camera_constant_mm = yaml_.PositiveDouble(
        yaml_.Require(
            node, "camera_constant_mm", field + ".camera_constant_mm"),
        field + ".camera_constant_mm");
    if (const YAML::Node n = node["principal_point_mm"]; n.IsDefined()) {
      camera.principal_point_mm =
          yaml_.Vector(n, field + ".principal_point_mm", 2);
    }
    camera.pixel_pitch_mm = yaml_.PositiveDouble(
        yaml_.Require(node, "pixel_pitch_mm", field + ".pixel_pitch_mm"),
        field + ".pixel_pitch_mm");
    const std::string size_field = field + ".image_size_px";
    const YAML::Node size = yaml_.Require(node, "image_size_px", size_field);
    if (!size.IsSequence() || size.size() != 2) {
      yaml_.Fail(size, size_field, "expected [width, height]");
    }
    for (int i = 0; i < 2; ++i) {
      const long long v =
          yaml_.Integer(size[i], size_field + "[" + std::to_string(i) + "]");
      if (v < 1 || v > 1000000) {
        yaml_.Fail(size[i], size_field, "must be an integer > 0");
      }
      (i == 0 ? camera.width_px : camera.height_px) = static_cast<int>(v);
    }
    if (const YAML::Node r = node["rolling_shutter_readout_ms"];
        r.IsDefined()) {
      camera.rolling_shutter_readout_s =
          1e-3 *
          yaml_.NonNegativeDouble(r, field + ".rolling_shutter_readout_ms");
    }
    if (const YAML::Node d = node["distortion"]; d.IsDefined()) {
      const std::string f = field + ".distortion";
      yaml_.CheckMap(d, f, {"k1", "k2", "k3", "p1", "p2"});
      double* targets[5] = {
          &camera.k1, &camera.k2, &camera.k3, &camera.p1, &camera.p2};
      const char* names[5] = {"k1", "k2", "k3", "p1", "p2"};
      for (int i = 0; i < 5; ++i) {
        if (const YAML::Node v = d[names[i]]; v.IsDefined()) {
          *targets[i] = yaml_.Double(v, f + "." + names[i]);
        }
      }
    }
    if (const YAML::Node s = node["sigma"]; s.IsDefined()) {
      const std::string f = field + ".sigma";
      yaml_.CheckMap(s,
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
            yaml_.NonNegativeDouble(v, f + ".camera_constant_mm");
      }
      if (const YAML::Node v = s["principal_point_mm"]; v.IsDefined()) {
        camera.sigma[kParamX0] = camera.sigma[kParamY0] =
            yaml_.NonNegativeDouble(v, f + ".principal_point_mm");
      }
      const char* names[5] = {"k1", "k2", "k3", "p1", "p2"};
      for (int i = 0; i < 5; ++i) {
        if (const YAML::Node v = s[names[i]]; v.IsDefined()) {
          camera.sigma[kParamK1 + i] =
              yaml_.NonNegativeDouble(v, f + "." + names[i]);
        }
      }
    }
    if (first_camera_id_ == kInvalidCameraId) {
      first_camera_id_ = camera.camera_id;
    }
    project_.cameras[camera.camera_id] = camera;
  }

  void ParseMounting(const YAML::Node& node) {
    yaml_.CheckMap(node, "mounting", {"preset", "body_from_camera"});
    const YAML::Node preset = node["preset"];
    const YAML::Node matrix = node["body_from_camera"];
    if (preset.IsDefined() == matrix.IsDefined()) {
      yaml_.Fail(
          node, "mounting", "give exactly one of preset, body_from_camera");
    }
    mounting_given_ = true;
    if (preset.IsDefined()) {
      const std::string name = yaml_.String(preset, "mounting.preset");
      if (name == "aerial") {
        project_.nominal_body_from_camera = DefaultBodyFromCameraMounting();
      } else if (name == "dji_gimbal") {
        project_.nominal_body_from_camera = DjiGimbalMounting();
      } else {
        yaml_.Fail(preset,
                   "mounting.preset",
                   "unknown preset '" + name + "' (known: aerial, dji_gimbal)");
      }
      return;
    }
    const Eigen::Matrix3d r =
        yaml_.Matrix(matrix, "mounting.body_from_camera", 3, 3);
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        r.determinant() < 0.0) {
      yaml_.Fail(matrix,
                 "mounting.body_from_camera",
                 "not a proper rotation matrix (R^T R = I, det R = +1, "
                 "to 1e-6)");
    }
    project_.nominal_body_from_camera = r;
  }

  void ParseLeverArm(const YAML::Node& node) {
    yaml_.CheckMap(node, "lever_arm", {"offset_m", "frame", "sigma_m"});
    if (const YAML::Node n = node["offset_m"]; n.IsDefined()) {
      project_.lever_arm.offset_m = yaml_.Vector3(n, "lever_arm.offset_m");
    }
    if (const YAML::Node n = node["frame"]; n.IsDefined()) {
      const std::string frame = yaml_.String(n, "lever_arm.frame");
      if (frame == "body") {
        project_.lever_arm.frame = LeverArmFrame::BODY;
      } else if (frame == "camera") {
        project_.lever_arm.frame = LeverArmFrame::CAMERA;
      } else {
        yaml_.Fail(n,
                   "lever_arm.frame",
                   "unknown frame '" + frame + "' (known: body, camera)");
      }
    }
    if (const YAML::Node n = node["sigma_m"]; n.IsDefined()) {
      const Eigen::Vector3d sigma = yaml_.Vector3(n, "lever_arm.sigma_m");
      if ((sigma.array() < 0.0).any()) {
        yaml_.Fail(n, "lever_arm.sigma_m", "must be >= 0");
      }
      project_.lever_arm.sigma_m = sigma;
    }
  }

  Eigen::Vector3d PositiveVector3(const YAML::Node& node,
                                  const std::string& field) {
    const Eigen::Vector3d v = yaml_.Vector3(node, field);
    if (!(v.array() > 0.0).all()) yaml_.Fail(node, field, "must be > 0");
    return v;
  }

  void ParseStochasticModel(const YAML::Node& node) {
    const std::string f = "stochastic_model";
    yaml_.CheckMap(node,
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
      s.image_sigma_mm = 1e-3 * yaml_.PositiveDouble(n, f + ".image_sigma_um");
      image_sigma_given_ = true;
    }
    if (const YAML::Node n = node["gcp_sigma_xy_m"]; n.IsDefined()) {
      s.gcp_sigma_xy_m = yaml_.PositiveDouble(n, f + ".gcp_sigma_xy_m");
    }
    if (const YAML::Node n = node["gcp_sigma_z_m"]; n.IsDefined()) {
      s.gcp_sigma_z_m = yaml_.PositiveDouble(n, f + ".gcp_sigma_z_m");
    }
    if (const YAML::Node n = node["gnss_sigma_m"]; n.IsDefined()) {
      s.gnss_sigma_m = PositiveVector3(n, f + ".gnss_sigma_m");
      gnss_sigma_given_ = true;
    }
    int imu_keys = 0;
    const std::pair<const char*, double> imu_units[3] = {
        {"imu_sigma_mgon", MgonToRad(1.0)},
        {"imu_sigma_deg", DegToRad(1.0)},
        {"imu_sigma_urad", 1e-6}};
    for (const auto& [key, rad_per_unit] : imu_units) {
      if (const YAML::Node n = node[key]; n.IsDefined()) {
        if (++imu_keys > 1) {
          yaml_.Fail(n,
                     f + "." + key,
                     "give only one of imu_sigma_mgon, imu_sigma_deg, "
                     "imu_sigma_urad");
        }
        s.imu_sigma_rad = rad_per_unit * PositiveVector3(n, f + "." + key);
        imu_sigma_given_ = true;
      }
    }
  }

  // Reads the position of one row: X/Y/Z in the CRS or lat/lon/h. Returns
  // false when all position fields of the row are empty.
  bool ReadPosition(const CsvTable& csv,
                    size_t row,
                    bool geodetic_columns,
                    PendingPosition* position) {
    const char* const names[3] = {geodetic_columns ? "lat" : "X",
                                  geodetic_columns ? "lon" : "Y",
                                  geodetic_columns ? "h" : "Z"};
    int empty = 0;
    for (const char* name : names) empty += csv.IsEmpty(row, name) ? 1 : 0;
    if (empty == 3) return false;
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = csv.GetDouble(row, names[i]);
    if (geodetic_columns) {
      if (std::abs(v.x()) > 90.0) csv.Fail(row, "lat", "|lat| must be <= 90");
      if (std::abs(v.y()) > 360.0) csv.Fail(row, "lon", "|lon| must be <= 360");
      position->lat_lon_h = v;
      try {
        position->in_crs = transformer_->CrsFromGeodetic(v);
      } catch (const std::invalid_argument& e) {
        csv.Fail(row, "lat", e.what());
      }
      return true;
    }
    position->in_crs = v;
    if (transformer_) {
      try {
        position->lat_lon_h = transformer_->GeodeticFromCrs(v);
      } catch (const std::invalid_argument& e) {
        csv.Fail(row, "X", e.what());
      }
    }
    return true;
  }

  // Which position form a CSV uses: false for X/Y/Z, true for lat/lon/h.
  bool PositionForm(const CsvTable& csv, bool required) {
    const bool xyz =
        csv.HasColumn("X") || csv.HasColumn("Y") || csv.HasColumn("Z");
    const bool geo =
        csv.HasColumn("lat") || csv.HasColumn("lon") || csv.HasColumn("h");
    if (xyz && geo) {
      csv.FailHeader(csv.HasColumn("lat") ? "lat" : "lon",
                     "give either X, Y, Z or lat, lon, h, not both");
    }
    if (!xyz && !geo) {
      if (required)
        csv.FailHeader("X",
                       "position columns X, Y, Z (or lat, lon, h) are missing");
      return false;
    }
    for (const char* name : geo ? std::vector<const char*>{"lat", "lon", "h"}
                                : std::vector<const char*>{"X", "Y", "Z"}) {
      if (!csv.HasColumn(name))
        csv.FailHeader(name, "required column is missing");
    }
    if (geo && !transformer_) {
      csv.FailHeader("lat",
                     "lat, lon, h need a geodetic project CRS, not local");
    }
    return geo;
  }

  void ReadGnssImu() {
    const CsvTable csv = CsvTable::Read(project_.gnss_imu_path,
                                        {"image",
                                         "time",
                                         "X",
                                         "Y",
                                         "Z",
                                         "lat",
                                         "lon",
                                         "h",
                                         "roll",
                                         "pitch",
                                         "yaw",
                                         "camera",
                                         "strip",
                                         "sigma_X",
                                         "sigma_Y",
                                         "sigma_Z",
                                         "sigma_roll",
                                         "sigma_pitch",
                                         "sigma_yaw"});
    for (const char* name : {"image", "time", "roll", "pitch", "yaw"}) {
      if (!csv.HasColumn(name))
        csv.FailHeader(name, "required column is missing");
    }
    const bool geodetic = PositionForm(csv, true);
    const bool has_strip = csv.HasColumn("strip");
    project_.strip_options.from_column = has_strip;
    if (csv.NumRows() == 0) {
      ThrowInputError(csv.path(), csv.header_line(), "", "no images listed");
    }
    std::map<std::string, int> line_of_name;
    for (size_t row = 0; row < csv.NumRows(); ++row) {
      Image image;
      image.image_id = static_cast<ImageId>(project_.images.size() + 1);
      image.name = csv.GetString(row, "image");
      const auto [it, inserted] =
          line_of_name.emplace(image.name, csv.LineOf(row));
      if (!inserted) {
        csv.Fail(row,
                 "image",
                 "duplicate image name '" + image.name + "' (first on line " +
                     std::to_string(it->second) + ")");
      }
      if (!project_.images_dir.empty() &&
          !fs::is_regular_file(fs::path(project_.images_dir) / image.name)) {
        csv.Fail(row,
                 "image",
                 "no such file in the image folder " + project_.images_dir);
      }
      image.time_s = csv.GetDouble(row, "time");
      PendingPosition position;
      image.gnss_imu.has_position = ReadPosition(csv, row, geodetic, &position);
      image.gnss_imu.position_in_crs = position.in_crs;
      const char* const angles[3] = {"roll", "pitch", "yaw"};
      int empty = 0;
      for (const char* name : angles) empty += csv.IsEmpty(row, name) ? 1 : 0;
      if (empty < 3) {
        for (int i = 0; i < 3; ++i) {
          image.gnss_imu.roll_pitch_yaw_rad[i] =
              ToRadians(csv.GetDouble(row, angles[i]), project_.angle_unit);
        }
        image.gnss_imu.has_attitude = true;
      }
      image.gnss_imu.position_sigma_m =
          OptionalSigmas(csv, row, {"sigma_X", "sigma_Y", "sigma_Z"}, 1.0);
      image.gnss_imu.attitude_sigma_rad =
          OptionalSigmas(csv,
                         row,
                         {"sigma_roll", "sigma_pitch", "sigma_yaw"},
                         RadiansPerUnit(project_.angle_unit));
      if (csv.HasColumn("camera") && !csv.IsEmpty(row, "camera")) {
        const long long id = csv.GetInteger(row, "camera");
        if (id < 1 || project_.cameras.count(static_cast<CameraId>(id)) == 0) {
          csv.Fail(row,
                   "camera",
                   "unknown camera id " + std::to_string(id) +
                       " (not in the project's cameras)");
        }
        image.camera_id = static_cast<CameraId>(id);
      } else {
        if (project_.cameras.empty()) {
          csv.Fail(row, "camera", "the project defines no camera");
        }
        image.camera_id = first_camera_id_;
      }
      if (has_strip) {
        const long long strip = csv.GetInteger(row, "strip");
        if (strip < 1 || strip > 1000000000) {
          csv.Fail(row, "strip", "must be an integer >= 1");
        }
        image.strip_id = static_cast<StripId>(strip);
      }
      project_.images.push_back(image);
      image_positions_.push_back(position);
    }
  }

  // A per-row sigma triple (all three or none), times `scale`.
  static std::optional<Eigen::Vector3d> OptionalSigmas(
      const CsvTable& csv,
      size_t row,
      const std::vector<const char*>& names,
      double scale) {
    int present = 0;
    for (const char* name : names) present += csv.IsEmpty(row, name) ? 0 : 1;
    if (present == 0) return std::nullopt;
    Eigen::Vector3d sigma;
    for (int i = 0; i < 3; ++i) {
      if (!csv.HasColumn(names[i])) {
        csv.FailHeader(names[i], "give all three sigma columns or none");
      }
      sigma[i] = csv.GetDouble(row, names[i]);
      if (!(sigma[i] > 0.0)) csv.Fail(row, names[i], "must be > 0");
    }
    return scale * sigma;
  }

  // ODM's project layout (project/images and project/geo.txt): a geo.txt in
  // the image folder, else in its parent, is used when the project names
  // none (`geo: none` turns the search off). OpenSfM/ODM's image_groups.txt
  // is noted, not used: it assigns images to split-merge submodels (ODM's
  // --split-image-groups), not to cameras.
  void FindSideFiles() {
    fs::path images = fs::path(project_.images_dir).lexically_normal();
    if (images.filename().empty()) images = images.parent_path();
    const fs::path folders[2] = {images, images.parent_path()};
    for (const fs::path& folder : folders) {
      const fs::path geo = folder / "geo.txt";
      if (geo_path_.empty() && fs::is_regular_file(geo)) {
        geo_path_ = geo.string();
        LOG(INFO) << project_.path << ": using the image geolocation file "
                  << geo_path_
                  << " (ODM geo.txt beside the images; `geo: none` ignores "
                     "it)";
      }
      const fs::path groups = folder / "image_groups.txt";
      if (fs::is_regular_file(groups)) {
        LOG(INFO) << groups.string()
                  << ": not used (OpenSfM/ODM split-merge submodel groups, "
                     "not camera groups; cameras come from EXIF or "
                     "`cameras`)";
      }
    }
  }

  // The geo.txt entries by image name, with the file's CRS converter (null
  // when it is the project's).
  struct GeoEntries {
    GeoFile file;
    std::unique_ptr<CrsTransformer> own_crs;
    std::map<std::string, size_t> index_of_image;
  };

  GeoEntries ReadGeoEntries() {
    GeoEntries geo;
    geo.file = ReadGeoFile(geo_path_);
    const GeoFile& file = geo.file;
    if (!transformer_) {
      ThrowInputError(file.path,
                      file.crs_line,
                      "crs",
                      "image positions from a geo file need a geodetic "
                      "project CRS, not local (" +
                          project_.path + ")");
    }
    if (file.crs != project_.crs) {
      try {
        geo.own_crs = std::make_unique<CrsTransformer>(file.crs);
      } catch (const std::invalid_argument& e) {
        ThrowInputError(file.path, file.crs_line, "crs", e.what());
      }
    }
    for (size_t i = 0; i < file.entries.size(); ++i) {
      geo.index_of_image.emplace(file.entries[i].image, i);
    }
    return geo;
  }

  // The position of a geo.txt entry; `exif` supplies the height when the
  // entry has no z.
  PendingPosition GeoPosition(const GeoEntries& geo,
                              const GeoFileEntry& entry,
                              const ImageMetadata& exif) {
    const std::string& path = geo.file.path;
    const CrsTransformer& file_crs = geo.own_crs ? *geo.own_crs : *transformer_;
    const Eigen::Vector3d& xyz = entry.position_in_crs;
    if (file_crs.is_geographic()) {
      if (std::abs(xyz.y()) > 90.0) {
        ThrowInputError(path,
                        entry.line,
                        "y",
                        "|latitude| must be <= 90 (x is the longitude)");
      }
      if (std::abs(xyz.x()) > 360.0) {
        ThrowInputError(path, entry.line, "x", "|longitude| must be <= 360");
      }
    }
    PendingPosition position;
    try {
      position.lat_lon_h = file_crs.GeodeticFromCrs(xyz);
      if (!entry.has_z) {
        if (!exif.lat_lon_h) {
          ThrowInputError(path,
                          entry.line,
                          "z",
                          "no z, and the image has no EXIF GPS altitude to "
                          "take it from");
        }
        position.lat_lon_h.z() = exif.lat_lon_h->z();
      }
      position.in_crs = !geo.own_crs && entry.has_z
                            ? xyz
                            : transformer_->CrsFromGeodetic(position.lat_lon_h);
    } catch (const std::invalid_argument& e) {
      ThrowInputError(path, entry.line, "x", e.what());
    }
    return position;
  }

  // R_b^n (roll, pitch, yaw) of a geo.txt attitude for the project's
  // mounting: the file's angles are those of the aerial mounting (geo_file.h);
  // with another `mounting` the same camera rotation R_c^n is expressed for
  // it, R_b^n = R_c^n (R_c^b0)^T.
  Eigen::Vector3d GeoAttitude(const GeoFileEntry& entry) const {
    const Eigen::Vector3d aerial =
        RollPitchYawFromGeoFile(*entry.yaw_pitch_roll_deg);
    if (!mounting_given_) return aerial;
    const Eigen::Matrix3d nav_from_camera =
        RotationFromRollPitchYaw(aerial.x(), aerial.y(), aerial.z()) *
        DefaultBodyFromCameraMounting();
    return RollPitchYawFromRotation(Eigen::Matrix3d(
        nav_from_camera * project_.nominal_body_from_camera.transpose()));
  }

  void ReadImagesFromExif() {
    std::optional<GeoEntries> geo;
    if (!geo_path_.empty()) geo = ReadGeoEntries();
    std::vector<bool> geo_used(geo ? geo->file.entries.size() : 0, false);
    int num_geo_positions = 0, num_geo_attitudes = 0, num_geo_sigmas = 0;
    int num_geo_exif_heights = 0;
    std::map<int, int> orientations;  // EXIF Orientation != 1 -> count
    int num_size_notes = 0;
    std::string first_size_note;
    std::vector<fs::path> files;
    for (const fs::directory_entry& entry :
         fs::directory_iterator(project_.images_dir)) {
      if (entry.is_regular_file() && IsImageFileName(entry.path())) {
        files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      yaml_.Fail(root_["images"],
                 "images",
                 "no JPEG images in " + project_.images_dir);
    }
    const bool cameras_from_exif = project_.cameras.empty();
    std::map<std::tuple<std::string, double, double, int, int>, CameraId>
        exif_cameras;
    std::optional<AttitudeSource> attitude_source;  // all images agree
    std::map<PositionSource, int> position_sources;
    std::map<std::string, int> calibration_sources;
    int num_attitudes = 0, num_gnss_sigma = 0, num_heading_only = 0;
    for (const fs::path& file : files) {
      const std::string path = file.string();
      const ImageMetadata metadata = ReadImageMetadata(path);
      Image image;
      image.image_id = static_cast<ImageId>(project_.images.size() + 1);
      image.name = file.filename().string();
      image.time_s = metadata.time_s.value_or(0.0);
      // Camera: one per distinct (model, focal length, sensor, size) when
      // the project has none; else the camera named like the EXIF model,
      // else the first.
      if (cameras_from_exif) {
        const std::optional<Camera> camera = CameraFromMetadata(metadata);
        if (!camera) {
          ThrowInputError(path,
                          0,
                          "Exif.Photo.FocalLength",
                          "focal length, image size or sensor size missing: "
                          "give `cameras` in the project");
        }
        const auto key = std::make_tuple(camera->name,
                                         camera->camera_constant_mm,
                                         camera->pixel_pitch_mm,
                                         camera->width_px,
                                         camera->height_px);
        auto it = exif_cameras.find(key);
        if (it == exif_cameras.end()) {
          Camera c = *camera;
          c.camera_id = static_cast<CameraId>(project_.cameras.size() + 1);
          project_.cameras[c.camera_id] = c;
          it = exif_cameras.emplace(key, c.camera_id).first;
        }
        image.camera_id = it->second;
      } else {
        image.camera_id = first_camera_id_;
        for (const auto& [id, camera] : project_.cameras) {
          if (!camera.name.empty() && camera.name == metadata.model) {
            image.camera_id = id;
            break;
          }
        }
        const Camera& camera = project_.cameras.at(image.camera_id);
        if (metadata.width_px > 0 && (metadata.width_px != camera.width_px ||
                                      metadata.height_px != camera.height_px)) {
          ThrowInputError(path,
                          0,
                          "image",
                          "image size " + std::to_string(metadata.width_px) +
                              "x" + std::to_string(metadata.height_px) +
                              " differs from camera " +
                              std::to_string(image.camera_id) + "'s " +
                              std::to_string(camera.width_px) + "x" +
                              std::to_string(camera.height_px));
        }
      }
      PendingPosition position;
      if (metadata.lat_lon_h) {
        const std::string field =
            metadata.position_source == PositionSource::DJI_XMP
                ? "Xmp.drone-dji.GpsLatitude"
                : "Exif.GPSInfo.GPSLatitude";
        if (!transformer_) {
          ThrowInputError(path,
                          0,
                          field,
                          "GNSS positions from the images need a geodetic "
                          "project CRS, not local (" +
                              project_.path + ")");
        }
        position.lat_lon_h = *metadata.lat_lon_h;
        try {
          position.in_crs = transformer_->CrsFromGeodetic(position.lat_lon_h);
        } catch (const std::invalid_argument& e) {
          ThrowInputError(path, 0, field, e.what());
        }
        image.gnss_imu.has_position = true;
        image.gnss_imu.position_in_crs = position.in_crs;
        if (metadata.gnss_sigma_xy_m && metadata.gnss_sigma_z_m &&
            !gnss_sigma_given_) {
          // The receiver's own estimate (Camera:GPSXYAccuracy/GPSZAccuracy)
          // replaces the consumer-grade default, not a stated model.
          image.gnss_imu.position_sigma_m =
              Eigen::Vector3d(*metadata.gnss_sigma_xy_m,
                              *metadata.gnss_sigma_xy_m,
                              *metadata.gnss_sigma_z_m);
          ++num_gnss_sigma;
        }
      }
      const GeoFileEntry* geo_entry = nullptr;
      if (geo) {
        const auto it = geo->index_of_image.find(image.name);
        if (it != geo->index_of_image.end()) {
          geo_used[it->second] = true;
          geo_entry = &geo->file.entries[it->second];
        }
      }
      if (geo_entry != nullptr) {
        // geo.txt overrides the EXIF position, and with it the EXIF
        // accuracy, which described that position.
        position = GeoPosition(*geo, *geo_entry, metadata);
        image.gnss_imu.has_position = true;
        image.gnss_imu.position_in_crs = position.in_crs;
        if (image.gnss_imu.position_sigma_m) --num_gnss_sigma;
        image.gnss_imu.position_sigma_m.reset();
        if (geo_entry->horizontal_accuracy_m) {
          // A per-image value: it overrides the project's model, as the
          // GNSS/IMU CSV's sigma columns do.
          image.gnss_imu.position_sigma_m =
              Eigen::Vector3d(*geo_entry->horizontal_accuracy_m,
                              *geo_entry->horizontal_accuracy_m,
                              *geo_entry->vertical_accuracy_m);
          ++num_geo_sigmas;
        }
        ++num_geo_positions;
        if (!geo_entry->has_z) ++num_geo_exif_heights;
      } else {
        ++position_sources[metadata.position_source];
      }
      if (geo_entry != nullptr && geo_entry->yaw_pitch_roll_deg) {
        image.gnss_imu.roll_pitch_yaw_rad = GeoAttitude(*geo_entry);
        image.gnss_imu.has_attitude = true;
        ++num_geo_attitudes;
      } else if (const std::optional<MetadataAttitude> attitude =
                     AttitudeFromMetadata(metadata)) {
        // One source for the whole folder: a mixture (gimbal angles in some
        // images, airframe angles in others) would mean different frames.
        if (attitude_source && *attitude_source != attitude->source) {
          ThrowInputError(path,
                          0,
                          "attitude",
                          std::string(AttitudeSourceName(attitude->source)) +
                              " here, " + AttitudeSourceName(*attitude_source) +
                              " in an earlier image: all images of a folder "
                              "must carry the same attitude tags");
        }
        attitude_source = attitude->source;
        // With a `mounting` the vendor's own angles apply (e.g. dji_gimbal);
        // else the same camera rotation as a body with the aerial mounting
        // (exif_reader.h, AttitudeFromMetadata).
        image.gnss_imu.roll_pitch_yaw_rad =
            mounting_given_ ? attitude->vendor_roll_pitch_yaw_rad
                            : attitude->aerial_roll_pitch_yaw_rad;
        image.gnss_imu.has_attitude = true;
        ++num_attitudes;
      }
      if (metadata.gps_img_direction_deg) ++num_heading_only;
      if (metadata.orientation != 1) ++orientations[metadata.orientation];
      if (const std::string note = ImageSizeNote(metadata); !note.empty()) {
        if (num_size_notes++ == 0) first_size_note = image.name + ": " + note;
      }
      ++calibration_sources[CalibrationSourceOf(metadata)];
      image.height_above_takeoff_m = metadata.relative_altitude_m;
      project_.images.push_back(image);
      image_positions_.push_back(position);
    }
    // Once per folder: which tags each value came from.
    const int n = static_cast<int>(files.size());
    std::string positions = geo ? "geo file in " +
                                      std::to_string(num_geo_positions) +
                                      " of " + std::to_string(n)
                                : "";
    for (const auto& [source, count] : position_sources) {
      if (!positions.empty()) positions += ", ";
      positions += std::string(PositionSourceName(source)) + " in " +
                   std::to_string(count) + " of " + std::to_string(n);
    }
    std::string calibrations;
    for (const auto& [source, count] : calibration_sources) {
      if (!calibrations.empty()) calibrations += ", ";
      calibrations +=
          source + " in " + std::to_string(count) + " of " + std::to_string(n);
    }
    if (geo) {
      std::string unknown;
      int num_unknown = 0;
      for (size_t i = 0; i < geo_used.size(); ++i) {
        if (geo_used[i]) continue;
        if (num_unknown++ < 3) {
          unknown += (unknown.empty() ? "" : ", ") +
                     geo->file.entries[i].image + " (line " +
                     std::to_string(geo->file.entries[i].line) + ")";
        }
      }
      LOG(INFO) << geo->file.path << " (" << geo->file.crs << "): position in "
                << num_geo_positions << " of " << n
                << " images (the others keep their EXIF/XMP; height from "
                   "EXIF in "
                << num_geo_exif_heights << "), yaw/pitch/roll in "
                << num_geo_attitudes << " (all-zero placeholders: "
                << geo->file.num_zero_angle_placeholders
                << "), horizontal/vertical accuracy in " << num_geo_sigmas;
      if (num_unknown > 0) {
        LOG(WARNING) << geo->file.path << ": " << num_unknown
                     << " entries name no image of " << project_.images_dir
                     << ", ignored: " << unknown
                     << (num_unknown > 3 ? ", ..." : "");
      }
    }
    if (num_size_notes > 0) {
      LOG(WARNING) << project_.images_dir << ": the EXIF image size differs "
                   << "from the stored pixel grid in " << num_size_notes
                   << " of " << n << " images (resized?), e.g. "
                   << first_size_note << "; the cameras use the stored grid";
    }
    for (const auto& [orientation, count] : orientations) {
      LOG(INFO) << project_.images_dir << ": EXIF Orientation " << orientation
                << " in " << count << " of " << n
                << " images, not applied: pixel coordinates refer to the "
                   "stored (un-rotated) grid, and so does the camera";
    }
    LOG(INFO) << project_.images_dir << ": attitude: "
              << (attitude_source ? AttitudeSourceName(*attitude_source)
                                  : "none")
              << " in " << num_attitudes << " of " << n << " images"
              << (geo ? ", geo file yaw/pitch/roll in " +
                            std::to_string(num_geo_attitudes)
                      : "")
              << "; position: " << positions
              << "; GNSS sigma: Camera:GPSXY/ZAccuracy in " << num_gnss_sigma
              << " of " << n
              << "; heading-only EXIF GPSImgDirection (not used) in "
              << num_heading_only << " of " << n << "; camera: "
              << (cameras_from_exif ? calibrations : "from the project");
    // Consumer-grade defaults where the project gives no stochastic model.
    if (!gnss_sigma_given_) {
      project_.stochastic.gnss_sigma_m = Eigen::Vector3d(
          kExifGnssSigmaXyM, kExifGnssSigmaXyM, kExifGnssSigmaZM);
    }
    if (!imu_sigma_given_) {
      project_.stochastic.imu_sigma_rad =
          Eigen::Vector3d(DegToRad(kExifTiltSigmaDeg),
                          DegToRad(kExifTiltSigmaDeg),
                          DegToRad(kExifHeadingSigmaDeg));
    }
    if (!image_sigma_given_) {
      // The smallest pixel of the images' cameras.
      double pitch_mm = 0.0;
      for (const Image& image : project_.images) {
        const double p = project_.cameras.at(image.camera_id).pixel_pitch_mm;
        if (pitch_mm == 0.0 || p < pitch_mm) pitch_mm = p;
      }
      project_.stochastic.image_sigma_mm = kExifImageSigmaPx * pitch_mm;
    }
  }

  void ReadGroundPoints() {
    const CsvTable csv = CsvTable::Read(project_.ground_points_path,
                                        {"id",
                                         "X",
                                         "Y",
                                         "Z",
                                         "lat",
                                         "lon",
                                         "h",
                                         "sigma_xy",
                                         "sigma_z",
                                         "role"});
    if (!csv.HasColumn("id"))
      csv.FailHeader("id", "required column is missing");
    const bool geodetic = PositionForm(csv, true);
    std::map<std::string, int> line_of_id;
    for (size_t row = 0; row < csv.NumRows(); ++row) {
      GroundPoint point;
      point.point_id = static_cast<PointId>(project_.ground_points.size() + 1);
      point.name = csv.GetString(row, "id");
      const auto [it, inserted] =
          line_of_id.emplace(point.name, csv.LineOf(row));
      if (!inserted) {
        csv.Fail(row,
                 "id",
                 "duplicate point id '" + point.name + "' (first on line " +
                     std::to_string(it->second) + ")");
      }
      PendingPosition position;
      if (!ReadPosition(csv, row, geodetic, &position)) {
        csv.Fail(row, geodetic ? "lat" : "X", "empty, a value is required");
      }
      point.position_in_crs = position.in_crs;
      point.sigma_xy_m = csv.GetOptionalDouble(row, "sigma_xy")
                             .value_or(project_.stochastic.gcp_sigma_xy_m);
      point.sigma_z_m = csv.GetOptionalDouble(row, "sigma_z")
                            .value_or(project_.stochastic.gcp_sigma_z_m);
      if (!(point.sigma_xy_m > 0.0)) csv.Fail(row, "sigma_xy", "must be > 0");
      if (!(point.sigma_z_m > 0.0)) csv.Fail(row, "sigma_z", "must be > 0");
      const std::string role = csv.Field(row, "role");
      if (role.empty() || role == "control") {
        point.role = GroundPointRole::CONTROL;
      } else if (role == "check") {
        point.role = GroundPointRole::CHECK;
      } else {
        csv.Fail(
            row, "role", "unknown role '" + role + "' (known: control, check)");
      }
      project_.ground_points.push_back(point);
      point_positions_.push_back(position);
    }
  }

  // `check_points: [name, ...]`: ground points held out of every
  // adjustment as independent check points, whatever their file says (a
  // gcp_list.txt has no role column).
  void ApplyCheckPoints() {
    const YAML::Node node = root_["check_points"];
    if (!node) return;
    if (!node.IsSequence()) {
      yaml_.Fail(node, "check_points", "expected a list of point names");
    }
    for (size_t i = 0; i < node.size(); ++i) {
      const std::string field = "check_points[" + std::to_string(i) + "]";
      const std::string name = yaml_.String(node[i], field);
      bool found = false;
      for (GroundPoint& point : project_.ground_points) {
        if (point.name != name) continue;
        point.role = GroundPointRole::CHECK;
        found = true;
      }
      if (!found) {
        yaml_.Fail(node[i], field, "unknown ground point '" + name + "'");
      }
    }
  }

  void ReadGcpListFile() {
    const GcpList list = ReadGcpList(project_.gcp_list_path);
    const std::string& path = list.path;
    // The file's CRS may differ from the project's.
    std::unique_ptr<CrsTransformer> own;
    const bool local = MappingFrame::IsLocalCrs(list.crs);
    if (local != !transformer_) {
      ThrowInputError(path,
                      list.crs_line,
                      "crs",
                      "CRS '" + list.crs +
                          "' cannot be combined with the "
                          "project CRS '" +
                          project_.crs + "'");
    }
    if (!local && list.crs != project_.crs) {
      try {
        own = std::make_unique<CrsTransformer>(list.crs);
      } catch (const std::invalid_argument& e) {
        ThrowInputError(path, list.crs_line, "crs", e.what());
      }
    }
    // Point index and the coordinates as first written, by name (or, for
    // unnamed points, by coordinates).
    std::map<std::string, std::pair<size_t, Eigen::Vector3d>> point_of_key;
    std::set<std::pair<ImageId, PointId>> seen;
    for (const GcpListEntry& entry : list.entries) {
      const Image* image = project_.FindImage(entry.image);
      if (image == nullptr) {
        ThrowInputError(
            path, entry.line, "image", "unknown image '" + entry.image + "'");
      }
      const std::string key =
          !entry.name.empty()
              ? "name:" + entry.name
              : "xyz:" + FormatDouble(entry.position_in_crs.x()) + "," +
                    FormatDouble(entry.position_in_crs.y()) + "," +
                    FormatDouble(entry.position_in_crs.z());
      auto it = point_of_key.find(key);
      if (it == point_of_key.end()) {
        GroundPoint point;
        point.point_id =
            static_cast<PointId>(project_.ground_points.size() + 1);
        point.name = !entry.name.empty()
                         ? entry.name
                         : "gcp" + std::to_string(point.point_id);
        point.sigma_xy_m = project_.stochastic.gcp_sigma_xy_m;
        point.sigma_z_m = project_.stochastic.gcp_sigma_z_m;
        PendingPosition position;
        try {
          if (local) {
            position.in_crs = entry.position_in_crs;
          } else if (own) {
            position.lat_lon_h = own->GeodeticFromCrs(entry.position_in_crs);
            position.in_crs = transformer_->CrsFromGeodetic(position.lat_lon_h);
          } else {
            position.in_crs = entry.position_in_crs;
            position.lat_lon_h = transformer_->GeodeticFromCrs(position.in_crs);
          }
        } catch (const std::invalid_argument& e) {
          ThrowInputError(path, entry.line, "geo_x", e.what());
        }
        point.position_in_crs = position.in_crs;
        project_.ground_points.push_back(point);
        point_positions_.push_back(position);
        it = point_of_key
                 .emplace(key,
                          std::make_pair(project_.ground_points.size() - 1,
                                         entry.position_in_crs))
                 .first;
      } else if (it->second.second != entry.position_in_crs) {
        ThrowInputError(path,
                        entry.line,
                        "geo_x",
                        "point '" + entry.name +
                            "' has other coordinates than on an earlier line");
      }
      const GroundPoint& point = project_.ground_points[it->second.first];
      if (!seen.emplace(image->image_id, point.point_id).second) {
        ThrowInputError(path,
                        entry.line,
                        "image",
                        "point '" + point.name + "' measured twice in image '" +
                            image->name + "'");
      }
      project_.measurements.push_back(MakeMeasurement(
          *image,
          point.point_id,
          entry.col_row_px,
          std::nullopt,
          [&](const std::string& field, const std::string& what) {
            ThrowInputError(
                path, entry.line, field == "col" ? "px" : "py", what);
          }));
    }
  }

  template <typename FailFn>
  ImageMeasurement MakeMeasurement(const Image& image,
                                   PointId point_id,
                                   const Eigen::Vector2d& col_row,
                                   std::optional<double> sigma_px,
                                   FailFn fail) {
    const Camera& camera = project_.cameras.at(image.camera_id);
    if (col_row.x() < -0.5 || col_row.x() > camera.width_px - 0.5) {
      fail("col",
           "outside the image (width " + std::to_string(camera.width_px) +
               " px)");
    }
    if (col_row.y() < -0.5 || col_row.y() > camera.height_px - 0.5) {
      fail("row",
           "outside the image (height " + std::to_string(camera.height_px) +
               " px)");
    }
    ImageMeasurement m;
    m.image_id = image.image_id;
    m.point_id = point_id;
    m.xy_mm = camera.ImageFromPixel(col_row);
    m.sigma_mm = sigma_px ? *sigma_px * camera.pixel_pitch_mm : 0.0;
    return m;
  }

  // Reads an image measurements CSV into `out`. Ground-point measurements
  // (`tie_points` false) must name a known ground point; tie-point names are
  // free and get the tie-point ids 1, 2, ... in order of first appearance.
  void ReadMeasurements(const std::string& path,
                        bool tie_points,
                        std::vector<ImageMeasurement>* out) {
    const CsvTable csv =
        CsvTable::Read(path, {"image", "point", "col", "row", "sigma_px"});
    for (const char* name : {"image", "point", "col", "row"}) {
      if (!csv.HasColumn(name))
        csv.FailHeader(name, "required column is missing");
    }
    std::map<std::pair<ImageId, PointId>, int> line_of;
    std::map<std::string, PointId> tie_ids;
    for (size_t row = 0; row < csv.NumRows(); ++row) {
      const std::string image_name = csv.GetString(row, "image");
      const Image* image = project_.FindImage(image_name);
      if (image == nullptr) {
        csv.Fail(row, "image", "unknown image '" + image_name + "'");
      }
      const std::string point_name = csv.GetString(row, "point");
      PointId point_id = kInvalidPointId;
      if (tie_points) {
        if (point_name.empty()) csv.Fail(row, "point", "empty tie point name");
        point_id =
            tie_ids.emplace(point_name, tie_ids.size() + 1).first->second;
      } else {
        const GroundPoint* point = project_.FindGroundPoint(point_name);
        if (point == nullptr) {
          csv.Fail(row, "point", "unknown point '" + point_name + "'");
        }
        point_id = point->point_id;
      }
      const auto [it, inserted] = line_of.emplace(
          std::make_pair(image->image_id, point_id), csv.LineOf(row));
      if (!inserted) {
        csv.Fail(row,
                 "point",
                 "point '" + point_name + "' measured twice in image '" +
                     image_name + "' (first on line " +
                     std::to_string(it->second) + ")");
      }
      const Eigen::Vector2d col_row(csv.GetDouble(row, "col"),
                                    csv.GetDouble(row, "row"));
      const std::optional<double> sigma_px =
          csv.GetOptionalDouble(row, "sigma_px");
      if (sigma_px && !(*sigma_px > 0.0))
        csv.Fail(row, "sigma_px", "must be > 0");
      out->push_back(MakeMeasurement(
          *image,
          point_id,
          col_row,
          sigma_px,
          [&](const std::string& field, const std::string& what) {
            csv.Fail(row, field, what);
          }));
    }
  }

  void SetUpFrame() {
    if (!transformer_) {
      // `origin` with `crs: local`: the local frame is the ENU tangent plane
      // there, and R_n^m follows each exposure (DESIGN.md section 2).
      project_.frame = origin_ ? MappingFrame::LocalTangentPlane(*origin_)
                               : MappingFrame::Local();
    } else {
      Eigen::Vector3d origin;
      if (origin_) {
        origin = *origin_;
      } else {
        // Centroid of the GNSS positions (else of the ground points), taken
        // in ECEF so that it is well defined anywhere, at height 0.
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int count = 0;
        for (size_t i = 0; i < project_.images.size(); ++i) {
          if (!project_.images[i].gnss_imu.has_position) continue;
          sum += EcefFromGeodetic(image_positions_[i].lat_lon_h);
          ++count;
        }
        if (count == 0) {
          for (const PendingPosition& p : point_positions_) {
            sum += EcefFromGeodetic(p.lat_lon_h);
            ++count;
          }
        }
        if (count == 0) {
          yaml_.Fail(root_,
                     "origin",
                     "no GNSS position or ground point to put the mapping "
                     "frame origin at: give `origin`");
        }
        origin = GeodeticFromEcef(sum / count);
        origin.z() = 0.0;
      }
      project_.frame = std::make_shared<MappingFrame>(project_.crs, origin);
    }
    const MappingFrame& frame = *project_.frame;
    for (size_t i = 0; i < project_.images.size(); ++i) {
      GnssImuObservation& obs = project_.images[i].gnss_imu;
      const PendingPosition& p = image_positions_[i];
      if (frame.is_local()) {
        obs.position_in_mapping = p.in_crs;
        obs.mapping_from_nav = frame.MappingFromNavAt(p.in_crs);
      } else if (obs.has_position) {
        obs.position_in_mapping = frame.MappingFromGeodetic(p.lat_lon_h);
        obs.mapping_from_nav = frame.MappingFromNav(p.lat_lon_h);
      } else {
        // No position: R_n^m at the origin (the best available).
        obs.mapping_from_nav = frame.MappingFromNav(frame.origin_lat_lon_h());
      }
    }
    // A local frame without an origin has one R_n^m (the NED -> ENU axis
    // swap) for the whole block: exact only over a small area, where the
    // local vertical turns by (distance / earth radius).
    if (frame.is_local() && !frame.has_tangent_origin()) {
      Eigen::AlignedBox3d box;
      bool attitudes = false;
      for (const Image& image : project_.images) {
        if (!image.gnss_imu.has_attitude || !image.gnss_imu.has_position)
          continue;
        attitudes = true;
        box.extend(image.gnss_imu.position_in_mapping);
      }
      const double tilt_rad =
          attitudes ? 0.5 * box.sizes().head<2>().norm() / 6371000.0 : 0.0;
      if (tilt_rad > MgonToRad(1.0)) {
        LOG(WARNING) << project_.path
                     << ": crs local without `origin`: one R_n^m for a block "
                        "of "
                     << static_cast<int>(box.sizes().head<2>().norm())
                     << " m, whose local vertical turns by up to "
                     << RadToMgon(tilt_rad)
                     << " mgon across it; give `origin: [lat, lon, h]` of "
                        "the local frame (ENU axes) so that R_n^m follows "
                        "each exposure";
      }
    }
    for (size_t i = 0; i < project_.ground_points.size(); ++i) {
      const PendingPosition& p = point_positions_[i];
      project_.ground_points[i].position_in_mapping =
          frame.is_local() ? p.in_crs : frame.MappingFromGeodetic(p.lat_lon_h);
    }
  }

  YamlReader yaml_;
  YAML::Node root_;
  Project project_;
  std::unique_ptr<CrsTransformer> transformer_;  // null for `local`
  std::optional<Eigen::Vector3d> origin_;
  std::string calibration_path_;
  std::string geo_path_;       // geo.txt: `geo`, else found beside the images
  bool geo_disabled_ = false;  // `geo: none`
  CameraId first_camera_id_ = kInvalidCameraId;
  bool mounting_given_ = false;
  bool gnss_sigma_given_ = false;
  bool imu_sigma_given_ = false;
  bool image_sigma_given_ = false;
  std::vector<PendingPosition> image_positions_;  // per image
  std::vector<PendingPosition> point_positions_;  // per ground point
};

}  // namespace

Project LoadProject(const std::string& yaml_path) {
  return ProjectLoader(yaml_path).Load();
}

}  // namespace aat

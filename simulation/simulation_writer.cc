// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/simulation_writer.h"

#include "core/atomic_file.h"
#include "core/logging.h"
#include "core/rotation.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string_view>

namespace aat {
namespace {

namespace fs = std::filesystem;

// Fixed-point text of a number; "-0.000" becomes "0.000" so that the bytes
// do not depend on the sign of a rounded zero.
std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  std::string text = buffer;
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) {
    text.erase(0, 1);
  }
  return text;
}

// Up to 12 significant digits (calibration values of any magnitude).
std::string General(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.12g", value == 0.0 ? 0.0 : value);
  return buffer;
}

std::string FixedList(const Eigen::Vector3d& v, int decimals) {
  return "[" + Fixed(v.x(), decimals) + ", " + Fixed(v.y(), decimals) + ", " +
         Fixed(v.z(), decimals) + "]";
}

std::string GeneralList(const Eigen::Vector3d& v) {
  return "[" + General(v.x()) + ", " + General(v.y()) + ", " + General(v.z()) +
         "]";
}

std::string YamlQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

// Decimals of angles in the written unit: 1e-8 gon or degree, 1e-10 rad.
int AngleDecimals(AngleUnit unit) { return unit == AngleUnit::RAD ? 10 : 8; }

const char* RoleName(GroundPointRole role) {
  return role == GroundPointRole::CHECK ? "check" : "control";
}

// The subset of the block a project holds.
struct ProjectContent {
  std::vector<size_t> exposures;                  // block indices
  std::vector<int> project_index_of_exposure;     // block index -> -1 or index
  std::vector<size_t> ground_points, tie_points;  // block point indices
  std::vector<size_t> ground_measurements, tie_measurements;
};

ProjectContent SelectContent(const SimulatedBlock& block,
                             const SimulatedProjectSpec& spec) {
  const std::set<int> flights(spec.flight_indices.begin(),
                              spec.flight_indices.end());
  ProjectContent content;
  content.project_index_of_exposure.assign(block.exposures.size(), -1);
  for (size_t e = 0; e < block.exposures.size(); ++e) {
    if (flights.count(block.exposures[e].flight_index) == 0) continue;
    content.project_index_of_exposure[e] =
        static_cast<int>(content.exposures.size());
    content.exposures.push_back(e);
  }
  for (size_t p = 0; p < block.points.size(); ++p) {
    const SimulatedPoint& point = block.points[p];
    if (point.kind == SimulatedPointKind::GROUND) {
      content.ground_points.push_back(p);
    } else if (flights.count(point.flight_index) > 0) {
      content.tie_points.push_back(p);
    }
  }
  std::vector<size_t> order;
  for (size_t m = 0; m < block.measurements.size(); ++m) {
    if (content
            .project_index_of_exposure[block.measurements[m].exposure_index] >=
        0) {
      order.push_back(m);
    }
  }
  // By image (flying order), then by point.
  std::stable_sort(order.begin(), order.end(), [&block](size_t a, size_t b) {
    const SimulatedMeasurement& ma = block.measurements[a];
    const SimulatedMeasurement& mb = block.measurements[b];
    if (ma.exposure_index != mb.exposure_index) {
      return ma.exposure_index < mb.exposure_index;
    }
    return ma.point_index < mb.point_index;
  });
  for (const size_t m : order) {
    const SimulatedPoint& point =
        block.points[block.measurements[m].point_index];
    (point.kind == SimulatedPointKind::GROUND ? content.ground_measurements
                                              : content.tie_measurements)
        .push_back(m);
  }
  return content;
}

std::string ProjectYaml(const SimulatedBlock& block,
                        const SimulatedProjectSpec& spec,
                        bool with_images) {
  const SimulationOptions& options = block.options;
  const Camera& camera = block.certificate_camera;
  std::string y;
  y += "# Simulated project '" + spec.name + "': " + spec.description + "\n";
  y += "# Written by aat simulate (seed " + std::to_string(options.seed) +
       "); the ground truth is in truth/ (docs/project-file.md, \"Simulated "
       "projects\").\n";
  y += "crs: " + options.crs + "\n";
  y += "angle_unit: " + AngleUnitName(options.angle_unit) + "\n";
  y += "origin: [" + Fixed(options.origin_lat_lon_h.x(), 10) + ", " +
       Fixed(options.origin_lat_lon_h.y(), 10) + ", " +
       Fixed(options.origin_lat_lon_h.z(), 4) + "]\n";
  if (with_images) y += "images: images\n";
  y += "gnss_imu: gnss_imu.csv\n";
  y += "ground_points: ground_points.csv\n";
  y += "image_measurements: image_measurements.csv\n";
  if (options.tie_points.enabled) y += "tie_points: tie_measurements.csv\n";
  y += "cameras:\n";
  y += "  - id: " + std::to_string(camera.camera_id) + "\n";
  y += "    name: " + YamlQuoted(camera.name) + "\n";
  y += "    camera_constant_mm: " + Fixed(camera.camera_constant_mm, 6) + "\n";
  y += "    principal_point_mm: [" + Fixed(camera.principal_point_mm.x(), 6) +
       ", " + Fixed(camera.principal_point_mm.y(), 6) + "]\n";
  y += "    pixel_pitch_mm: " + Fixed(camera.pixel_pitch_mm, 7) + "\n";
  y += "    image_size_px: [" + std::to_string(camera.width_px) + ", " +
       std::to_string(camera.height_px) + "]\n";
  if (camera.k1 != 0 || camera.k2 != 0 || camera.k3 != 0 || camera.p1 != 0 ||
      camera.p2 != 0) {
    y += "    distortion: {k1: " + General(camera.k1) +
         ", k2: " + General(camera.k2) + ", k3: " + General(camera.k3) +
         ", p1: " + General(camera.p1) + ", p2: " + General(camera.p2) + "}\n";
  }
  if (!options.nominal_body_from_camera.isApprox(
          DefaultBodyFromCameraMounting(), 1e-15)) {
    const Eigen::Matrix3d& r = options.nominal_body_from_camera;
    y += "mounting:\n  body_from_camera: [";
    for (int row = 0; row < 3; ++row) {
      y += (row ? ", " : "") +
           GeneralList(Eigen::Vector3d(r(row, 0), r(row, 1), r(row, 2)));
    }
    y += "]\n";
  }
  y += "lever_arm:\n";
  y += "  offset_m: " + FixedList(options.lever_arm.offset_m, 4) + "\n";
  y += std::string("  frame: ") +
       (options.lever_arm.frame == LeverArmFrame::BODY ? "body" : "camera") +
       "\n";
  // The stochastic model states the simulated noise; sigmas of exactly 0
  // (noise switched off) are floored so that the weights stay finite.
  const ObservationNoiseOptions& noise = options.noise;
  const double gcp_sigma = std::max(options.ground_points.survey_sigma_m, 1e-3);
  Eigen::Vector3d imu_mgon;
  for (int k = 0; k < 3; ++k) {
    imu_mgon[k] = std::max(RadToMgon(noise.imu_sigma_rad[k]), 0.01);
  }
  y += "stochastic_model:\n";
  y += "  image_sigma_um: " +
       Fixed(std::max(noise.image_sigma_mm * 1e3, 0.1), 4) + "\n";
  y += "  gcp_sigma_xy_m: " + Fixed(gcp_sigma, 4) + "\n";
  y += "  gcp_sigma_z_m: " + Fixed(gcp_sigma, 4) + "\n";
  y += "  gnss_sigma_m: " +
       FixedList(noise.gnss_sigma_m.cwiseMax(Eigen::Vector3d::Constant(1e-3)),
                 4) +
       "\n";
  y += "  imu_sigma_mgon: " + FixedList(imu_mgon, 4) + "\n";
  return y;
}

// The true calibration, with the strip systematics of the project's strips
// only.
std::string CalibrationYaml(const SimulatedBlock& block,
                            const ProjectContent& content) {
  const SimulationOptions& options = block.options;
  const SystemCalibration& c = block.true_calibration;
  const AngleUnit unit = options.angle_unit;
  const double per_rad = FromRadians(1.0, unit);
  const Camera& t = block.true_camera;
  std::string y;
  y += "# True system calibration of the simulated block (aat simulate, seed " +
       std::to_string(options.seed) + ").\n";
  y += "# Calibration YAML (docs/project-file.md): `aat georef --calibration "
       "truth/calibration.yaml` applies it.\n";
  y += "# True camera = certificate + interior corrections: c = " +
       General(t.camera_constant_mm) +
       " mm, x0 = " + General(t.principal_point_mm.x()) +
       " mm, y0 = " + General(t.principal_point_mm.y()) +
       " mm, k1 = " + General(t.k1) + ", k2 = " + General(t.k2) +
       ", k3 = " + General(t.k3) + ", p1 = " + General(t.p1) +
       ", p2 = " + General(t.p2) + "\n";
  y += "angle_unit: " + AngleUnitName(unit) + "\n";
  y += "boresight_rpy: " + GeneralList(per_rad * c.boresight_rpy_rad) + "\n";
  y += "gnss_shift_m: " + GeneralList(c.gnss_shift_m) + "\n";
  y +=
      "lever_arm_correction_m: " + GeneralList(c.lever_arm_correction_m) + "\n";
  y += "time_offset_s: " + General(c.time_offset_s) + "\n";
  static const char* kInteriorKeys[kNumCameraParams] = {
      "dc_mm", "dx0_mm", "dy0_mm", "dk1", "dk2", "dk3", "dp1", "dp2"};
  y += "interior:";
  if (c.interior_corrections.empty()) y += " []";
  y += "\n";
  for (const auto& [camera_id, correction] : c.interior_corrections) {
    y += "  - camera: " + std::to_string(camera_id) + "\n";
    for (int k = 0; k < kNumCameraParams; ++k) {
      y += std::string("    ") + kInteriorKeys[k] + ": " +
           General(correction[k]) + "\n";
    }
  }
  std::map<StripId, StripSystematics> strips;
  for (const size_t e : content.exposures) {
    const auto it = c.strips.find(block.exposures[e].image.strip_id);
    if (it != c.strips.end()) strips.insert(*it);
  }
  y += "strips:";
  if (strips.empty()) y += " []";
  y += "\n";
  for (const auto& [strip_id, s] : strips) {
    y += "  - strip: " + std::to_string(strip_id) + "\n";
    y += "    t0_s: " + General(s.t0_s) + "\n";
    y += "    gnss_shift_m: " + GeneralList(s.gnss_shift_m) + "\n";
    y += "    gnss_drift_m_per_s: " + GeneralList(s.gnss_drift_m_per_s) + "\n";
    y += "    attitude_shift: " + GeneralList(per_rad * s.attitude_shift_rad) +
         "\n";
    y += "    attitude_drift_per_s: " +
         GeneralList(per_rad * s.attitude_drift_rad_per_s) + "\n";
  }
  return y;
}

// truth/terrain.tif (32-bit float heights, m, row 0 = northern edge, as
// simulation/terrain.h LoadTerrain reads it) and truth/terrain.yaml.
void WriteTerrainTruth(const Terrain& terrain, const std::string& truth) {
  cv::Mat heights(terrain.rows(), terrain.cols(), CV_32FC1);
  for (int r = 0; r < terrain.rows(); ++r) {
    for (int i = 0; i < terrain.cols(); ++i) {
      heights.at<float>(r, i) =
          static_cast<float>(terrain.NodeHeight(i, terrain.rows() - 1 - r));
    }
  }
  std::vector<uchar> bytes;
  if (!cv::imencode(".tif", heights, bytes)) {
    throw std::runtime_error("cannot encode " + truth + "/terrain.tif");
  }
  WriteFileAtomically(
      truth + "/terrain.tif",
      std::string_view(reinterpret_cast<const char*>(bytes.data()),
                       bytes.size()));
  const Eigen::Vector2d top_left =
      terrain.origin_in_mapping() +
      Eigen::Vector2d(0.0, (terrain.rows() - 1) * terrain.spacing_m());
  std::string y =
      "# True terrain (DEM) of the simulated block, mapping frame (ENU at "
      "the project's origin, m).\n"
      "# terrain.tif: 32-bit float heights, m; pixel (0, 0) is the "
      "north-west node; rows run southwards (simulation/terrain.h "
      "LoadTerrain).\n";
  y += "file: terrain.tif\n";
  y += "top_left_in_mapping_m: [" + Fixed(top_left.x(), 4) + ", " +
       Fixed(top_left.y(), 4) + "]\n";
  y += "spacing_m: " + Fixed(terrain.spacing_m(), 6) + "\n";
  y += "size_px: [" + std::to_string(terrain.cols()) + ", " +
       std::to_string(terrain.rows()) + "]\n";
  WriteFileAtomically(truth + "/terrain.yaml", y);
}

// Renders and writes images/<name> of every exposure of the project.
void WriteImages(const SimulatedBlock& block,
                 const ProjectContent& content,
                 const SimulatedImageOptions& images,
                 const std::string& dir,
                 SimulatedImagesSummary* summary) {
  THROW_CHECK(images.Check());
  THROW_CHECK(block.options.terrain != nullptr);
  const std::string images_dir = dir + "/images";
  std::error_code error;
  fs::create_directories(images_dir, error);
  if (error) {
    throw std::runtime_error("cannot create " + images_dir + ": " +
                             error.message());
  }
  const Texture texture = MakeDefaultTexture(images.texture);
  for (const size_t e : content.exposures) {
    const SimulatedExposure& exposure = block.exposures[e];
    RenderOptions render = images.render;
    render.seed = block.options.seed * 1000003ULL +
                  static_cast<uint64_t>(exposure.image.image_id);
    RenderSummary render_summary;
    const cv::Mat image = RenderImage(block.true_camera,
                                      exposure.true_eo,
                                      *block.options.terrain,
                                      texture,
                                      render,
                                      &render_summary);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<uint8_t> jpeg = EncodeJpeg(image, images.jpeg_quality);
    const std::string path = images_dir + "/" + exposure.image.name;
    WriteFileAtomically(
        path,
        std::string_view(reinterpret_cast<const char*>(jpeg.data()),
                         jpeg.size()));
    const double write_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    VLOG(1) << "rendered " << path << " in " << render_summary.seconds << " s ("
            << render_summary.MegapixelsPerSecond() << " MP/s)";
    if (summary != nullptr) {
      ++summary->num_images;
      summary->megapixels +=
          1e-6 * render_summary.width_px * render_summary.height_px;
      summary->render_seconds += render_summary.seconds;
      summary->write_seconds += write_seconds;
    }
  }
}

}  // namespace

bool SimulatedImageOptions::Check() const {
  CHECK_OPTION_GE(jpeg_quality, 1);
  CHECK_OPTION_LE(jpeg_quality, 100);
  CHECK_OPTION(texture.Check());
  CHECK_OPTION(render.Check());
  CHECK_OPTION(render.jpeg_quality == 0);
  return true;
}

bool SimulatedProjectSpec::Check(int num_flights) const {
  CHECK_OPTION(!name.empty());
  CHECK_OPTION(std::all_of(name.begin(), name.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' ||
           ch == '-';
  }));
  CHECK_OPTION(!flight_indices.empty());
  const std::set<int> distinct(flight_indices.begin(), flight_indices.end());
  CHECK_OPTION(distinct.size() == flight_indices.size());
  CHECK_OPTION(*distinct.begin() >= 0 && *distinct.rbegin() < num_flights);
  return true;
}

std::vector<GroundPointRole> GroundPointRoles(const SimulatedBlock& block,
                                              CheckPointRule rule) {
  std::vector<GroundPointRole> roles(block.points.size(),
                                     GroundPointRole::CONTROL);
  if (rule == CheckPointRule::NONE) return roles;
  const GroundPointOptions& grid = block.options.ground_points;
  if (rule == CheckPointRule::CHECKERBOARD) {
    const int num_grid = grid.grid_columns * grid.grid_rows;
    int index = 0;
    for (size_t p = 0; p < block.points.size(); ++p) {
      if (block.points[p].kind != SimulatedPointKind::GROUND) continue;
      const int row = index / grid.grid_columns;
      const int col = index % grid.grid_columns;
      if (index < num_grid && (row + col) % 2 == 1) {
        roles[p] = GroundPointRole::CHECK;
      }
      ++index;
    }
    return roles;
  }
  const GroundPointOptions& gp = block.options.ground_points;
  const Eigen::Vector2d corners[2] = {gp.field_min_xy_m, gp.field_max_xy_m};
  size_t nearest[2] = {0, 0};
  double best[2] = {1e300, 1e300};
  for (size_t p = 0; p < block.points.size(); ++p) {
    const SimulatedPoint& point = block.points[p];
    if (point.kind != SimulatedPointKind::GROUND) continue;
    roles[p] = GroundPointRole::CHECK;
    for (int k = 0; k < 2; ++k) {
      const double d = (point.true_in_mapping.head<2>() - corners[k]).norm();
      if (d < best[k]) {
        best[k] = d;
        nearest[k] = p;
      }
    }
  }
  roles[nearest[0]] = GroundPointRole::CONTROL;
  roles[nearest[1]] = GroundPointRole::CONTROL;
  return roles;
}

void WriteSimulatedProject(const SimulatedBlock& block,
                           const SimulatedProjectSpec& spec,
                           const std::string& dir,
                           const SimulatedImageOptions& images,
                           SimulatedImagesSummary* summary) {
  THROW_CHECK(spec.Check(static_cast<int>(block.options.flights.size())));
  const SimulationOptions& options = block.options;
  const MappingFrame& frame = *block.frame;
  const Camera& camera = block.certificate_camera;
  const AngleUnit unit = options.angle_unit;
  const int angle_decimals = AngleDecimals(unit);
  const ProjectContent content = SelectContent(block, spec);
  const std::vector<GroundPointRole> roles =
      GroundPointRoles(block, spec.check_points);

  std::error_code error;
  fs::create_directories(fs::path(dir) / "truth", error);
  if (error) {
    throw std::runtime_error("cannot create " + dir +
                             "/truth: " + error.message());
  }
  const std::string truth = dir + "/truth";

  // The images first: project.yaml (naming them) is written only once they
  // all exist.
  if (images.enabled) WriteImages(block, content, images, dir, summary);
  if (options.terrain) WriteTerrainTruth(*options.terrain, truth);

  // GNSS/IMU observations and their truth.
  std::string gnss = "image,time,strip,X,Y,Z,roll,pitch,yaw\n";
  std::string true_gnss =
      "# true GNSS antenna positions (crs " + options.crs +
      " and mapping frame), true IMU roll/pitch/yaw (" + AngleUnitName(unit) +
      ", no systematics, no noise), true velocity (mapping frame, m/s)\n"
      "image,time,strip,X,Y,Z,X_m,Y_m,Z_m,roll,pitch,yaw,vx,vy,vz\n";
  std::string orientation =
      "# true exterior orientation (aat simulate); crs: " + options.crs +
      "; angle_unit: " + AngleUnitName(unit) +
      "; R(omega,phi,kappa) = Rx Ry Rz maps image to mapping frame\n"
      "image,X0,Y0,Z0,X0_m,Y0_m,Z0_m,omega,phi,kappa,sigma_X0,sigma_Y0,"
      "sigma_Z0,sigma_omega,sigma_phi,sigma_kappa\n";
  for (const size_t e : content.exposures) {
    const SimulatedExposure& exposure = block.exposures[e];
    const Image& image = exposure.image;
    const std::string head = image.name + "," + Fixed(image.time_s, 3) + "," +
                             std::to_string(image.strip_id);
    const Eigen::Vector3d& crs = image.gnss_imu.position_in_crs;
    gnss += head + "," + Fixed(crs.x(), 4) + "," + Fixed(crs.y(), 4) + "," +
            Fixed(crs.z(), 4);
    for (int k = 0; k < 3; ++k) {
      gnss +=
          "," + Fixed(FromRadians(image.gnss_imu.roll_pitch_yaw_rad[k], unit),
                      angle_decimals);
    }
    gnss += "\n";

    const Eigen::Vector3d antenna_crs =
        frame.CrsFromMapping(exposure.true_antenna_in_mapping);
    true_gnss += head;
    for (int k = 0; k < 3; ++k) true_gnss += "," + Fixed(antenna_crs[k], 4);
    for (int k = 0; k < 3; ++k) {
      true_gnss += "," + Fixed(exposure.true_antenna_in_mapping[k], 4);
    }
    for (int k = 0; k < 3; ++k) {
      true_gnss +=
          "," + Fixed(FromRadians(exposure.true_roll_pitch_yaw_rad[k], unit),
                      angle_decimals);
    }
    for (int k = 0; k < 3; ++k) {
      true_gnss += "," + Fixed(exposure.velocity_m_per_s[k], 4);
    }
    true_gnss += "\n";

    const Eigen::Vector3d& center = exposure.true_eo.center_in_mapping;
    const Eigen::Vector3d center_crs = frame.CrsFromMapping(center);
    const Eigen::Vector3d opk =
        OpkFromRotation(exposure.true_eo.mapping_from_camera);
    orientation += image.name;
    for (int k = 0; k < 3; ++k) orientation += "," + Fixed(center_crs[k], 4);
    for (int k = 0; k < 3; ++k) orientation += "," + Fixed(center[k], 4);
    for (int k = 0; k < 3; ++k) {
      orientation += "," + Fixed(FromRadians(opk[k], unit), angle_decimals);
    }
    orientation += ",,,,,,\n";
  }
  WriteFileAtomically(dir + "/gnss_imu.csv", gnss);
  WriteFileAtomically(truth + "/gnss_imu.csv", true_gnss);
  WriteFileAtomically(truth + "/orientation.csv", orientation);

  // Ground points (surveyed) and the truth of every point.
  std::string ground = "id,X,Y,Z,role\n";
  std::string points = "# true object coordinates (crs " + options.crs +
                       " and mapping frame); role: control, check or tie\n"
                       "point,role,X,Y,Z,X_m,Y_m,Z_m\n";
  auto add_truth = [&](const SimulatedPoint& point, const char* role) {
    const Eigen::Vector3d crs = frame.CrsFromMapping(point.true_in_mapping);
    points += point.name + "," + role;
    for (int k = 0; k < 3; ++k) points += "," + Fixed(crs[k], 4);
    for (int k = 0; k < 3; ++k)
      points += "," + Fixed(point.true_in_mapping[k], 4);
    points += "\n";
  };
  for (const size_t p : content.ground_points) {
    const SimulatedPoint& point = block.points[p];
    const Eigen::Vector3d crs = frame.CrsFromMapping(point.observed_in_mapping);
    ground += point.name + "," + Fixed(crs.x(), 4) + "," + Fixed(crs.y(), 4) +
              "," + Fixed(crs.z(), 4) + "," + RoleName(roles[p]) + "\n";
    add_truth(point, RoleName(roles[p]));
  }
  for (const size_t p : content.tie_points) add_truth(block.points[p], "tie");
  WriteFileAtomically(dir + "/ground_points.csv", ground);
  WriteFileAtomically(truth + "/points.csv", points);

  // Image measurements: observed pixels, and the true image coordinates.
  std::string image_points =
      "# true image coordinates (mm, DESIGN.md section 2) and pixels, no "
      "noise\nimage,point,x_mm,y_mm,col,row\n";
  auto measurement_rows = [&](const std::vector<size_t>& indices) {
    std::string text = "image,point,col,row\n";
    for (const size_t m : indices) {
      const SimulatedMeasurement& measurement = block.measurements[m];
      const std::string names =
          block.exposures[measurement.exposure_index].image.name + "," +
          block.points[measurement.point_index].name;
      const Eigen::Vector2d pixel =
          camera.PixelFromImage(measurement.observed_xy_mm);
      text +=
          names + "," + Fixed(pixel.x(), 4) + "," + Fixed(pixel.y(), 4) + "\n";
      const Eigen::Vector2d true_pixel =
          camera.PixelFromImage(measurement.true_xy_mm);
      image_points += names + "," + Fixed(measurement.true_xy_mm.x(), 6) + "," +
                      Fixed(measurement.true_xy_mm.y(), 6) + "," +
                      Fixed(true_pixel.x(), 4) + "," +
                      Fixed(true_pixel.y(), 4) + "\n";
    }
    return text;
  };
  WriteFileAtomically(dir + "/image_measurements.csv",
                      measurement_rows(content.ground_measurements));
  if (options.tie_points.enabled) {
    WriteFileAtomically(dir + "/tie_measurements.csv",
                        measurement_rows(content.tie_measurements));
  }
  WriteFileAtomically(truth + "/image_points.csv", image_points);
  WriteFileAtomically(truth + "/calibration.yaml",
                      CalibrationYaml(block, content));
  WriteFileAtomically(dir + "/project.yaml",
                      ProjectYaml(block, spec, images.enabled));
}

void WriteSimulation(const SimulatedBlock& block,
                     const std::string& description,
                     const std::vector<SimulatedProjectSpec>& specs,
                     const std::string& out_dir,
                     const SimulatedImageOptions& images,
                     SimulatedImagesSummary* summary) {
  std::string readme = "# Simulated projects (aat simulate)\n\n" + description +
                       "\n\nSeed: " + std::to_string(block.options.seed) +
                       ". Each folder is a complete project (`project.yaml`) "
                       "with its ground truth in `truth/`; see "
                       "docs/project-file.md, \"Simulated projects\".\n\n";
  readme +=
      "| project | images | tie points | description |\n|---|---|---|---|\n";
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) {
    throw std::runtime_error("cannot create " + out_dir + ": " +
                             error.message());
  }
  for (const SimulatedProjectSpec& spec : specs) {
    WriteSimulatedProject(
        block, spec, out_dir + "/" + spec.name, images, summary);
    int images = 0;
    for (const int f : spec.flight_indices) images += block.NumExposures(f);
    int ties = 0;
    for (const SimulatedPoint& point : block.points) {
      if (point.kind == SimulatedPointKind::TIE &&
          std::count(spec.flight_indices.begin(),
                     spec.flight_indices.end(),
                     point.flight_index) > 0) {
        ++ties;
      }
    }
    readme += "| `" + spec.name + "` | " + std::to_string(images) + " | " +
              std::to_string(ties) + " | " + spec.description + " |\n";
  }
  WriteFileAtomically(out_dir + "/README.md", readme);
}

}  // namespace aat

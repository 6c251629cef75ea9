// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A small synthetic aerial block with known truth, for the adjustment's unit
// tests (independent of the simulator in simulation/). Header-only, test use.
//
// Flights of parallel strips (optionally alternating in direction, optionally
// cross strips) over a smooth terrain in a `local` mapping frame (ENU); per
// exposure a slightly different R_n^m (meridian convergence and earth
// curvature), truth EO from the full GNSS/IMU chain with a truth calibration
// (boresight, GNSS shift, lever arm, dc, dx0, dy0), observations with
// Gaussian noise of the seed's stochastic model: image 6 um, GNSS 0.1 m,
// IMU 5.5/5.5/8.9 mgon, GCP 1 cm.

#include "core/geodesy.h"
#include "core/rotation.h"
#include "core/scene.h"
#include "core/sensor_orientation.h"
#include "core/units.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <random>
#include <vector>

namespace aat::testing {

struct SyntheticFlight {
  double image_scale = 5000.0;  // flying height above ground = c * scale
  int num_strips = 3;
  int images_per_strip = 8;
  bool alternate_directions = true;  // every other strip flown back
  bool cross_strip = false;          // one extra strip along north
  double overlap = 0.6;              // forward and side
};

struct SyntheticBlockOptions {
  std::vector<SyntheticFlight> flights = {SyntheticFlight()};
  int num_tie_points = 800;
  int num_gcps = 6;
  int num_icps = 4;
  double terrain_relief_m = 30.0;
  double image_sigma_mm = 0.006;
  Eigen::Vector3d gnss_sigma_m = Eigen::Vector3d(0.1, 0.1, 0.1);
  Eigen::Vector3d imu_sigma_rad =
      Eigen::Vector3d(MgonToRad(5.5), MgonToRad(5.5), MgonToRad(8.9));
  double gcp_sigma_m = 0.01;
  // Truth calibration (the project's a-priori calibration is zero).
  Eigen::Vector3d boresight_rpy_rad =
      Eigen::Vector3d(GonToRad(0.1041), GonToRad(0.0532), GonToRad(0.0383));
  Eigen::Vector3d gnss_shift_m = Eigen::Vector3d(0.108, -0.033, 0.091);
  double dc_mm = -0.0068;
  double dx0_mm = -0.0071;
  double dy0_mm = 0.0656;
  Eigen::Vector3d lever_arm_body_m = Eigen::Vector3d(0.2, 0.1, -1.6);
  bool add_noise = true;
  unsigned seed = 7;
  // Rolling shutter: readout time of the frame (s, 0: global shutter) and
  // the sigma of each image's true angular rate during it (camera frame,
  // rad/s); the image point of a row is the projection from the pose at its
  // row time, with the exposure's velocity along its strip.
  double rolling_shutter_readout_s = 0.0;
  double shutter_rate_sigma_rad_s = 0.0;
};

struct SyntheticBlock {
  Project project;
  std::vector<ImageMeasurement> tie_measurements;
  SystemCalibration truth_calibration;
  Camera truth_camera;
  std::map<ImageId, ExteriorOrientation> truth_eo;
  std::map<ImageId, Eigen::Vector3d> truth_velocity;      // m/s, mapping
  std::map<ImageId, Eigen::Vector3d> truth_shutter_rate;  // rad/s, camera
  std::map<PointId, Eigen::Vector3d> truth_tie_points;
  std::map<std::string, Eigen::Vector3d> truth_ground_points;
};

// Two calibration flights like the seed's: 1:5000 and 1:10000, two strips
// each flown in alternating directions plus a cross strip; every parameter
// of set 9 is determined.
inline SyntheticBlockOptions TwoHeightOptions(int num_tie_points = 900) {
  SyntheticBlockOptions options;
  SyntheticFlight large;
  large.image_scale = 5000.0;
  large.num_strips = 2;
  large.images_per_strip = 7;
  large.cross_strip = true;
  SyntheticFlight small;
  small.image_scale = 10000.0;
  small.num_strips = 2;
  small.images_per_strip = 5;
  small.cross_strip = true;
  options.flights.clear();
  options.flights.push_back(large);
  options.flights.push_back(small);
  options.num_tie_points = num_tie_points;
  return options;
}

inline double SyntheticTerrainHeight(double x, double y, double relief) {
  return relief * (0.6 * std::sin(x / 700.0) * std::cos(y / 900.0) +
                   0.4 * std::sin((x + y) / 350.0));
}

inline SyntheticBlock MakeSyntheticBlock(const SyntheticBlockOptions& options) {
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double noise = options.add_noise ? 1.0 : 0.0;
  auto gauss = [&]() { return noise * normal(rng); };
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  SyntheticBlock block;
  Project& project = block.project;
  project.crs = "local";
  project.frame = MappingFrame::Local();
  project.angle_unit = AngleUnit::GON;
  Camera camera;
  camera.camera_id = 1;
  camera.name = "RC30";
  camera.camera_constant_mm = 153.0;
  camera.pixel_pitch_mm = 0.02;
  camera.width_px = 11500;
  camera.height_px = 11500;
  camera.sigma << 0.005, 0.005, 0.005, 0, 0, 0, 0, 0;
  camera.rolling_shutter_readout_s = options.rolling_shutter_readout_s;
  project.cameras[1] = camera;
  block.truth_camera = camera;
  block.truth_camera.camera_constant_mm += options.dc_mm;
  block.truth_camera.principal_point_mm =
      Eigen::Vector2d(options.dx0_mm, options.dy0_mm);
  project.nominal_body_from_camera = DefaultBodyFromCameraMounting();
  project.lever_arm.offset_m = options.lever_arm_body_m;
  project.lever_arm.frame = LeverArmFrame::BODY;
  project.stochastic.image_sigma_mm = options.image_sigma_mm;
  project.stochastic.gnss_sigma_m = options.gnss_sigma_m;
  project.stochastic.imu_sigma_rad = options.imu_sigma_rad;
  project.stochastic.gcp_sigma_xy_m = options.gcp_sigma_m;
  project.stochastic.gcp_sigma_z_m = options.gcp_sigma_m;
  project.strip_options.from_column = true;

  SystemCalibration& truth = block.truth_calibration;
  truth.boresight_rpy_rad = options.boresight_rpy_rad;
  truth.gnss_shift_m = options.gnss_shift_m;
  Eigen::Matrix<double, kNumCameraParams, 1> correction =
      Eigen::Matrix<double, kNumCameraParams, 1>::Zero();
  correction[kParamC] = options.dc_mm;
  correction[kParamX0] = options.dx0_mm;
  correction[kParamY0] = options.dy0_mm;
  truth.interior_corrections[1] = correction;
  const Eigen::Matrix3d body_from_camera =
      BodyFromCamera(project.nominal_body_from_camera, truth.boresight_rpy_rad);
  const Eigen::Matrix3d enu_from_ned =
      (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();

  // Exposures. All flights are centred on the origin.
  const double format_mm = camera.WidthMm();
  double area_half_x = 0.0, area_half_y = 0.0;
  double time = 0.0;
  StripId strip_id = 0;
  const double speed = 70.0;
  for (const SyntheticFlight& flight : options.flights) {
    const double height = camera.camera_constant_mm * flight.image_scale * 1e-3;
    const double footprint = format_mm * flight.image_scale * 1e-3;
    const double base = footprint * (1.0 - flight.overlap);
    const double length = base * (flight.images_per_strip - 1);
    const double spacing = footprint * (1.0 - flight.overlap);
    area_half_x = std::max(area_half_x, 0.5 * length + 0.3 * footprint);
    area_half_y = std::max(
        area_half_y, 0.5 * spacing * (flight.num_strips - 1) + 0.3 * footprint);
    const int strips = flight.num_strips + (flight.cross_strip ? 1 : 0);
    for (int s = 0; s < strips; ++s) {
      ++strip_id;
      const bool cross = s == flight.num_strips;
      const bool back = flight.alternate_directions && (s % 2 == 1);
      for (int k = 0; k < flight.images_per_strip; ++k) {
        const double along =
            -0.5 * length + base * (back ? flight.images_per_strip - 1 - k : k);
        Eigen::Vector3d center;
        double heading;
        if (!cross) {
          const double y =
              -0.5 * spacing * (flight.num_strips - 1) + spacing * s;
          center = Eigen::Vector3d(along, y, 0.0);
          heading = back ? -kPi / 2 : kPi / 2;  // west / east
        } else {
          center = Eigen::Vector3d(0.0, along, 0.0);
          heading = back ? kPi : 0.0;
        }
        center.z() = height + 5.0 * gauss();
        center.x() += 3.0 * gauss();
        center.y() += 3.0 * gauss();
        Image image;
        image.image_id = static_cast<ImageId>(project.images.size() + 1);
        image.name = "img_" + std::to_string(image.image_id) + ".tif";
        image.camera_id = 1;
        image.time_s = time;
        time += base / speed;
        image.strip_id = strip_id;
        // R_n^m varies per exposure (convergence and curvature, a few 1e-4).
        const Eigen::Matrix3d mapping_from_nav =
            RotationZ(-2.7e-7 * center.x()) * RotationX(-1.57e-7 * center.y()) *
            RotationY(1.57e-7 * center.x()) * enu_from_ned;
        const Eigen::Vector3d rpy(DegToRad(1.0) * normal(rng),
                                  DegToRad(1.0) * normal(rng),
                                  heading + DegToRad(2.0) * normal(rng));
        ExteriorOrientation eo;
        eo.center_in_mapping = center;
        eo.mapping_from_camera =
            MappingFromCamera(mapping_from_nav, rpy, body_from_camera);
        block.truth_eo[image.image_id] = eo;
        block.truth_velocity[image.image_id] =
            speed * Eigen::Vector3d(std::sin(heading), std::cos(heading), 0.0);
        Eigen::Vector3d rate = Eigen::Vector3d::Zero();
        if (options.shutter_rate_sigma_rad_s > 0.0) {  // keeps other draws
          rate = options.shutter_rate_sigma_rad_s *
                 Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
        }
        block.truth_shutter_rate[image.image_id] = rate;
        const Eigen::Vector3d lever_in_camera = LeverArmInCamera(
            project.lever_arm, Eigen::Vector3d::Zero(), body_from_camera);
        GnssImuObservation& g = image.gnss_imu;
        g.has_position = true;
        g.has_attitude = true;
        g.mapping_from_nav = mapping_from_nav;
        g.position_in_mapping = center +
                                eo.mapping_from_camera * lever_in_camera +
                                truth.gnss_shift_m;
        for (int i = 0; i < 3; ++i) {
          g.position_in_mapping[i] += options.gnss_sigma_m[i] * gauss();
        }
        g.position_in_crs = g.position_in_mapping;
        g.roll_pitch_yaw_rad = rpy;
        for (int i = 0; i < 3; ++i) {
          g.roll_pitch_yaw_rad[i] += options.imu_sigma_rad[i] * gauss();
        }
        g.roll_pitch_yaw_rad.z() = WrapAngle(g.roll_pitch_yaw_rad.z());
        project.images.push_back(image);
      }
      time += 120.0;  // turn
    }
  }

  // Object points and their image measurements.
  auto measure = [&](const Eigen::Vector3d& x,
                     PointId id,
                     std::vector<ImageMeasurement>* out) {
    int rays = 0;
    for (const Image& image : project.images) {
      const ExteriorOrientation& eo = block.truth_eo[image.image_id];
      Eigen::Vector2d xy;
      if (!block.truth_camera.Project(eo.CameraFromMapping(x), &xy)) continue;
      const double readout = options.rolling_shutter_readout_s;
      for (int k = 0; readout > 0.0 && k < 10; ++k) {
        // The row's pose, then the row again (a fixed point: converges for
        // any motion that moves a point by less than the image per readout).
        const double tau = -xy.y() / block.truth_camera.HeightMm() * readout;
        const Eigen::Vector3d angle =
            block.truth_shutter_rate[image.image_id] * tau;
        ExteriorOrientation at_row = eo;
        at_row.center_in_mapping += block.truth_velocity[image.image_id] * tau;
        if (angle.norm() > 0.0) {
          at_row.mapping_from_camera =
              eo.mapping_from_camera *
              Eigen::AngleAxisd(angle.norm(), angle.normalized())
                  .toRotationMatrix();
        }
        if (!block.truth_camera.Project(at_row.CameraFromMapping(x), &xy))
          break;
      }
      if (!block.truth_camera.IsInsideFormat(xy * 1.02)) continue;
      ImageMeasurement m;
      m.image_id = image.image_id;
      m.point_id = id;
      m.xy_mm = xy + options.image_sigma_mm * Eigen::Vector2d(gauss(), gauss());
      out->push_back(m);
      ++rays;
    }
    return rays;
  };
  auto random_ground = [&](double margin) {
    const double x = (2.0 * uniform(rng) - 1.0) * (area_half_x - margin);
    const double y = (2.0 * uniform(rng) - 1.0) * (area_half_y - margin);
    return Eigen::Vector3d(
        x, y, SyntheticTerrainHeight(x, y, options.terrain_relief_m));
  };
  for (int t = 0; t < options.num_tie_points; ++t) {
    const Eigen::Vector3d x = random_ground(0.0);
    std::vector<ImageMeasurement> ms;
    const PointId id = static_cast<PointId>(t + 1);
    if (measure(x, id, &ms) < 2) continue;
    block.truth_tie_points[id] = x;
    block.tie_measurements.insert(
        block.tie_measurements.end(), ms.begin(), ms.end());
  }
  // GCPs on a ring at the block's border, then ICPs inside.
  const int num_ground = options.num_gcps + options.num_icps;
  for (int g = 0; g < num_ground; ++g) {
    const bool control = g < options.num_gcps;
    Eigen::Vector3d x;
    if (control) {
      const double a = 2.0 * kPi * g / std::max(1, options.num_gcps);
      const double px = 0.75 * area_half_x * std::cos(a);
      const double py = 0.75 * area_half_y * std::sin(a);
      x = Eigen::Vector3d(
          px, py, SyntheticTerrainHeight(px, py, options.terrain_relief_m));
    } else {
      x = random_ground(0.2 * area_half_y);
    }
    GroundPoint point;
    point.point_id = static_cast<PointId>(g + 1);
    point.name = (control ? "GCP" : "ICP") + std::to_string(g + 1);
    point.role = control ? GroundPointRole::CONTROL : GroundPointRole::CHECK;
    point.sigma_xy_m = options.gcp_sigma_m;
    point.sigma_z_m = options.gcp_sigma_m;
    block.truth_ground_points[point.name] = x;
    point.position_in_mapping =
        x + options.gcp_sigma_m * Eigen::Vector3d(gauss(), gauss(), gauss());
    point.position_in_crs = point.position_in_mapping;
    std::vector<ImageMeasurement> ms;
    measure(x, point.point_id, &ms);
    project.measurements.insert(
        project.measurements.end(), ms.begin(), ms.end());
    project.ground_points.push_back(point);
  }
  return block;
}

}  // namespace aat::testing

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Scene and project types shared by io, matching, adjustment and pipeline.
// All positions are in the mapping frame `m` (DESIGN.md section 2) unless a
// name says otherwise; all angles in radians.

#include "core/camera.h"
#include "core/geodesy.h"
#include "core/types.h"
#include "core/units.h"

#include <Eigen/Core>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace aat {

// Exterior orientation of one image: projection centre X0 and R(omega, phi,
// kappa) = mapping_from_camera (DESIGN.md section 2).
struct ExteriorOrientation {
  Eigen::Vector3d center_in_mapping = Eigen::Vector3d::Zero();
  Eigen::Matrix3d mapping_from_camera = Eigen::Matrix3d::Identity();
  // Camera-frame coordinates of a mapping-frame point: R^T (X - X0).
  Eigen::Vector3d CameraFromMapping(const Eigen::Vector3d& x) const {
    return mapping_from_camera.transpose() * (x - center_in_mapping);
  }
};

// GNSS/IMU observation of one exposure.
struct GnssImuObservation {
  bool has_position = false;
  bool has_attitude = false;
  // GNSS antenna position, mapping frame, m.
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  // The same position as read, in the project CRS (visualization order).
  Eigen::Vector3d position_in_crs = Eigen::Vector3d::Zero();
  // R_n^m at this exposure, from its own latitude and longitude.
  Eigen::Matrix3d mapping_from_nav = Eigen::Matrix3d::Identity();
  // IMU roll, pitch, yaw (R_b^n = Rz(yaw) Ry(pitch) Rx(roll)), rad.
  Eigen::Vector3d roll_pitch_yaw_rad = Eigen::Vector3d::Zero();
  // Per-observation standard deviations; unset: the project's stochastic
  // model applies.
  std::optional<Eigen::Vector3d> position_sigma_m;
  std::optional<Eigen::Vector3d> attitude_sigma_rad;
};

struct Image {
  ImageId image_id = kInvalidImageId;
  std::string name;  // File name (no folder), unique in the project.
  CameraId camera_id = kInvalidCameraId;
  double time_s = 0.0;  // Exposure time (GNSS time scale), s.
  StripId strip_id = kInvalidStripId;
  GnssImuObservation gnss_imu;
  // Height above the take-off point (DJI XMP RelativeAltitude, barometric),
  // m; unset for other images.
  std::optional<double> height_above_takeoff_m;
};

enum class GroundPointRole { CONTROL, CHECK };

// A ground control point (GCP) or independent check point (ICP).
struct GroundPoint {
  PointId point_id = kInvalidPointId;
  std::string name;
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_in_crs = Eigen::Vector3d::Zero();
  double sigma_xy_m = 0.01;
  double sigma_z_m = 0.01;
  GroundPointRole role = GroundPointRole::CONTROL;
};

// Image measurement of a ground point (or tie point) in image millimetres.
struct ImageMeasurement {
  ImageId image_id = kInvalidImageId;
  PointId point_id = kInvalidPointId;
  Eigen::Vector2d xy_mm = Eigen::Vector2d::Zero();
  double sigma_mm = 0.0;  // 0: the project's image sigma applies.
};

enum class LeverArmFrame { CAMERA, BODY };

// GNSS antenna offset from the projection centre (seed eq. 3).
struct LeverArm {
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  LeverArmFrame frame = LeverArmFrame::BODY;
  Eigen::Vector3d sigma_m = Eigen::Vector3d::Zero();  // 0: exactly known.
};

// Stochastic model; defaults are the seed's table 3 (DESIGN.md section 3).
struct StochasticModel {
  double image_sigma_mm = 0.006;  // 6 um
  double gcp_sigma_xy_m = 0.01;   // used when a GCP row has no sigma
  double gcp_sigma_z_m = 0.01;
  Eigen::Vector3d gnss_sigma_m = Eigen::Vector3d(0.1, 0.1, 0.1);
  // roll, pitch 5.5 mgon; yaw 8.9 mgon.
  Eigen::Vector3d imu_sigma_rad =
      Eigen::Vector3d(MgonToRad(5.5), MgonToRad(5.5), MgonToRad(8.9));
};

// How exposures are grouped into strips when the GNSS/IMU file has no strip
// column: a new strip starts where the heading changes by more than
// `max_heading_change_rad` or the time gap exceeds `max_time_gap_s`.
struct StripOptions {
  bool from_column = false;  // true when the input had a strip column
  double max_heading_change_rad = DegToRad(30.0);
  double max_time_gap_s = 60.0;
};

// Shift and drift of one strip (seed eq. 5): value(t) = shift + (t-t0) drift.
struct StripSystematics {
  double t0_s = 0.0;
  Eigen::Vector3d gnss_shift_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d gnss_drift_m_per_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_shift_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_drift_rad_per_s = Eigen::Vector3d::Zero();
};

// The system calibration of the GNSS/IMU/camera system. Direct
// georeferencing applies it; the adjustment estimates it.
struct SystemCalibration {
  // Boresight misalignment (droll, dpitch, dyaw) about the body axes, rad;
  // R_c^b = RotationFromRollPitchYaw(boresight) * R_c^b0 (core/rotation.h).
  Eigen::Vector3d boresight_rpy_rad = Eigen::Vector3d::Zero();
  // Block-wide GNSS shift, mapping frame, m.
  Eigen::Vector3d gnss_shift_m = Eigen::Vector3d::Zero();
  // Lever-arm refinement added to the project's lever arm (same frame), m.
  Eigen::Vector3d lever_arm_correction_m = Eigen::Vector3d::Zero();
  // GNSS/camera time offset dt, s (DESIGN.md section 3: X0 at t + dt): the
  // exposure recorded at t took place at GNSS time t + dt, so the GNSS
  // position of t lags the camera's antenna by v dt,
  // X_GNSS_obs = X0 + R d + shift - v dt (v: trajectory velocity).
  double time_offset_s = 0.0;
  // Interior orientation under flight conditions per camera: corrections
  // (dc, dx0, dy0, dk1, ..., dp2) added to the certificate values.
  std::map<CameraId, Eigen::Matrix<double, kNumCameraParams, 1>>
      interior_corrections;
  // Optional per-strip shift/drift.
  std::map<StripId, StripSystematics> strips;

  // Interior correction of a camera (zero when absent).
  Eigen::Matrix<double, kNumCameraParams, 1> InteriorCorrection(
      CameraId camera_id) const;
};

// Everything a project file describes, resolved into the mapping frame.
struct Project {
  std::string path;      // project.yaml as given
  std::string base_dir;  // folder of project.yaml; relative paths start here
  std::string crs = "local";
  AngleUnit angle_unit = AngleUnit::DEG;
  std::shared_ptr<MappingFrame> frame;
  std::string images_dir;  // resolved, may be empty
  std::string gnss_imu_path, ground_points_path, measurements_path,
      gcp_list_path;            // resolved, empty when absent
  std::string tie_points_path;  // external tie points (`tie_points` key)
  std::map<CameraId, Camera> cameras;
  Eigen::Matrix3d nominal_body_from_camera = Eigen::Matrix3d::Identity();
  LeverArm lever_arm;
  StochasticModel stochastic;
  StripOptions strip_options;
  SystemCalibration calibration;  // a-priori calibration (project or file)
  std::vector<Image> images;      // image_id = index + 1
  std::vector<GroundPoint> ground_points;
  std::vector<ImageMeasurement> measurements;  // of ground points
  // Tie-point image measurements given with the project (`tie_points`:
  // simulated, or imported from another AAT); point ids are tie-point ids,
  // a namespace of their own. Automatic matching produces its own.
  std::vector<ImageMeasurement> tie_measurements;

  const Image* FindImage(const std::string& name) const;
  const GroundPoint* FindGroundPoint(const std::string& name) const;
  const Camera& CameraOf(const Image& image) const;
};

// The mean terrain height (mapping frame Z, m) that the project knows of, a
// default for pair selection and guided matching: the mean of its ground
// points; else the mean take-off height of the images that have a position
// and a height above take-off (GNSS Z minus DJI RelativeAltitude: a drone
// folder flown over the take-off area); nullopt when it knows none.
std::optional<double> KnownTerrainHeight(const Project& project);
// KnownTerrainHeight, else 0.
double MeanTerrainHeight(const Project& project);

}  // namespace aat

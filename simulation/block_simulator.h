// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Block simulator with ground truth (issue 3): flights of straight strips over
// an analytic terrain (or a DEM, SimulationOptions::terrain), a frame camera, signalised ground points, tie points in
// the von Gruber positions, the true exterior orientation of every exposure,
// a true system calibration, and the observations an aerial triangulation
// with GNSS/IMU gets (image coordinates, GNSS antenna positions, IMU
// roll/pitch/yaw, surveyed ground point coordinates), each with Gaussian
// noise of a configured sigma. No images are rendered here.
//
// Frames (DESIGN.md section 2). Everything is generated in the mapping frame
// `m`, the ENU tangent plane at `origin_lat_lon_h` (X east, Y north, Z up, m);
// the writer converts into the project CRS with MappingFrame::CrsFromMapping.
// R_n^m is taken per exposure from its own position, so meridian convergence
// and earth curvature are in the data.
//
// Trajectory and true attitude. A strip is a straight line in `m` at the
// flying height H = c * scale_number (m, c in m) above the relief's mean
// height; exposures are spaced by the air base B = (1 - forward_overlap) *
// format * scale_number. The camera platform (gyro-stabilised mount, as in the
// seed's RC30 on a PAV30) flies a nominal body frame `p` (x along the track,
// y right, z down) with small random roll and pitch per exposure and a heading
// that follows the track plus a random offset per pass and per exposure; the
// camera sits in it with the NOMINAL mounting, so its footprint is aligned
// with the strip:
//   R_c^m = R_n^m(X0) * Rz(heading) Ry(pitch) Rx(roll) * R_c^b0.
// The IMU body frame `b` is misaligned against the camera by the true
// boresight: R_c^b = RotationFromRollPitchYaw(boresight) * R_c^b0
// (core/rotation.h BodyFromCamera). The seed's 161.8 gon yaw "boresight" thus
// means the IMU's yaw differs from the track heading by about 146 degrees,
// while the images stay aligned with the strip.
//
// Observations, by inverting the chain of core/sensor_orientation.h with the
// very functions DirectGeoreference uses (so the sign conventions agree
// exactly):
//   d_c       = LeverArmInCamera(lever_arm, true correction, true R_c^b)
//   X_antenna = X0 + R_c^m d_c
//   rpy_true  = RollPitchYawFromCamera(R_n^m(X_antenna), R_c^m, true R_c^b)
//   X_GNSS    = X_antenna + GnssOffset(truth, image, v) + N(0, sigma_gnss)
//   rpy_obs   = rpy_true + AttitudeOffset(truth, image) + N(0, sigma_imu)
//               (each angle wrapped to (-pi, pi])
//   x'_obs    = Camera::Project(true camera, R^T (X - X0)) + N(0, sigma_img)
// with v the true trajectory velocity (along the track at the ground speed)
// and the true camera = certificate + the true interior corrections (dc, dx0,
// dy0 and distortion). The image's mapping_from_nav is set as a reader sets
// it: R_n^m at the observed GNSS position.
//
// Tie points (von Gruber positions). Every model (two consecutive exposures
// of a pass) gets 9 positions: along the track at the nadir of each of its
// two exposures and midway between them, across the track at 0 and
// +-across_offset_mm (image scale). Positions at an exposure's nadir are
// shared by its two models, so a strip line of N exposures has (2N - 1)
// along-track stations and 3 (2N - 1) positions; each position carries
// `points_per_position` points jittered uniformly by +-jitter_mm (image
// scale) along and across the track, on the terrain. A line flown twice gets
// one set. A tie point is measured in every image of its own flight where it
// projects inside the format less `format_margin_mm`; points with fewer than
// `min_rays` measurements are dropped. Tie points of different flights are
// never linked.
//
// Ground points. A jittered grid of columns x rows points over the test field
// plus explicit extra points, on the terrain; surveyed coordinates = truth +
// N(0, survey_sigma_m) per axis. They are measured in every image (of every
// flight) in which they project inside the format less the margin. Which of
// them are control or check points is decided per written project
// (simulation/simulation_writer.h).
//
// Randomness: simulation/random.h, one stream per component.

#include "core/camera.h"
#include "core/geodesy.h"
#include "core/rotation.h"
#include "core/scene.h"
#include "core/units.h"
#include "simulation/random.h"
#include "simulation/terrain.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace aat {

// Gentle analytic relief in the mapping frame (Z up, m):
//   H(x, y) = mean_height_m + amplitude_m * [ 0.6 sin(2 pi x / L + 0.3)
//               cos(2 pi y / (1.3 L) - 0.5)
//             + 0.4 sin(2 pi (0.6 x - 0.8 y) / (0.45 L) + 1.1) ]
// with L = wavelength_m. |H - mean| <= amplitude_m; the largest slope is
// below 2 pi amplitude / L * (0.6 / 1 + 0.4 / 0.45) ~ 1.5 * 2 pi A / L
// (4.7 % for the defaults).
struct ReliefOptions {
  // Mean terrain height in `m`, m (the Fredrikstad field lies a few tens of
  // metres above the ellipsoid).
  double mean_height_m = 60.0;
  // Amplitude of the relief, m; >= 0 (0: flat).
  double amplitude_m = 20.0;
  // Dominant wavelength L, m; > 0.
  double wavelength_m = 4000.0;

  bool Check() const;
};

// H(x, y) of ReliefOptions, m.
double ReliefHeight(const ReliefOptions& options, double x_m, double y_m);

// One straight flight line. Exposures are centred on the segment from
// start to end and cover it: N = ceil(L / B) + 1 + 2 * extra_exposures_per_end
// exposures for a segment of length L and air base B.
struct StripSpec {
  // Start and end of the line, mapping frame (east, north), m; distinct.
  Eigen::Vector2d start_xy_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d end_xy_m = Eigen::Vector2d(1000.0, 0.0);
  // Flown a second time in the opposite direction right after the first pass.
  bool both_directions = false;
};

// One flight: a set of strips at one image scale.
struct FlightSpec {
  // Short name; prefixes the image names ("<name>_s<strip>_<k>"). Non-empty,
  // letters, digits and '-' only.
  std::string name = "flight";
  // Image scale 1 : scale_number at the mean terrain height; > 0. The flying
  // height above the mean terrain is c * scale_number.
  double scale_number = 5000.0;
  // Forward overlap, (0, 1).
  double forward_overlap = 0.6;
  // Exposures added beyond each end of a strip's segment; >= 0.
  int extra_exposures_per_end = 1;
  // Ground speed, m/s; > 0.
  double ground_speed_m_per_s = 70.0;
  // Time of the first exposure, s (GNSS time scale).
  double start_time_s = 0.0;
  // Time between the last exposure of a pass and the first of the next, s;
  // > 0. More than the 60 s strip gap of StripOptions, so strips are also
  // recognised from time gaps.
  double turn_time_s = 180.0;
  // The lines in flying order; non-empty.
  std::vector<StripSpec> strips;

  bool Check() const;
};

// Random deviations of the true trajectory from the nominal lines.
struct TrajectoryOptions {
  // Per exposure: roll and pitch of the camera platform, rad; >= 0.
  double roll_pitch_sigma_rad = DegToRad(0.3);
  // Per pass: heading offset from the track direction (residual crab of the
  // stabilised mount), rad; >= 0.
  double pass_heading_sigma_rad = DegToRad(0.5);
  // Per exposure: additional heading deviation, rad; >= 0.
  double heading_sigma_rad = DegToRad(0.1);
  // Per pass: cross-track and height offsets of the line, m; >= 0.
  double pass_offset_sigma_m = 5.0;
  // Per exposure: position jitter in X, Y, Z, m; >= 0.
  double position_sigma_m = 1.0;

  bool Check() const;
};

// Signalised ground points (GCPs/ICPs) of the test field.
struct GroundPointOptions {
  // Test field, mapping frame (east, north), m; min < max.
  Eigen::Vector2d field_min_xy_m = Eigen::Vector2d(-2500.0, -3000.0);
  Eigen::Vector2d field_max_xy_m = Eigen::Vector2d(2500.0, 3000.0);
  // Regular grid of columns x rows points (>= 2 each) whose outer lines lie
  // `inset_m` inside the field's boundary, then jittered. The default inset
  // keeps every point inside the coverage of the test block (nine strips at
  // 60 % side overlap cover 4830 m of the 5000 m field width).
  int grid_columns = 7;
  int grid_rows = 7;
  // >= 0, less than half the field's smaller side.
  double inset_m = 250.0;
  // Uniform jitter of every grid point, +- this fraction of the grid
  // spacing in each axis, points clamped to the field; [0, 0.5).
  double jitter_fraction = 0.15;
  // Extra points (east, north), m, appended after the grid points.
  std::vector<Eigen::Vector2d> extra_points_xy_m = {
      Eigen::Vector2d(-1250.0, -1500.0), Eigen::Vector2d(1250.0, 1500.0)};
  // Survey noise of the coordinates written to the project, per axis, m;
  // >= 0.
  double survey_sigma_m = 0.01;

  int NumPoints() const {
    return grid_columns * grid_rows +
           static_cast<int>(extra_points_xy_m.size());
  }
  bool Check() const;
};

// Tie points in the von Gruber positions (see the header comment).
struct TiePointOptions {
  bool enabled = true;
  // Points per von Gruber position; >= 1.
  int points_per_position = 3;
  // Across-track offset of the outer positions, image scale, mm; > 0.
  double across_offset_mm = 90.0;
  // Uniform jitter, +- this along and across, image scale, mm; >= 0.
  double jitter_mm = 5.0;
  // Points measured in fewer images are dropped; >= 2.
  int min_rays = 2;

  bool Check() const;
};

// Standard deviations of the simulated observations (defaults: seed table 3).
struct ObservationNoiseOptions {
  // Image coordinates, each axis, mm; >= 0.
  double image_sigma_mm = 0.006;
  // GNSS antenna position, X, Y, Z of `m`, m; >= 0.
  Eigen::Vector3d gnss_sigma_m = Eigen::Vector3d(0.1, 0.1, 0.1);
  // IMU roll, pitch, yaw, rad; >= 0.
  Eigen::Vector3d imu_sigma_rad =
      Eigen::Vector3d(MgonToRad(5.5), MgonToRad(5.5), MgonToRad(8.9));

  // Time-correlated trajectory errors on top of the white noise above: a
  // first-order Gauss-Markov process per axis and flight,
  //   e(t_k) = phi e(t_(k-1)) + w_k,  phi = exp(-(t_k - t_(k-1)) / tau),
  //   w_k ~ N(0, sigma^2 (1 - phi^2)),
  // started in its stationary state (e ~ N(0, sigma^2)) at the first
  // exposure of each flight, so every epoch has variance sigma^2 and
  // consecutive exposures (seconds apart, tau minutes) nearly the same
  // error. This is how a GNSS/IMU trajectory errs (seed section 4: the DSO
  // y-parallaxes of neighbouring images are smaller than independent
  // errors would give). Sigma zero: no such term. sigma >= 0; tau > 0 where
  // its sigma is > 0. Own random streams: the white noise is unchanged.
  Eigen::Vector3d gnss_markov_sigma_m = Eigen::Vector3d::Zero();
  double gnss_markov_time_s = 300.0;
  Eigen::Vector3d imu_markov_sigma_rad = Eigen::Vector3d::Zero();
  double imu_markov_time_s = 300.0;

  bool Check() const;
};

// The true system calibration (defaults: seed table 5, nine parameters).
struct TrueCalibrationOptions {
  // Boresight (droll, dpitch, dyaw) about the body axes, rad; R_c^b =
  // RotationFromRollPitchYaw(boresight) * R_c^b0.
  Eigen::Vector3d boresight_rpy_rad =
      Eigen::Vector3d(GonToRad(0.1032), GonToRad(0.0561), GonToRad(161.8383));
  // Block-wide GNSS shift, mapping frame, m.
  Eigen::Vector3d gnss_shift_m = Eigen::Vector3d(0.108, -0.033, 0.091);
  // Interior orientation under flight conditions: corrections added to the
  // certificate, mm (seed: dx0 = -7.1 um, dy0 = 65.6 um, dc = -6.8 um).
  double dc_mm = -0.0068;
  double dx0_mm = -0.0071;
  double dy0_mm = 0.0656;
  // True lens distortion (the certificate has none): dimensionless
  // coefficients of core/camera.h, added as interior corrections.
  double k1 = 0.0, k2 = 0.0, k3 = 0.0, p1 = 0.0, p2 = 0.0;
  // GNSS/camera time offset dt (core/scene.h SystemCalibration), s.
  double time_offset_s = 0.0;
  // Error of the project's lever arm: the true lever arm is the project's
  // plus this (same frame), m.
  Eigen::Vector3d lever_arm_correction_m = Eigen::Vector3d::Zero();
  // Per-strip (per pass) systematics (seed eq. 5), t0 at the pass's middle
  // exposure: a fixed GNSS drift for every strip plus random shifts and
  // drifts N(0, sigma) per axis and strip. All zero: no strip terms.
  Eigen::Vector3d strip_gnss_drift_m_per_s = Eigen::Vector3d::Zero();
  double strip_gnss_shift_sigma_m = 0.0;              // >= 0
  double strip_gnss_drift_sigma_m_per_s = 0.0;        // >= 0
  double strip_attitude_shift_sigma_rad = 0.0;        // >= 0
  double strip_attitude_drift_sigma_rad_per_s = 0.0;  // >= 0

  bool HasStripSystematics() const;
  bool Check() const;
};

// The seed's film camera (Leica RC30, c = 153 mm, 230 x 230 mm) as its
// certificate: no distortion, principal point at the centre; scanned at
// 12.5 um, i.e. 18400 x 18400 px.
Camera DefaultFilmCamera();

struct SimulationOptions {
  // Seed of every random stream.
  uint64_t seed = 1;
  // Project CRS of the written coordinates ("EPSG:32632": UTM 32N with
  // ellipsoidal heights); an EPSG code (not `local`).
  std::string crs = "EPSG:32632";
  // Origin of the mapping frame (lat_deg, lon_deg, h_m); written to
  // project.yaml as `origin`.
  Eigen::Vector3d origin_lat_lon_h = Eigen::Vector3d(59.2, 10.95, 0.0);
  // Angle unit of the written files.
  AngleUnit angle_unit = AngleUnit::GON;
  // Camera certificate (camera_id 1 in the projects).
  Camera camera = DefaultFilmCamera();
  // Nominal mounting R_c^b0 (body_from_camera); the project default.
  Eigen::Matrix3d nominal_body_from_camera = DefaultBodyFromCameraMounting();
  // The measured lever arm written to the project (antenna above the camera:
  // body z points down).
  LeverArm lever_arm = DefaultLeverArm();
  // A measurement is simulated only where the true image point lies inside
  // the format less this margin, mm; >= 0.
  double format_margin_mm = 2.0;
  // Appended to every image name ("" or e.g. ".jpg" when the project's
  // images are rendered into files of these names).
  std::string image_name_suffix;

  // The terrain is the analytic `relief` unless `terrain` (a DEM, e.g. the
  // one the images are rendered on, simulation/renderer.h) is set; then every
  // height (ground points, tie points) is terrain->HeightAt(x, y) and the
  // flying heights refer to terrain->MeanHeight() instead of
  // relief.mean_height_m.
  ReliefOptions relief;
  std::shared_ptr<const Terrain> terrain;
  GroundPointOptions ground_points;
  TiePointOptions tie_points;
  TrajectoryOptions trajectory;
  ObservationNoiseOptions noise;
  TrueCalibrationOptions truth;
  std::vector<FlightSpec> flights;

  static LeverArm DefaultLeverArm();
  // Terrain height at (x, y) of the mapping frame, m (relief or DEM).
  double TerrainHeightAt(double x_m, double y_m) const;
  // Reference height of the flying heights, m (relief mean or DEM mean).
  double MeanTerrainHeight() const;
  bool Check() const;
};

// One simulated exposure.
struct SimulatedExposure {
  // As a reader fills it: name, camera_id 1, time_s, strip_id (unique over
  // all flights, 1, 2, ... in flying order), gnss_imu with the observed
  // position (mapping frame and CRS), R_n^m at the observed position and the
  // observed roll/pitch/yaw. image_id is the index in the block + 1.
  Image image;
  int flight_index = 0;
  ExteriorOrientation true_eo;
  // True GNSS antenna position, mapping frame, m.
  Eigen::Vector3d true_antenna_in_mapping = Eigen::Vector3d::Zero();
  // R_n^m at the true antenna position (used to derive the true IMU angles).
  Eigen::Matrix3d true_mapping_from_nav = Eigen::Matrix3d::Identity();
  // True IMU roll, pitch, yaw (without systematics and noise), rad.
  Eigen::Vector3d true_roll_pitch_yaw_rad = Eigen::Vector3d::Zero();
  // True trajectory velocity, mapping frame, m/s.
  Eigen::Vector3d velocity_m_per_s = Eigen::Vector3d::Zero();
};

enum class SimulatedPointKind { GROUND, TIE };

struct SimulatedPoint {
  std::string name;  // "GCP01".."GCP51", tie points "T000001", ...
  SimulatedPointKind kind = SimulatedPointKind::GROUND;
  // Flight of a tie point (index into options.flights); -1 for ground
  // points.
  int flight_index = -1;
  Eigen::Vector3d true_in_mapping = Eigen::Vector3d::Zero();
  // Surveyed coordinates (ground points; truth + survey noise); equal to the
  // truth for tie points.
  Eigen::Vector3d observed_in_mapping = Eigen::Vector3d::Zero();
};

// One image measurement.
struct SimulatedMeasurement {
  size_t exposure_index = 0;  // into SimulatedBlock::exposures
  size_t point_index = 0;     // into SimulatedBlock::points
  Eigen::Vector2d true_xy_mm = Eigen::Vector2d::Zero();
  Eigen::Vector2d observed_xy_mm = Eigen::Vector2d::Zero();
};

struct SimulatedBlock {
  SimulationOptions options;
  std::shared_ptr<MappingFrame> frame;
  Camera certificate_camera;  // camera_id 1, as written to project.yaml
  Camera true_camera;         // certificate + true interior corrections
  // The truth in core's terms (boresight, GNSS shift, time offset, lever-arm
  // correction, interior corrections of camera 1, strip systematics).
  SystemCalibration true_calibration;
  // True mounting R_c^b.
  Eigen::Matrix3d true_body_from_camera = Eigen::Matrix3d::Identity();
  std::vector<SimulatedExposure> exposures;  // flying order
  std::vector<SimulatedPoint> points;        // ground points first
  std::vector<SimulatedMeasurement> measurements;

  // Number of exposures of a flight.
  int NumExposures(int flight_index) const;
  // Number of ground (resp. tie) points.
  int NumGroundPoints() const;
  int NumTiePoints() const;
};

// Exposures of one strip line (see StripSpec). Exposed for tests.
int NumExposuresOfStrip(const StripSpec& strip,
                        const FlightSpec& flight,
                        const Camera& camera);

// The Gauss-Markov errors of ObservationNoiseOptions, one per exposure (in
// the order of `exposures`): per flight in time order, the first exposure
// of a flight e = N(0, sigma^2) per axis, each next one phi e + N(0,
// sigma^2 (1 - phi^2)) with phi = exp(-dt / tau_s); three Gaussians of `rng`
// (x, y, z) per exposure in that order. All zero, and no draws, unless a
// sigma is > 0. Exposed for tests.
std::vector<Eigen::Vector3d> GaussMarkovErrors(
    const std::vector<SimulatedExposure>& exposures,
    const Eigen::Vector3d& sigma,
    double tau_s,
    SimulationRng* rng);

// Runs the simulation. THROW_CHECK(options.Check()).
SimulatedBlock SimulateBlock(const SimulationOptions& options);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The integrated bundle adjustment (integrated sensor orientation, DESIGN.md
// section 3, seed sections 3 and 5): one Ceres problem of image coordinates
// (tie points and GCPs), GCP coordinates, GNSS positions and IMU attitudes
// that estimates the exterior orientation of every image, the object points
// and the system calibration, with precision and blunder detection.
//
// Split (STYLE.md): BundleAdjustmentOptions says *how* to solve (loss, sigma
// overrides, blunder tests, Ceres options); BundleAdjustmentConfig says *what*
// is free (calibration groups free / fixed / tied to an a-priori value with
// sigma, constant images, which ground points are control);
// BundleAdjustmentSummary reports the outcome, BundleAdjustmentResult holds the
// adjusted block.
//
// Parametrisation (adjustment/cost_functors.h): per image X0 and a unit
// quaternion of R_c^m; the camera mounting R_c^b as a full quaternion (the
// boresight angles are derived from it, so a mounting off by 160 gon
// converges); per camera the 8 intrinsics in CameraParam order with a
// ceres::SubsetManifold holding the fixed ones; GNSS shift, lever arm, time
// offset and per-strip shift/drift as plain blocks.
//
// Procedure of Solve():
//  1. Checks: a block without datum (no GNSS position and fewer than three
//     control points) fails before solving; a GNSS shift free without control
//     points is reported as not determinable.
//  2. Initial values: EO by direct georeferencing with the a-priori
//     calibration (core DirectGeoreference), optionally a coarse search of the
//     boresight yaw (mountings off by any angle about the vertical); object
//     points: GCPs at their coordinates, tie points by multi-ray forward
//     intersection (adjustment/intersection.h).
//  3. A pass with a robust loss on the tie points; tie observations whose
//     standardised residual exceeds a threshold are rejected; then a plain
//     least-squares pass without them.
//  4. Baarda's data snooping: normalised residuals w = v / (sigma sqrt(r))
//     with redundancy numbers r from the reduced normal matrix; the worst
//     GCP / GNSS / IMU / GCP-image observation over the threshold is removed,
//     with every other one whose exceedance the removed ones cannot explain
//     by the bound of their correlation (snoop_several_per_round), and the
//     block re-solved, until none exceeds it. Tie observations are tested
//     alongside (at most one per point per round).
//  5. Precision: the reduced normal matrix (points eliminated by the Schur
//     complement) is inverted (densely for small blocks, on the pattern of
//     its sparse Cholesky factor for large ones, adjustment/
//     reduced_normals.h); sigma of EO, calibration (and optionally
//     points), the correlation matrix of the calibration parameters, rank
//     deficiency and |rho| above the limit, each named.
//
// Units: m, rad, s; image coordinates mm; sigma0 reported dimensionless and in
// um of image space (scaled by the image sigma).

#include "core/camera.h"
#include "core/scene.h"
#include "core/types.h"

#include <Eigen/Core>
#include <ceres/solver.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace aat {

enum class LossType { TRIVIAL, HUBER, CAUCHY };

struct BundleAdjustmentOptions {
  BundleAdjustmentOptions();

  // Robust loss of the tie-point image observations in the first pass and its
  // scale in units of the observation's sigma (the residual at which the
  // loss departs from least squares).
  LossType tie_point_loss = LossType::CAUCHY;
  double tie_point_loss_scale = 2.0;
  // After the robust pass, tie observations with a standardised residual
  // max(|vx|, |vy|)/sigma above this are rejected; > 0.
  double tie_point_rejection_threshold = 4.0;

  // Sigma overrides; unset: the project's stochastic model applies (and a
  // per-observation sigma where the input has one).
  std::optional<double> image_sigma_mm;
  std::optional<double> gcp_sigma_xy_m;
  std::optional<double> gcp_sigma_z_m;
  std::optional<Eigen::Vector3d> gnss_sigma_m;   // mapping X, Y, Z
  std::optional<Eigen::Vector3d> imu_sigma_rad;  // roll, pitch, yaw
  // Use per-observation sigmas of the input (GNSS/IMU rows, GCP rows, image
  // measurements) when present; an override above wins over both.
  bool use_observation_sigmas = true;

  // Variance component estimation for the tie-point image observations.
  // Their a-priori sigma is the project's image sigma, meant for measured
  // image coordinates; automatic tie points are often several times more
  // precise. With this on, after the least-squares pass the tie sigma is
  // re-estimated from the residuals and redundancy numbers,
  // s^2 = v'Pv / sum(r_i) over the tie observations, and the block re-solved
  // with sigma * s until s changes by less than 1 %; GCP, GNSS and IMU keep
  // their stated sigma. The estimate is in the summary (tie_sigma_um).
  bool estimate_tie_point_sigma = false;
  // The same for the GNSS and the IMU group (each its own factor on the
  // sigmas, from groups with a redundancy of 3 or more), before data
  // snooping: for priors whose stated sigma is a guess (consumer metadata,
  // whose receivers' and gimbals' accuracies are not known), so that Baarda's
  // test judges each observation against its group's actual scatter instead
  // of rejecting most of a group whose sigma was too optimistic.
  bool estimate_gnss_imu_sigmas = false;
  int max_variance_component_iterations = 5;  // >= 1

  // Baarda's data snooping for GCP, GNSS, IMU (and GCP image) observations.
  bool data_snooping = true;
  // Critical value of the normalised residual (3.29: alpha = 0.1 %, two
  // sided, per component); > 0.
  double snooping_threshold = 3.29;
  // Also test tie observations (one per point and round), against their own
  // critical value: with thousands of tie observations 3.29 would reject
  // about 0.1 % of the clean ones in every round; > 0.
  bool snoop_tie_points = true;
  double tie_point_snooping_threshold = 4.0;
  // Several GCP / GNSS / IMU / GCP-image observations per round where they
  // are independent: candidates are taken in the order of |w|, and one is
  // rejected alongside the stronger ones already taken when its |w| stays
  // above the critical value after subtracting the most those could have
  // shifted it (sum of |rho| |w|, rho their correlation: exact from the
  // normal analysis, else its bound from the redundancy numbers alone,
  // NormalizedResidualCorrelationBound in blunder_detection.h) and it shares
  // no image and no point with them (two observations of one GCP or one
  // image removed together can leave it undetermined). False: the classical
  // one observation per round.
  bool snoop_several_per_round = true;
  // Rounds of removal and re-solving; >= 0.
  int max_snooping_iterations = 30;
  // Observations with a redundancy number below this are uncontrolled and
  // not tested; in (0, 1).
  double min_redundancy_number = 0.01;

  // Degeneracy: calibration parameter pairs with |rho| above this are
  // reported; in (0, 1].
  double max_correlation = 0.95;
  // Relative eigenvalue (of the unit-diagonal reduced normal matrix) below
  // which a direction counts as rank deficient; in (0, 1).
  double rank_tolerance = 1e-10;
  // A detected degeneracy (no datum, rank deficiency, |rho| too high) makes
  // the adjustment fail (summary.success = false) instead of warning.
  bool strict = false;

  // Precision. Covariance from the inverted reduced normal matrix, scaled by
  // sigma0^2 (a posteriori) when `scale_covariance_by_sigma0`.
  bool compute_covariance = true;
  bool scale_covariance_by_sigma0 = true;
  // Also the 3x3 covariance of every object point.
  bool compute_point_covariance = false;
  // Check points (role CHECK; never observations of the adjustment): after
  // the adjustment, each is intersected from its image measurements with
  // every adjusted parameter held, and its covariance predicted from the
  // measurement noise and the covariance of the EO and interior parameters
  // of its rays (BundleAdjustmentResult::check_points). Needs the covariance.
  bool predict_check_points = true;
  // Reduced normal matrices (points eliminated) of up to this many EO +
  // calibration tangent parameters are inverted densely; larger ones by a
  // sparse Cholesky factorisation and the inverse on its pattern (every
  // entry the precision and the redundancy numbers need; memory grows with
  // the images' neighbourhoods, not with the square of the block).
  int max_dense_inverse_parameters = 1500;
  // A singular or ill-conditioned matrix is analysed densely (naming the
  // rank-deficient directions) up to this size; above it the deficiency is
  // reported without names and no covariance is computed.
  int max_covariance_parameters = 12000;

  // Initialisation: try boresight yaw angles on a coarse grid (any multiple
  // of `boresight_search_step_rad`) and keep the one whose tie points
  // intersect best, when the boresight is not fixed.
  bool boresight_yaw_search = true;
  double boresight_search_step_rad = 0.2617993877991494;  // 15 deg
  // Rays of an initial tie point must span at least this angle, rad.
  double min_intersection_angle_rad = 0.002;

  // Threads of the solver (0: hardware concurrency).
  int num_threads = 0;
  // The Ceres solver options; the constructor sets SPARSE_SCHUR (points
  // eliminated first), Levenberg-Marquardt and tight tolerances.
  // ITERATIVE_SCHUR with SCHUR_JACOBI also works for large blocks.
  // num_threads and linear_solver_ordering are set by the adjuster.
  ceres::Solver::Options solver_options;
  // Relative cost change at which the preliminary passes stop (the initial
  // least-squares pass, a start for the robust one, and the robust pass, a
  // search for blunders whose residuals only classify observations); the
  // final passes use solver_options.function_tolerance. In (0, 1).
  double preliminary_function_tolerance = 1e-3;

  bool Check() const;
};

// How a parameter group enters the adjustment.
enum class ParameterMode {
  FIXED,  // held at its a-priori value
  FREE,   // estimated without prior
  PRIOR,  // estimated, tied to its a-priori value with sigma
  // Decided by Solve() from the project (the "auto" set): FREE where the
  // block determines the group, else FIXED. See
  // BundleAdjustmentConfig::ResolveAuto.
  AUTO,
};

struct ParameterGroupConfig {
  ParameterMode mode = ParameterMode::FIXED;
  // Sigma of the a-priori value for PRIOR, in the group's unit; one value for
  // all components or one per component. Empty: the project's sigma (camera
  // certificate, lever arm sigma); a component without any sigma is free.
  std::vector<double> sigma;

  bool IsEstimated() const { return mode != ParameterMode::FIXED; }
};

struct BundleAdjustmentConfig {
  // System calibration groups (SystemCalibration fields).
  ParameterGroupConfig boresight;    // droll, dpitch, dyaw, rad
  ParameterGroupConfig gnss_shift;   // block-wide X, Y, Z, m
  ParameterGroupConfig lever_arm;    // refinement, lever arm frame, m
  ParameterGroupConfig time_offset;  // dt, s
  // Interior orientation of every camera (corrections of the certificate):
  ParameterGroupConfig camera_constant;    // dc, mm
  ParameterGroupConfig principal_point;    // dx0, dy0, mm
  ParameterGroupConfig radial_distortion;  // k1, k2, k3
  // With radial_distortion estimated, k1 .. k_n are (n in 1..3); the higher
  // terms stay at their a-priori values.
  int num_radial_terms = 3;
  ParameterGroupConfig decentring_distortion;  // p1, p2
  // Per-strip shift and drift (seed eq. 5).
  ParameterGroupConfig strip_gnss_shift;      // m
  ParameterGroupConfig strip_gnss_drift;      // m/s
  ParameterGroupConfig strip_attitude_shift;  // rad
  ParameterGroupConfig strip_attitude_drift;  // rad/s
  // Rolling shutter (cameras with Camera::rolling_shutter_readout_s > 0):
  // each image's angular rate w during the readout, camera frame, rad/s
  // (cost_functors.h RollingShutterReprojectionCostFunctor). Not a
  // calibration group: the rates belong to the images' orientation, so
  // every set estimates them, tied to 0. Without a sigma here, the sigma of
  // the rotation during the whole readout is 0.1 rad (5.7 deg: a fixed
  // wing rolling at 35 deg/s in gusts over a 160 ms readout), i.e. 0.1 /
  // readout rad/s. FIXED holds them at 0, leaving only the motion v tau of
  // the projection centre.
  ParameterGroupConfig rolling_shutter{ParameterMode::PRIOR, {}};

  // Observation groups.
  bool use_gnss = true;
  bool use_imu = true;
  // Images held constant (their EO is not estimated).
  std::set<ImageId> constant_images;
  // Names of the ground points that act as control (GCP coordinates enter);
  // unset: every point of role CONTROL. A point named here must exist and be
  // a control point (THROW_CHECK in Solve).
  std::optional<std::set<std::string>> control_points;
  // Ground points that are not control in this run (ICPs, deselected GCPs)
  // enter only as tie points through their image measurements, and only when
  // this is true. By default they do not enter at all.
  bool non_control_points_as_tie_points = false;

  // A joint a-priori covariance of calibration parameters, for a calibration
  // "held" with its precision (e.g. from calibration flights, read back from
  // calibration.yaml with its correlations): the parameters it names whose
  // group is PRIOR get one prior r = L^-1 (f(p) - f0), Sigma = L L^T,
  // instead of their groups' independent sigmas, so that strongly
  // correlated pairs (dc and the GNSS Z shift of a single flying height,
  // rho ~ -1) enter as the joint uncertainty they are. Names as in
  // CalibrationParameterEstimate (boresight_*, gnss_shift_*, lever_arm_*,
  // time_offset, dc, dx0, dy0, k1 ... p2 with the camera suffix); strip
  // parameters are not supported here (THROW_CHECK); units rad, m, s, mm.
  // Parameters named here whose group is not PRIOR are ignored.
  struct CalibrationPrior {
    std::vector<std::string> names;
    Eigen::MatrixXd covariance;  // names.size() square, symmetric
  };
  std::optional<CalibrationPrior> calibration_prior;

  // The named calibration sets of DESIGN.md section 3: "0" (nothing free),
  // "6" (boresight + GNSS shift), "9" ("6" + dc, dx0, dy0), and "auto"
  // (boresight, GNSS shift, dc, dx0, dy0 and radial distortion AUTO, the
  // rest fixed; see ResolveAuto). std::nullopt for any other name.
  static std::optional<BundleAdjustmentConfig> FromCalibrationSet(
      const std::string& name);

  // This config with every AUTO group decided for `project` (Solve() calls
  // it; `notes`, if given, receives one line per decision). "Control
  // points" are the selected ones (control_points), else every CONTROL
  // point.
  //  - boresight: free when the images have attitudes and use_imu;
  //  - gnss_shift: free only with control points; without them the GNSS
  //    positions are the datum and a shift is not separable from the block
  //    position;
  //  - camera_constant: free only with control points. A nadir block has
  //    no other height information on the ground: scaling c scales the
  //    depth of the whole bundle (ground and relief alike) about the
  //    projection centres, which the GNSS positions leave free. Estimated
  //    anyway on ../shared/data/brighton_beach, c came out 40 % long with
  //    the ground 10 m too deep and the outer strips tilted against the
  //    gimbal by 1.4 deg;
  //  - principal_point: free with control points or for a nominal camera
  //    (Camera::nominal: made from EXIF, no certificate; the wide angle of
  //    a drone lens separates it from the boresight), else held;
  //  - radial_distortion: k1, k2 free for a nominal camera
  //    (num_radial_terms = 2: k3 was not separable from k2, rho -0.98, on
  //    brighton_beach), else held at the certificate.
  // The "auto" set thus equals "9" for a certified camera with control
  // points, and is boresight + dx0, dy0 + k1, k2 for a drone folder without
  // control points.
  BundleAdjustmentConfig ResolveAuto(
      const Project& project, std::vector<std::string>* notes = nullptr) const;
};

// One estimated (or fixed) calibration parameter, in the order of
// BundleAdjustmentSummary::calibration_correlation.
struct CalibrationParameterEstimate {
  // "boresight_roll", "boresight_pitch", "boresight_yaw", "gnss_shift_x" ...,
  // "lever_arm_x" ..., "time_offset", "dc", "dx0", "dy0", "k1" ... "p2"
  // (with "[camera_id]" appended when the project has several cameras),
  // "strip<S>.gnss_shift_x" ... "strip<S>.attitude_drift_yaw".
  std::string name;
  std::string unit;       // "rad", "m", "s", "mm", "m/s", "rad/s", ""
  double value = 0.0;     // estimate (interior: correction of certificate)
  double a_priori = 0.0;  // value before the adjustment
  double sigma = 0.0;     // 0 when not computed
};

enum class ObservationGroup {
  TIE_IMAGE,      // image coordinates of tie points
  CONTROL_IMAGE,  // image coordinates of control points
  GCP,            // control point coordinates
  GNSS,           // GNSS antenna positions
  IMU,            // roll, pitch, yaw
  PRIOR,          // a-priori values of calibration parameters
};
const char* ObservationGroupName(ObservationGroup group);

// RejectedObservation::point of tie point `id`: "tie <id>".
std::string TiePointLabel(PointId id);

// An observation removed as a blunder.
struct RejectedObservation {
  ObservationGroup group = ObservationGroup::TIE_IMAGE;
  std::string image;  // image name ("" for GCP coordinates)
  std::string point;  // point name or tie point id ("" for GNSS/IMU)
  int component = 0;  // worst component: 0..1 (x', y') or 0..2
  // Normalised residual (Baarda's w, or the standardised residual v/sigma for
  // the robust pass, where no redundancy number is available).
  double normalized_residual = 0.0;
  double redundancy_number = 0.0;  // 0 when not computed
  std::string stage;               // "robust pass" or "data snooping round N"
};

// Residuals of one observation group after the final pass.
struct ResidualGroupStatistics {
  ObservationGroup group = ObservationGroup::TIE_IMAGE;
  int num_observations = 0;  // active observations (points, epochs)
  int num_rejected = 0;
  // RMS of each component in `unit` (image: x', y' in um; GCP, GNSS: X, Y, Z
  // in m; IMU: roll, pitch, yaw in mgon).
  Eigen::VectorXd rms;
  std::string unit;
  double rms_normalized = 0.0;  // RMS of the whitened residual components
  // A-posteriori sigma0 of the group, sqrt(v'Pv / sum of its redundancy
  // numbers) (1 when its stated sigma fit), and that sum; 0 when the
  // redundancy numbers were not computed.
  double sigma0 = 0.0;
  double redundancy = 0.0;
};

// Residuals of one image's GNSS and IMU observations after the final pass,
// predicted minus observed as in the cost functors (adjustment/
// cost_functors.h). Unset where the image has no such observation or it was
// rejected as a blunder.
struct ImageGnssImuResiduals {
  ImageId image_id = kInvalidImageId;
  std::string image;  // image name
  StripId strip_id = kInvalidStripId;
  // GNSS antenna position: mapping-frame X, Y, Z, m.
  std::optional<Eigen::Vector3d> gnss_m;
  // IMU attitude: roll, pitch, yaw, rad (wrapped to (-pi, pi]).
  std::optional<Eigen::Vector3d> imu_rad;
  // Baarda's normalised residuals w = v / (sigma sqrt(r)) per component,
  // when the redundancy numbers were computed.
  std::optional<Eigen::Vector3d> gnss_normalized;
  std::optional<Eigen::Vector3d> imu_normalized;
};

struct BundleAdjustmentSummary {
  bool success = false;
  std::string message;                // reason of a failure
  std::vector<std::string> warnings;  // including the degeneracies
  // Degeneracies found: rank deficiency and correlated pairs, e.g.
  // "dc vs gnss_shift_z: rho = 0.99".
  std::vector<std::string> degeneracies;

  int num_images = 0;
  int num_tie_points = 0;
  int num_control_points = 0;
  int num_dropped_points = 0;  // tie points without two usable rays
  int num_residuals = 0;       // scalar observations
  int num_parameters = 0;      // estimated (tangent) parameters
  int redundancy = 0;
  // Sum of the redundancy numbers of all observations in the final
  // analysis (equals `redundancy`, the trace of the residuals' projector:
  // a check of the precision analysis); 0 when not computed.
  double sum_of_redundancy_numbers = 0.0;
  double sigma0 = 0.0;  // dimensionless, a posteriori
  // sigma0 in image space, um: the a-posteriori sigma of a tie image
  // coordinate (the tie group's sigma0 times tie_sigma_um; sigma0 times the
  // image sigma when the ties have no redundancy numbers).
  double sigma0_um = 0.0;
  // RMS of the tie-point image residuals in pixels of each image's camera
  // (x and y pooled), after the final pass; 0 without tie points.
  double tie_rms_px = 0.0;
  double image_sigma_um = 0.0;  // the image sigma used
  // Sigma of the tie-point image observations in the final pass, um: the
  // image sigma, or its variance-component estimate.
  double tie_sigma_um = 0.0;
  int num_variance_component_iterations = 0;
  // Factors on the stated GNSS and IMU sigmas (estimate_gnss_imu_sigmas).
  double gnss_sigma_factor = 1.0;
  double imu_sigma_factor = 1.0;
  double initial_cost = 0.0;  // Ceres cost of the final pass
  double final_cost = 0.0;
  int num_iterations = 0;  // all passes
  int num_passes = 0;
  double solve_time_s = 0.0;
  double covariance_time_s = 0.0;
  double total_time_s = 0.0;
  // Boresight yaw found by the initial search (rad), when it changed it.
  std::optional<double> initial_boresight_yaw_rad;

  std::vector<ResidualGroupStatistics> groups;
  // Per image (by image id), for every image with a GNSS or IMU observation.
  std::vector<ImageGnssImuResiduals> image_residuals;
  // How the AUTO calibration groups were decided (empty without AUTO).
  std::vector<std::string> notes;
  // Rolling-shutter cameras: each image's estimated angular rate during the
  // readout (camera frame, rad/s; AdjustedImage::shutter_rate_rad_s), by
  // image name.
  std::map<std::string, Eigen::Vector3d> shutter_rates_rad_s;
  std::vector<CalibrationParameterEstimate> calibration;
  // Correlation of the estimated calibration parameters, in the order of the
  // entries of `calibration` with sigma > 0 (names in
  // calibration_correlation_names).
  std::vector<std::string> calibration_correlation_names;
  Eigen::MatrixXd calibration_correlation;
  bool covariance_computed = false;

  std::vector<RejectedObservation> rejected;
  // The rejected image observations (of tie points; with `with_control` of
  // control points too) as (image name, RejectedObservation::point).
  std::set<std::pair<std::string, std::string>> RejectedImageObservations(
      bool with_control = false) const;

  // A multi-line human-readable account.
  std::string BriefReport() const;
};

struct AdjustedImage {
  ImageId image_id = kInvalidImageId;
  ExteriorOrientation eo;
  // sigma of X0, Y0, Z0 (m) and omega, phi, kappa (rad), when computed.
  std::optional<Eigen::Matrix<double, 6, 1>> sigma;
  // Active image observations of tie and control points in the final pass
  // (fewer than kMinImagePointsForOrientation: the image is not tied into
  // the block, its orientation rests on GNSS/IMU alone).
  int num_image_points = 0;
  // Rolling-shutter cameras: the estimated angular rate during the readout
  // (camera frame, rad/s; cost_functors.h).
  std::optional<Eigen::Vector3d> shutter_rate_rad_s;
};

// Image points an image needs to count as oriented by the triangulation (a
// space resection needs three; six leave it redundancy).
constexpr int kMinImagePointsForOrientation = 6;

enum class AdjustedPointKind { TIE, CONTROL, CHECK_AS_TIE };

struct AdjustedPoint {
  AdjustedPointKind kind = AdjustedPointKind::TIE;
  PointId point_id = kInvalidPointId;  // tie point id or ground point id
  std::string name;                    // ground point name, "" for ties
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> covariance;  // m^2
  int num_rays = 0;                           // active image observations
};

// A check point forward-intersected after the adjustment from its image
// measurements, with the adjusted EO and cameras held: X = argmin of its
// whitened image residuals. Its predicted covariance is
//   Sigma_X = (A^T A)^-1 + G Q G^T,  G = (A^T A)^-1 A^T B,
// with A, B the whitened Jacobians of its rays with respect to X and to the
// EO and interior parameters of the rays' images, and Q their covariance
// from the adjustment (scaled like every covariance, see
// scale_covariance_by_sigma0): the accuracy to expect at the point when the
// adjustment's stochastic model is right. The point itself never enters
// the adjustment.
struct CheckPointPrediction {
  PointId point_id = kInvalidPointId;  // ground point id
  std::string name;
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> covariance;  // m^2, when computed
  int num_rays = 0;
};

// The adjusted block.
struct BundleAdjustmentResult {
  SystemCalibration calibration;       // a-priori calibration, updated
  std::map<CameraId, Camera> cameras;  // cameras with adjusted intrinsics
  std::vector<AdjustedImage> images;   // images that entered, by image id
  std::vector<AdjustedPoint> points;
  // Check points measured in at least two images of the block
  // (BundleAdjustmentOptions::predict_check_points), by ground point order.
  std::vector<CheckPointPrediction> check_points;
};

class BundleAdjuster {
 public:
  // THROW_CHECK(options.Check()).
  BundleAdjuster(const BundleAdjustmentOptions& options,
                 const BundleAdjustmentConfig& config);

  // Adjusts `project` with the tie-point measurements `tie_measurements`
  // (image coordinates in mm; point ids are tie-point ids, a namespace of
  // their own, unrelated to ground point ids). `initial_orientations`
  // overrides direct georeferencing for the images it names (required for
  // images without GNSS position or attitude). The a-priori calibration is
  // project.calibration. Expected failures (no datum, no convergence,
  // degeneracy with strict) come back in the summary; `result` is filled
  // whenever a solution was computed.
  BundleAdjustmentSummary Solve(
      const Project& project,
      const std::vector<ImageMeasurement>& tie_measurements,
      BundleAdjustmentResult* result,
      const std::map<ImageId, ExteriorOrientation>& initial_orientations = {})
      const;

 private:
  BundleAdjustmentOptions options_;
  BundleAdjustmentConfig config_;
};

}  // namespace aat

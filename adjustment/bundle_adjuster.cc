// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/bundle_adjuster.h"

#include "adjustment/cost_functors.h"
#include "adjustment/intersection.h"
#include "adjustment/reduced_normals.h"
#include "adjustment/reprojection_cost_function.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/timer.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <unordered_set>

namespace aat {

void EigenQuaternionFromRotation(const Eigen::Matrix3d& rotation,
                                 double* q_xyzw) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  q_xyzw[0] = q.x();
  q_xyzw[1] = q.y();
  q_xyzw[2] = q.z();
  q_xyzw[3] = q.w();
}

Eigen::Matrix3d RotationFromEigenQuaternion(const double* q_xyzw) {
  return RotationFromEigenQuaternion<double>(q_xyzw);
}

const char* ObservationGroupName(ObservationGroup group) {
  switch (group) {
    case ObservationGroup::TIE_IMAGE:
      return "image_tie";
    case ObservationGroup::CONTROL_IMAGE:
      return "image_control";
    case ObservationGroup::GCP:
      return "gcp";
    case ObservationGroup::GNSS:
      return "gnss";
    case ObservationGroup::IMU:
      return "imu";
    case ObservationGroup::PRIOR:
      return "prior";
  }
  return "?";
}

BundleAdjustmentOptions::BundleAdjustmentOptions() {
  solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.max_num_iterations = 100;
  solver_options.function_tolerance = 1e-10;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
}

bool BundleAdjustmentOptions::Check() const {
  CHECK_OPTION_GT(tie_point_loss_scale, 0.0);
  CHECK_OPTION_GT(tie_point_rejection_threshold, 0.0);
  if (image_sigma_mm) CHECK_OPTION_GT(*image_sigma_mm, 0.0);
  if (gcp_sigma_xy_m) CHECK_OPTION_GT(*gcp_sigma_xy_m, 0.0);
  if (gcp_sigma_z_m) CHECK_OPTION_GT(*gcp_sigma_z_m, 0.0);
  if (gnss_sigma_m) CHECK_OPTION(gnss_sigma_m->minCoeff() > 0.0);
  if (imu_sigma_rad) CHECK_OPTION(imu_sigma_rad->minCoeff() > 0.0);
  CHECK_OPTION_GT(snooping_threshold, 0.0);
  CHECK_OPTION_GT(tie_point_snooping_threshold, 0.0);
  CHECK_OPTION_GE(max_snooping_iterations, 0);
  CHECK_OPTION_GT(min_redundancy_number, 0.0);
  CHECK_OPTION_LT(min_redundancy_number, 1.0);
  CHECK_OPTION_GT(max_correlation, 0.0);
  CHECK_OPTION_LE(max_correlation, 1.0);
  CHECK_OPTION_GT(rank_tolerance, 0.0);
  CHECK_OPTION_LT(rank_tolerance, 1.0);
  CHECK_OPTION_GT(max_covariance_parameters, 0);
  CHECK_OPTION_GE(max_dense_inverse_parameters, 0);
  CHECK_OPTION_GE(max_variance_component_iterations, 1);
  CHECK_OPTION_GT(boresight_search_step_rad, 0.0);
  CHECK_OPTION_GT(preliminary_function_tolerance, 0.0);
  CHECK_OPTION_LT(preliminary_function_tolerance, 1.0);
  CHECK_OPTION_GE(min_intersection_angle_rad, 0.0);
  CHECK_OPTION_GE(num_threads, 0);
  CHECK_OPTION(solver_options.linear_solver_type == ceres::SPARSE_SCHUR ||
               solver_options.linear_solver_type == ceres::ITERATIVE_SCHUR ||
               solver_options.linear_solver_type == ceres::DENSE_SCHUR ||
               solver_options.linear_solver_type ==
                   ceres::SPARSE_NORMAL_CHOLESKY);
  std::string error;
  CHECK_OPTION(solver_options.IsValid(&error));
  return true;
}

std::optional<BundleAdjustmentConfig>
BundleAdjustmentConfig::FromCalibrationSet(const std::string& name) {
  BundleAdjustmentConfig config;
  if (name == "0") return config;
  if (name == "auto") {
    for (ParameterGroupConfig* group : {&config.boresight,
                                        &config.gnss_shift,
                                        &config.camera_constant,
                                        &config.principal_point,
                                        &config.radial_distortion}) {
      group->mode = ParameterMode::AUTO;
    }
    return config;
  }
  if (name != "6" && name != "9") return std::nullopt;
  config.boresight.mode = ParameterMode::FREE;
  config.gnss_shift.mode = ParameterMode::FREE;
  if (name == "9") {
    config.camera_constant.mode = ParameterMode::FREE;
    config.principal_point.mode = ParameterMode::FREE;
  }
  return config;
}

BundleAdjustmentConfig BundleAdjustmentConfig::ResolveAuto(
    const Project& project, std::vector<std::string>* notes) const {
  BundleAdjustmentConfig config = *this;
  auto decide = [notes](ParameterGroupConfig* group,
                        const char* name,
                        bool free,
                        const std::string& reason) {
    if (group->mode != ParameterMode::AUTO) return;
    group->mode = free ? ParameterMode::FREE : ParameterMode::FIXED;
    if (notes != nullptr) {
      notes->push_back(std::string("auto calibration: ") + name +
                       (free ? " free" : " fixed") + " (" + reason + ")");
    }
  };
  bool has_attitude = false;
  for (const Image& image : project.images)
    has_attitude |= image.gnss_imu.has_attitude;
  int num_control = 0;
  for (const GroundPoint& point : project.ground_points) {
    const bool selected = config.control_points
                              ? config.control_points->count(point.name) > 0
                              : point.role == GroundPointRole::CONTROL;
    if (selected) ++num_control;
  }
  bool nominal = false;
  for (const auto& [id, camera] : project.cameras) nominal |= camera.nominal;
  const bool control = num_control > 0;
  const std::string control_reason =
      control ? std::to_string(num_control) + " control points"
              : "no control points";
  decide(&config.boresight,
         "boresight",
         has_attitude && config.use_imu,
         has_attitude && config.use_imu ? "the images have attitudes"
                                        : "no attitude observations");
  decide(&config.gnss_shift,
         "gnss_shift",
         control,
         control ? control_reason
                 : control_reason + ": the GNSS positions are the datum");
  decide(&config.camera_constant,
         "camera_constant",
         control,
         control
             ? control_reason
             : control_reason + ": c is not separable from the flying height");
  decide(&config.principal_point,
         "principal_point",
         control || nominal,
         control   ? control_reason
         : nominal ? "nominal camera from EXIF"
                   : control_reason + ": not separable from the boresight");
  if (config.radial_distortion.mode == ParameterMode::AUTO && nominal)
    config.num_radial_terms = 2;
  decide(&config.radial_distortion,
         "radial_distortion (k1, k2)",
         nominal,
         nominal ? "nominal camera from EXIF, self-calibrated"
                 : "calibrated camera: held at the certificate");
  // Any other group left AUTO (set by a caller) is held.
  for (ParameterGroupConfig* group : {&config.decentring_distortion,
                                      &config.lever_arm,
                                      &config.time_offset,
                                      &config.strip_gnss_shift,
                                      &config.strip_gnss_drift,
                                      &config.strip_attitude_shift,
                                      &config.strip_attitude_drift,
                                      &config.rolling_shutter}) {
    if (group->mode == ParameterMode::AUTO) group->mode = ParameterMode::FIXED;
  }
  return config;
}

namespace {

std::string FormatDouble(double value, int precision = 3) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << value;
  return s.str();
}

// Jacobian of angles(R(q [+] delta)) with respect to the tangent delta of the
// rotation block's manifold at delta = 0, by central differences through the
// manifold's own Plus (angles: any smooth function of the rotation, here OPK
// or the boresight angles). Going through Plus keeps the tangent covariance
// and the angles consistent whatever the manifold's convention: Ceres'
// EigenQuaternionManifold rotates by 2|delta|, not |delta|, so a Jacobian
// that took delta for a rotation vector halved every angle sigma.
template <typename AnglesFn>
Eigen::Matrix3d AngleJacobian(const ceres::Manifold& manifold,
                              const double* q_xyzw,
                              const AnglesFn& angles) {
  THROW_CHECK_EQ(manifold.AmbientSize(), 4);
  THROW_CHECK_EQ(manifold.TangentSize(), 3);
  constexpr double kStep = 1e-6;
  auto rotation_at = [&](const Eigen::Vector3d& delta) {
    double q[4];
    THROW_CHECK(manifold.Plus(q_xyzw, delta.data(), q));
    return RotationFromEigenQuaternion(q);
  };
  Eigen::Matrix3d jacobian;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d delta = Eigen::Vector3d::Unit(k) * kStep;
    Eigen::Vector3d diff =
        angles(rotation_at(delta)) - angles(rotation_at(-delta));
    for (int i = 0; i < 3; ++i) diff[i] = WrapAngle(diff[i]);
    jacobian.col(k) = diff / (2.0 * kStep);
  }
  return jacobian;
}

// The manifold of a rotation block in `problem`; the one the problem would
// get (EigenQuaternionManifold) when the block is not in it.
const ceres::Manifold& RotationManifoldOf(const ceres::Problem* problem,
                                          const double* block) {
  static const ceres::EigenQuaternionManifold kDefault;
  double* b = const_cast<double*>(block);
  if (problem != nullptr && problem->HasParameterBlock(b) &&
      problem->GetManifold(b) != nullptr) {
    return *problem->GetManifold(b);
  }
  return kDefault;
}

const char* const kXyz[3] = {"x", "y", "z"};
const char* const kRpy[3] = {"roll", "pitch", "yaw"};

// Names the parameters of a null-space direction: calibration parameters by
// name (largest first), orientation parameters of images counted by kind
// ("24 images' X0").
std::string DescribeNullVector(const Eigen::VectorXd& v,
                               const std::vector<std::string>& names) {
  const double max_abs = v.cwiseAbs().maxCoeff();
  std::vector<int> calibration;
  std::map<std::string, int> eo_kinds;
  for (int k = 0; k < v.size(); ++k) {
    if (std::abs(v[k]) < 0.1 * max_abs) continue;
    const std::string& name = names[k];
    const size_t dot = name.rfind('.');
    const bool is_eo = dot != std::string::npos && name.rfind("strip", 0) != 0;
    if (is_eo) {
      ++eo_kinds[name.substr(dot + 1)];
    } else {
      calibration.push_back(k);
    }
  }
  std::sort(calibration.begin(), calibration.end(), [&v](int a, int b) {
    return std::abs(v[a]) > std::abs(v[b]);
  });
  std::vector<std::string> parts;
  for (size_t k = 0; k < calibration.size() && k < 6; ++k) {
    parts.push_back(names[calibration[k]]);
  }
  if (calibration.size() > 6) {
    parts.push_back(std::to_string(calibration.size() - 6) + " more");
  }
  for (const auto& [kind, count] : eo_kinds) {
    parts.push_back(std::to_string(count) + " images' " + kind);
  }
  std::ostringstream msg;
  msg << "rank deficient: ";
  for (size_t k = 0; k < parts.size(); ++k)
    msg << (k > 0 ? " vs " : "") << parts[k];
  msg << " not separable";
  return msg.str();
}

struct CameraBlock {
  CameraId id = kInvalidCameraId;
  Camera certificate;
  Eigen::Matrix<double, kNumCameraParams, 1> a_priori;  // cert + correction
  double params[kNumCameraParams] = {};
  std::vector<int> constant_indices;
  std::string suffix;  // "" or "[id]"
};

struct StripBlock {
  StripId id = kInvalidStripId;
  double t0_s = 0.0;
  StripSystematics a_priori;
  double gnss_shift[3] = {};
  double gnss_drift[3] = {};
  double attitude_shift[3] = {};
  double attitude_drift[3] = {};
};

struct ImageBlock {
  const Image* image = nullptr;
  int camera = -1;
  int strip = -1;
  double center[3] = {};
  double rotation[4] = {};
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  // Rolling shutter (the camera's rolling_shutter_readout_s > 0): the
  // image's angular rate during the readout (camera frame, rad/s).
  double rate[3] = {};
  bool constant = false;
  // The caller's initial orientation, which overrides direct georeferencing.
  std::optional<ExteriorOrientation> initial;
};

// The orientation of `image` when the row of image point xy_mm was exposed
// (cost_functors.h RollingShutterReprojectionCostFunctor); its mid-exposure
// orientation for a global shutter.
ExteriorOrientation OrientationAtRow(const ImageBlock& image,
                                     const Camera& camera,
                                     const Eigen::Vector2d& xy_mm) {
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Map<const Eigen::Vector3d>(image.center);
  eo.mapping_from_camera = RotationFromEigenQuaternion(image.rotation);
  if (camera.rolling_shutter_readout_s > 0.0) {
    const double tau = RollingShutterReprojectionCostFunctor::RowTime(
        xy_mm, camera.HeightMm(), camera.rolling_shutter_readout_s);
    const Eigen::Vector3d angle_axis =
        Eigen::Map<const Eigen::Vector3d>(image.rate) * tau;
    eo.center_in_mapping += image.velocity * tau;
    if (angle_axis.norm() > 0.0) {
      eo.mapping_from_camera =
          eo.mapping_from_camera *
          Eigen::AngleAxisd(angle_axis.norm(), angle_axis.normalized())
              .toRotationMatrix();
    }
  }
  return eo;
}

struct PointBlock {
  AdjustedPointKind kind = AdjustedPointKind::TIE;
  PointId id = kInvalidPointId;
  std::string name;
  const GroundPoint* ground = nullptr;
  double xyz[3] = {};
  bool active = true;
  int num_rays = 0;  // active image observations
};

// A check point: never an observation; intersected after the adjustment
// with the parameters held and its covariance predicted
// (CheckPointPrediction).
struct CheckRay {
  int image = -1;
  Eigen::Vector2d xy_mm = Eigen::Vector2d::Zero();
  double sigma_mm = 0.0;
};
struct CheckPointBlock {
  const GroundPoint* ground = nullptr;
  std::vector<CheckRay> rays;
  bool intersected = false;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  bool covariance_valid = false;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // unscaled
};

struct Observation {
  ObservationGroup group = ObservationGroup::TIE_IMAGE;
  int image = -1;
  int point = -1;
  int size = 0;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Ones();
  bool active = true;
  // PRIOR observations.
  double* prior_block = nullptr;
  Eigen::VectorXd prior_value;
  Eigen::VectorXd prior_weight;
  bool prior_is_boresight = false;
  // A joint prior with a full covariance (prior_block unused).
  std::shared_ptr<const CorrelatedPriorFunctor> joint_prior;
  std::vector<double*> prior_blocks;
  std::vector<int> prior_block_sizes;
  std::string label;
  // State of the last pass.
  ceres::ResidualBlockId residual_block = nullptr;
  Eigen::Vector3d whitened = Eigen::Vector3d::Zero();
  Eigen::Vector3d redundancy = Eigen::Vector3d::Zero();
  Eigen::Vector3d normalized = Eigen::Vector3d::Zero();
  bool has_redundancy = false;
};

// Weight vector 1/sigma from a group's sigma list (one or n values) or from
// `fallback` (per component, 0 = none): a component without sigma gets 0.
Eigen::VectorXd PriorWeights(const ParameterGroupConfig& group,
                             const Eigen::VectorXd& fallback) {
  const int n = static_cast<int>(fallback.size());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    double sigma = fallback[i];
    if (group.sigma.size() == 1) sigma = group.sigma[0];
    if (static_cast<int>(group.sigma.size()) == n) sigma = group.sigma[i];
    if (sigma > 0.0) weight[i] = 1.0 / sigma;
  }
  return weight;
}

// Columns of the reduced normal matrix analysis.
struct ColumnBlock {
  double* block = nullptr;
  int offset = 0;  // first column among the non-point columns
  int size = 0;    // tangent size
};

struct NormalAnalysis {
  bool ok = false;
  int num_point_columns = 0;
  int num_other_columns = 0;
  std::vector<ColumnBlock> columns;
  std::unordered_map<const double*, int> column_of_block;  // -> columns index
  std::vector<std::string> column_names;
  InverseSubset q;  // inverse of the reduced normal matrix (unscaled)
  std::vector<std::string> rank_messages;
  std::vector<std::string> unobserved;
};

class Adjustment {
 public:
  Adjustment(const BundleAdjustmentOptions& options,
             const BundleAdjustmentConfig& config,
             const Project& project)
      : options_(options), config_(config), project_(project) {}

  BundleAdjustmentSummary Run(
      const std::vector<ImageMeasurement>& tie_measurements,
      const std::map<ImageId, ExteriorOrientation>& initial_orientations,
      BundleAdjustmentResult* result);

 private:
  bool Setup(
      const std::vector<ImageMeasurement>& tie_measurements,
      const std::map<ImageId, ExteriorOrientation>& initial_orientations);
  void AddPriors();
  // The joint prior of config_.calibration_prior; `covered` receives the
  // (block, component) pairs it constrains.
  void AddJointCalibrationPrior(
      std::set<std::pair<const double*, int>>* covered);
  bool HasDatum() const;
  void SearchBoresightYaw();
  // `sample_observations[i]`: the image observations of sample point i.
  double ScoreMounting(
      const Eigen::Matrix3d& body_from_camera,
      const std::vector<std::vector<int>>& sample_observations) const;
  ExteriorOrientation InitialOrientation(
      const ImageBlock& image, const SystemCalibration& calibration) const;
  void InitializeOrientations();
  void InitializePoints();
  // Deactivates points with too few active rays; after a rejection stage
  // (non-empty `stage`) the last ray of such a tie point is listed as removed.
  void UpdatePointActivity(const std::string& stage = "");
  void BuildProblem(bool robust);
  // `preliminary`: looser tolerances (the initial and the robust pass).
  bool SolvePass(bool robust,
                 const std::string& label,
                 bool preliminary = false);
  void EvaluateResiduals();
  void RejectTieOutliers();
  bool AnalyseNormals(NormalAnalysis* analysis, bool want_point_covariance);
  // Forward intersection of the check points with the current parameters
  // held (CheckPointBlock::xyz, intersected).
  void IntersectCheckPoints();
  int SnoopingRound(int round);
  // Variance component estimation of the tie sigma; false if a pass failed.
  bool EstimateVarianceComponents();
  void Finish(const NormalAnalysis* analysis, BundleAdjustmentResult* result);
  std::string ObservationImage(const Observation& obs) const;
  std::string ObservationPoint(const Observation& obs) const;
  void Degenerate(const std::string& message);
  bool IsEstimatedBlock(const double* block) const;
  // The readout time of the image's camera, s (0: global shutter).
  double ReadoutOf(const ImageBlock& image) const {
    return cameras_[image.camera].certificate.rolling_shutter_readout_s;
  }

  const BundleAdjustmentOptions& options_;
  const BundleAdjustmentConfig& config_;
  const Project& project_;
  BundleAdjustmentSummary summary_;

  SystemCalibration calibration_;  // a-priori (after the yaw search)
  std::vector<CameraBlock> cameras_;
  std::map<CameraId, int> camera_index_;
  std::vector<StripBlock> strips_;
  std::map<StripId, int> strip_index_;
  std::vector<ImageBlock> images_;
  std::vector<PointBlock> points_;
  std::vector<Observation> observations_;
  std::vector<CheckPointBlock> check_points_;
  double mounting_[4] = {0, 0, 0, 1};
  double lever_arm_[3] = {};
  double gnss_shift_[3] = {};
  double time_offset_[1] = {};
  std::unordered_set<const double*> point_blocks_;
  std::unique_ptr<ceres::Problem> problem_;
  double image_sigma_mm_ = 0.006;
  double last_final_cost_ = 0.0;
  bool last_pass_converged_ = false;
  std::vector<Eigen::Matrix3d> point_covariances_;  // by point, if computed
  // One byte per point, not std::vector<bool>: the normal analysis sets the
  // flags from several threads, and vector<bool> packs neighbours into one
  // word (a data race that lost flags: SparseInverseEqualsDenseInverse
  // failed in half of its runs).
  std::vector<unsigned char> point_covariance_valid_;
};

std::string Adjustment::ObservationImage(const Observation& obs) const {
  return obs.image >= 0 ? images_[obs.image].image->name : std::string();
}

std::string Adjustment::ObservationPoint(const Observation& obs) const {
  if (obs.point < 0) return obs.label;
  const PointBlock& point = points_[obs.point];
  if (point.kind == AdjustedPointKind::TIE) {
    return "tie " + std::to_string(point.id);
  }
  return point.name;
}

void Adjustment::Degenerate(const std::string& message) {
  summary_.degeneracies.push_back(message);
  summary_.warnings.push_back(message);
  LOG(WARNING) << "adjustment: " << message;
}

bool Adjustment::Setup(
    const std::vector<ImageMeasurement>& tie_measurements,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations) {
  calibration_ = project_.calibration;
  const StochasticModel& stochastic = project_.stochastic;
  image_sigma_mm_ = options_.image_sigma_mm.value_or(stochastic.image_sigma_mm);
  summary_.image_sigma_um = image_sigma_mm_ * 1e3;

  // Cameras.
  for (const auto& [id, camera] : project_.cameras) {
    CameraBlock block;
    block.id = id;
    block.certificate = camera;
    block.a_priori = camera.Params() + calibration_.InteriorCorrection(id);
    for (int i = 0; i < kNumCameraParams; ++i)
      block.params[i] = block.a_priori[i];
    auto fix = [&block](const ParameterGroupConfig& group,
                        std::initializer_list<int> indices) {
      if (group.IsEstimated()) return;
      for (int index : indices) block.constant_indices.push_back(index);
    };
    fix(config_.camera_constant, {kParamC});
    fix(config_.principal_point, {kParamX0, kParamY0});
    fix(config_.radial_distortion, {kParamK1, kParamK2, kParamK3});
    if (config_.radial_distortion.IsEstimated()) {
      THROW_CHECK(config_.num_radial_terms >= 1 &&
                  config_.num_radial_terms <= 3);
      for (int i = config_.num_radial_terms; i < 3; ++i)
        block.constant_indices.push_back(kParamK1 + i);
    }
    fix(config_.decentring_distortion, {kParamP1, kParamP2});
    std::sort(block.constant_indices.begin(), block.constant_indices.end());
    if (project_.cameras.size() > 1)
      block.suffix = "[" + std::to_string(id) + "]";
    camera_index_[id] = static_cast<int>(cameras_.size());
    cameras_.push_back(block);
  }

  // Strips: t0 is the a-priori calibration's or the strip's mean time.
  std::map<StripId, std::vector<double>> strip_times;
  for (const Image& image : project_.images) {
    strip_times[image.strip_id].push_back(image.time_s);
  }
  for (const auto& [id, times] : strip_times) {
    StripBlock strip;
    strip.id = id;
    const auto it = calibration_.strips.find(id);
    if (it != calibration_.strips.end()) {
      strip.a_priori = it->second;
    } else {
      double mean = 0.0;
      for (double t : times) mean += t;
      strip.a_priori.t0_s = mean / times.size();
    }
    strip.t0_s = strip.a_priori.t0_s;
    for (int i = 0; i < 3; ++i) {
      strip.gnss_shift[i] = strip.a_priori.gnss_shift_m[i];
      strip.gnss_drift[i] = strip.a_priori.gnss_drift_m_per_s[i];
      strip.attitude_shift[i] = strip.a_priori.attitude_shift_rad[i];
      strip.attitude_drift[i] = strip.a_priori.attitude_drift_rad_per_s[i];
    }
    strip_index_[id] = static_cast<int>(strips_.size());
    strips_.push_back(strip);
  }

  for (int i = 0; i < 3; ++i) {
    lever_arm_[i] = calibration_.lever_arm_correction_m[i];
    gnss_shift_[i] = calibration_.gnss_shift_m[i];
  }
  time_offset_[0] = calibration_.time_offset_s;
  EigenQuaternionFromRotation(BodyFromCameraOf(project_, calibration_),
                              mounting_);

  // Images.
  const auto velocities = EstimateVelocities(project_);
  std::map<ImageId, int> image_index;
  for (const Image& image : project_.images) {
    ImageBlock block;
    block.image = &image;
    const auto cam = camera_index_.find(image.camera_id);
    THROW_CHECK_MSG(cam != camera_index_.end(),
                    "image " << image.name << " has unknown camera");
    block.camera = cam->second;
    block.strip = strip_index_.at(image.strip_id);
    const auto v = velocities.find(image.image_id);
    if (v != velocities.end()) block.velocity = v->second;
    block.constant = config_.constant_images.count(image.image_id) > 0;
    const auto initial = initial_orientations.find(image.image_id);
    const bool has_initial = initial != initial_orientations.end();
    if (has_initial) block.initial = initial->second;
    if (!has_initial &&
        !(image.gnss_imu.has_position && image.gnss_imu.has_attitude)) {
      summary_.message = "image " + image.name +
                         " has no GNSS position/attitude and no initial "
                         "orientation";
      return false;
    }
    image_index[image.image_id] = static_cast<int>(images_.size());
    images_.push_back(block);
  }
  summary_.num_images = static_cast<int>(images_.size());

  // Ground points: control or (optionally) tie.
  if (config_.control_points) {
    for (const std::string& name : *config_.control_points) {
      const GroundPoint* point = project_.FindGroundPoint(name);
      THROW_CHECK_MSG(point != nullptr, "unknown control point " << name);
      THROW_CHECK_MSG(point->role == GroundPointRole::CONTROL,
                      "point " << name << " is a check point");
    }
  }
  std::unordered_map<PointId, int> ground_index;
  for (const GroundPoint& ground : project_.ground_points) {
    const bool control =
        ground.role == GroundPointRole::CONTROL &&
        (!config_.control_points || config_.control_points->count(ground.name));
    if (!control && !config_.non_control_points_as_tie_points) continue;
    PointBlock point;
    point.kind =
        control ? AdjustedPointKind::CONTROL : AdjustedPointKind::CHECK_AS_TIE;
    point.id = ground.point_id;
    point.name = ground.name;
    point.ground = &ground;
    for (int i = 0; i < 3; ++i) point.xyz[i] = ground.position_in_mapping[i];
    ground_index[ground.point_id] = static_cast<int>(points_.size());
    points_.push_back(point);
  }

  auto image_sigma = [&](const ImageMeasurement& m) {
    if (options_.image_sigma_mm) return *options_.image_sigma_mm;
    if (options_.use_observation_sigmas && m.sigma_mm > 0.0) return m.sigma_mm;
    return stochastic.image_sigma_mm;
  };
  // (point, image) pairs seen so far.
  std::unordered_set<uint64_t> seen;
  seen.reserve(project_.measurements.size() + tie_measurements.size());
  observations_.reserve(project_.measurements.size() + tie_measurements.size() +
                        points_.size() + 2 * images_.size() + 64);
  int duplicates = 0;
  auto add_image_obs =
      [&](const ImageMeasurement& m, int point, ObservationGroup group) {
        const auto img = image_index.find(m.image_id);
        THROW_CHECK_MSG(img != image_index.end(),
                        "measurement of unknown image " << m.image_id);
        const uint64_t key = (static_cast<uint64_t>(point) << 32) |
                             static_cast<uint32_t>(img->second);
        if (!seen.insert(key).second) {
          ++duplicates;
          return;
        }
        Observation obs;
        obs.group = group;
        obs.image = img->second;
        obs.point = point;
        obs.size = 2;
        obs.value.head<2>() = m.xy_mm;
        obs.sigma = Eigen::Vector3d::Constant(image_sigma(m));
        observations_.push_back(obs);
      };
  // Check points that do not enter (the default): their rays are kept for
  // the prediction only.
  std::unordered_map<PointId, int> check_index;
  if (options_.predict_check_points) {
    for (const GroundPoint& ground : project_.ground_points) {
      if (ground.role != GroundPointRole::CHECK ||
          ground_index.count(ground.point_id))
        continue;
      CheckPointBlock check;
      check.ground = &ground;
      check_index[ground.point_id] = static_cast<int>(check_points_.size());
      check_points_.push_back(check);
    }
  }
  for (const ImageMeasurement& m : project_.measurements) {
    const auto check = check_index.find(m.point_id);
    if (check != check_index.end()) {
      const auto img = image_index.find(m.image_id);
      if (img != image_index.end()) {
        CheckPointBlock& point = check_points_[check->second];
        bool seen_image = false;
        for (const CheckRay& ray : point.rays)
          seen_image |= ray.image == img->second;
        if (!seen_image)
          point.rays.push_back({img->second, m.xy_mm, image_sigma(m)});
      }
      continue;
    }
    const auto it = ground_index.find(m.point_id);
    if (it == ground_index.end()) continue;  // ICP or unknown: never enters
    const PointBlock& point = points_[it->second];
    add_image_obs(m,
                  it->second,
                  point.kind == AdjustedPointKind::CONTROL
                      ? ObservationGroup::CONTROL_IMAGE
                      : ObservationGroup::TIE_IMAGE);
  }
  std::unordered_map<PointId, int> tie_index;
  for (const ImageMeasurement& m : tie_measurements) {
    auto it = tie_index.find(m.point_id);
    if (it == tie_index.end()) {
      PointBlock point;
      point.kind = AdjustedPointKind::TIE;
      point.id = m.point_id;
      it =
          tie_index.emplace(m.point_id, static_cast<int>(points_.size())).first;
      points_.push_back(point);
    }
    add_image_obs(m, it->second, ObservationGroup::TIE_IMAGE);
  }
  if (duplicates > 0) {
    summary_.warnings.push_back(std::to_string(duplicates) +
                                " repeated measurements of a point in the "
                                "same image ignored");
  }

  // GCP coordinates.
  for (size_t p = 0; p < points_.size(); ++p) {
    const PointBlock& point = points_[p];
    if (point.kind != AdjustedPointKind::CONTROL) continue;
    Observation obs;
    obs.group = ObservationGroup::GCP;
    obs.point = static_cast<int>(p);
    obs.size = 3;
    obs.value = point.ground->position_in_mapping;
    double sxy = stochastic.gcp_sigma_xy_m, sz = stochastic.gcp_sigma_z_m;
    if (options_.use_observation_sigmas) {
      sxy = point.ground->sigma_xy_m;
      sz = point.ground->sigma_z_m;
    }
    sxy = options_.gcp_sigma_xy_m.value_or(sxy);
    sz = options_.gcp_sigma_z_m.value_or(sz);
    obs.sigma = Eigen::Vector3d(sxy, sxy, sz);
    observations_.push_back(obs);
  }

  // GNSS and IMU.
  for (size_t i = 0; i < images_.size(); ++i) {
    const GnssImuObservation& g = images_[i].image->gnss_imu;
    if (config_.use_gnss && g.has_position) {
      Observation obs;
      obs.group = ObservationGroup::GNSS;
      obs.image = static_cast<int>(i);
      obs.size = 3;
      obs.value = g.position_in_mapping;
      obs.sigma = stochastic.gnss_sigma_m;
      if (options_.use_observation_sigmas && g.position_sigma_m) {
        obs.sigma = *g.position_sigma_m;
      }
      if (options_.gnss_sigma_m) obs.sigma = *options_.gnss_sigma_m;
      observations_.push_back(obs);
    }
    if (config_.use_imu && g.has_attitude) {
      Observation obs;
      obs.group = ObservationGroup::IMU;
      obs.image = static_cast<int>(i);
      obs.size = 3;
      obs.value = g.roll_pitch_yaw_rad;
      obs.sigma = stochastic.imu_sigma_rad;
      if (options_.use_observation_sigmas && g.attitude_sigma_rad) {
        obs.sigma = *g.attitude_sigma_rad;
      }
      if (options_.imu_sigma_rad) obs.sigma = *options_.imu_sigma_rad;
      observations_.push_back(obs);
    }
  }
  AddPriors();
  return true;
}

void Adjustment::AddJointCalibrationPrior(
    std::set<std::pair<const double*, int>>* covered) {
  const BundleAdjustmentConfig::CalibrationPrior& prior =
      *config_.calibration_prior;
  const int n = static_cast<int>(prior.names.size());
  THROW_CHECK_EQ(prior.covariance.rows(), n);
  THROW_CHECK_EQ(prior.covariance.cols(), n);
  // Each name: its group, block, component and a-priori value.
  struct Entry {
    int index = 0;  // in prior.names
    double* block = nullptr;
    int block_size = 0;
    int component = 0;
    bool boresight = false;
    double value = 0.0;
  };
  std::vector<Entry> entries;
  auto axis = [](const std::string& name,
                 const std::string& prefix,
                 const char* const* axes) {
    for (int i = 0; i < 3; ++i) {
      if (name == prefix + axes[i]) return i;
    }
    return -1;
  };
  for (int k = 0; k < n; ++k) {
    const std::string& name = prior.names[k];
    THROW_CHECK_MSG(name.rfind("strip", 0) != 0,
                    "calibration_prior: strip parameters are not supported ("
                        << name << ")");
    Entry e;
    const ParameterGroupConfig* group = nullptr;
    int i = -1;
    if ((i = axis(name, "boresight_", kRpy)) >= 0) {
      group = &config_.boresight;
      e = {k, mounting_, 4, i, true, calibration_.boresight_rpy_rad[i]};
    } else if ((i = axis(name, "gnss_shift_", kXyz)) >= 0) {
      group = &config_.gnss_shift;
      e = {k, gnss_shift_, 3, i, false, calibration_.gnss_shift_m[i]};
    } else if ((i = axis(name, "lever_arm_", kXyz)) >= 0) {
      group = &config_.lever_arm;
      e = {k, lever_arm_, 3, i, false, calibration_.lever_arm_correction_m[i]};
    } else if (name == "time_offset") {
      group = &config_.time_offset;
      e = {k, time_offset_, 1, 0, false, calibration_.time_offset_s};
    } else {
      for (CameraBlock& camera : cameras_) {
        for (int p = 0; p < kNumCameraParams; ++p) {
          std::string param = CameraParamName(p);
          if (p <= kParamY0) param = "d" + param;
          if (name != param + camera.suffix) continue;
          group = p == kParamC    ? &config_.camera_constant
                  : p <= kParamY0 ? &config_.principal_point
                  : p <= kParamK3 ? &config_.radial_distortion
                                  : &config_.decentring_distortion;
          e = {
              k, camera.params, kNumCameraParams, p, false, camera.a_priori[p]};
        }
      }
    }
    THROW_CHECK_MSG(group != nullptr,
                    "calibration_prior: unknown parameter " << name);
    if (group->mode == ParameterMode::PRIOR) entries.push_back(e);
  }
  if (entries.empty()) return;
  // The covariance of the entries kept, and its whitening W = L^-1.
  const int m = static_cast<int>(entries.size());
  Eigen::MatrixXd sigma(m, m);
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b)
      sigma(a, b) = prior.covariance(entries[a].index, entries[b].index);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  THROW_CHECK_MSG(llt.info() == Eigen::Success,
                  "calibration_prior: the covariance is not positive definite");
  auto functor = std::make_shared<CorrelatedPriorFunctor>();
  functor->whitening = llt.matrixL().solve(Eigen::MatrixXd::Identity(m, m));
  functor->prior.resize(m);
  functor->nominal = project_.nominal_body_from_camera;
  Observation obs;
  obs.group = ObservationGroup::PRIOR;
  obs.size = m;
  obs.prior_weight = Eigen::VectorXd::Ones(m);
  obs.label = "calibration (joint)";
  for (int a = 0; a < m; ++a) {
    const Entry& e = entries[a];
    auto it =
        std::find(obs.prior_blocks.begin(), obs.prior_blocks.end(), e.block);
    if (it == obs.prior_blocks.end()) {
      obs.prior_blocks.push_back(e.block);
      obs.prior_block_sizes.push_back(e.block_size);
      it = obs.prior_blocks.end() - 1;
    }
    functor->components.push_back(
        {static_cast<int>(it - obs.prior_blocks.begin()),
         e.component,
         e.boresight});
    functor->prior[a] = e.value;
    covered->insert({e.block, e.component});
  }
  obs.prior_value = functor->prior;
  obs.joint_prior = functor;
  observations_.push_back(obs);
}

void Adjustment::AddPriors() {
  // The joint prior of BundleAdjustmentConfig::calibration_prior first; the
  // components it covers get no independent prior below.
  std::set<std::pair<const double*, int>> covered;
  if (config_.calibration_prior) AddJointCalibrationPrior(&covered);
  auto add = [this, &covered](const ParameterGroupConfig& group,
                              double* block,
                              int size,
                              const Eigen::VectorXd& value,
                              const Eigen::VectorXd& fallback_sigma,
                              const std::string& label,
                              bool boresight = false) {
    if (group.mode != ParameterMode::PRIOR) return;
    Observation obs;
    obs.group = ObservationGroup::PRIOR;
    obs.size = size;
    obs.prior_block = block;
    obs.prior_value = value;
    obs.prior_weight = PriorWeights(group, fallback_sigma);
    for (int i = 0; i < size; ++i) {
      if (covered.count({block, i})) obs.prior_weight[i] = 0.0;
    }
    obs.prior_is_boresight = boresight;
    obs.label = label;
    if (obs.prior_weight.maxCoeff() > 0.0) observations_.push_back(obs);
  };
  add(config_.boresight,
      mounting_,
      3,
      calibration_.boresight_rpy_rad,
      Eigen::VectorXd::Zero(3),
      "boresight",
      true);
  add(config_.gnss_shift,
      gnss_shift_,
      3,
      calibration_.gnss_shift_m,
      Eigen::VectorXd::Zero(3),
      "gnss_shift");
  add(config_.lever_arm,
      lever_arm_,
      3,
      calibration_.lever_arm_correction_m,
      project_.lever_arm.sigma_m,
      "lever_arm");
  add(config_.time_offset,
      time_offset_,
      1,
      Eigen::VectorXd::Constant(1, calibration_.time_offset_s),
      Eigen::VectorXd::Zero(1),
      "time_offset");
  for (CameraBlock& camera : cameras_) {
    // One prior over all 8 intrinsics, each component weighted by its own
    // group's sigma (or the certificate's); fixed components get weight 0.
    Eigen::VectorXd weight = Eigen::VectorXd::Zero(kNumCameraParams);
    auto fill = [&](const ParameterGroupConfig& group,
                    std::initializer_list<int> indices) {
      if (group.mode != ParameterMode::PRIOR) return;
      Eigen::VectorXd fallback(indices.size());
      int k = 0;
      for (int index : indices) fallback[k++] = camera.certificate.sigma[index];
      const Eigen::VectorXd w = PriorWeights(group, fallback);
      k = 0;
      for (int index : indices) weight[index] = w[k++];
    };
    fill(config_.camera_constant, {kParamC});
    fill(config_.principal_point, {kParamX0, kParamY0});
    fill(config_.radial_distortion, {kParamK1, kParamK2, kParamK3});
    fill(config_.decentring_distortion, {kParamP1, kParamP2});
    for (int i = 0; i < kNumCameraParams; ++i) {
      if (covered.count({camera.params, i})) weight[i] = 0.0;
    }
    if (weight.maxCoeff() <= 0.0) continue;
    Observation obs;
    obs.group = ObservationGroup::PRIOR;
    obs.size = kNumCameraParams;
    obs.prior_block = camera.params;
    obs.prior_value = camera.a_priori;
    obs.prior_weight = weight;
    obs.label = "interior" + camera.suffix;
    observations_.push_back(obs);
  }
  for (ImageBlock& image : images_) {
    const double readout = ReadoutOf(image);
    if (readout > 0.0 && !image.constant) {
      add(config_.rolling_shutter,
          image.rate,
          3,
          Eigen::VectorXd::Zero(3),
          Eigen::VectorXd::Constant(3, 0.1 / readout),
          image.image->name + ".shutter_rate");
    }
  }
  for (StripBlock& strip : strips_) {
    const std::string s = "strip" + std::to_string(strip.id);
    add(config_.strip_gnss_shift,
        strip.gnss_shift,
        3,
        strip.a_priori.gnss_shift_m,
        Eigen::VectorXd::Zero(3),
        s + ".gnss_shift");
    add(config_.strip_gnss_drift,
        strip.gnss_drift,
        3,
        strip.a_priori.gnss_drift_m_per_s,
        Eigen::VectorXd::Zero(3),
        s + ".gnss_drift");
    add(config_.strip_attitude_shift,
        strip.attitude_shift,
        3,
        strip.a_priori.attitude_shift_rad,
        Eigen::VectorXd::Zero(3),
        s + ".attitude_shift");
    add(config_.strip_attitude_drift,
        strip.attitude_drift,
        3,
        strip.a_priori.attitude_drift_rad_per_s,
        Eigen::VectorXd::Zero(3),
        s + ".attitude_drift");
  }
}

bool Adjustment::HasDatum() const {
  int gnss = 0, gcps = 0;
  for (const Observation& obs : observations_) {
    if (obs.group == ObservationGroup::GNSS) ++gnss;
    if (obs.group == ObservationGroup::GCP) ++gcps;
  }
  return gnss >= 2 || gcps >= 3;
}

ExteriorOrientation Adjustment::InitialOrientation(
    const ImageBlock& image, const SystemCalibration& calibration) const {
  return DirectGeoreference(
      project_, calibration, *image.image, image.velocity);
}

void Adjustment::InitializeOrientations() {
  for (ImageBlock& image : images_) {
    ExteriorOrientation eo;
    if (image.initial) {
      eo = *image.initial;
    } else if (image.image->gnss_imu.has_position &&
               image.image->gnss_imu.has_attitude) {
      eo = InitialOrientation(image, calibration_);
    }
    for (int i = 0; i < 3; ++i) image.center[i] = eo.center_in_mapping[i];
    EigenQuaternionFromRotation(eo.mapping_from_camera, image.rotation);
  }
}

double Adjustment::ScoreMounting(
    const Eigen::Matrix3d& body_from_camera,
    const std::vector<std::vector<int>>& sample_observations) const {
  SystemCalibration calibration = calibration_;
  calibration.boresight_rpy_rad = BoresightFromMounting(
      project_.nominal_body_from_camera, body_from_camera);
  std::unordered_map<int, ExteriorOrientation> eos;
  std::vector<Camera> cameras;
  for (const CameraBlock& block : cameras_) {
    Camera camera = block.certificate;
    camera.SetParams(block.a_priori);
    cameras.push_back(camera);
  }
  std::vector<double> scores;
  for (const std::vector<int>& point_observations : sample_observations) {
    std::vector<IntersectionRay> rays;
    for (int k : point_observations) {
      const Observation& obs = observations_[k];
      const ImageBlock& image = images_[obs.image];
      if (!image.image->gnss_imu.has_position ||
          !image.image->gnss_imu.has_attitude) {
        continue;
      }
      auto it = eos.find(obs.image);
      if (it == eos.end()) {
        it = eos.emplace(obs.image, InitialOrientation(image, calibration))
                 .first;
      }
      IntersectionRay ray;
      ray.camera = &cameras[image.camera];
      ray.eo = it->second;
      ray.xy_mm = obs.value.head<2>();
      ray.sigma_mm = obs.sigma[0];
      rays.push_back(ray);
    }
    if (rays.size() < 2) continue;
    Eigen::Vector3d x;
    double score = 1e6;
    if (IntersectRaysLinear(rays, &x)) {
      double sum = 0.0;
      bool ok = true;
      for (const IntersectionRay& ray : rays) {
        Eigen::Vector2d xy;
        if (!ray.camera->Project(ray.eo.CameraFromMapping(x), &xy)) {
          ok = false;
          break;
        }
        sum += (xy - ray.xy_mm).squaredNorm();
      }
      if (ok) score = std::sqrt(sum / rays.size());
    }
    scores.push_back(score);
  }
  if (scores.empty()) return 1e6;
  std::nth_element(
      scores.begin(), scores.begin() + scores.size() / 2, scores.end());
  return scores[scores.size() / 2];
}

void Adjustment::SearchBoresightYaw() {
  // Sample: the points with the most rays (at least 3 where possible).
  std::vector<int> rays(points_.size(), 0);
  for (const Observation& obs : observations_) {
    if (obs.point >= 0 && obs.size == 2) ++rays[obs.point];
  }
  std::vector<int> order;
  for (size_t p = 0; p < points_.size(); ++p) {
    if (rays[p] >= 2) order.push_back(static_cast<int>(p));
  }
  if (order.size() < 5) return;
  std::stable_sort(order.begin(), order.end(), [&rays](int a, int b) {
    return rays[a] > rays[b];
  });
  // Spread the sample over the block rather than taking one corner.
  std::vector<int> sample;
  const size_t step = std::max<size_t>(1, order.size() / 300);
  for (size_t i = 0; i < order.size() && sample.size() < 300; i += step) {
    sample.push_back(order[i]);
  }
  std::unordered_map<int, int> sample_index;
  for (size_t i = 0; i < sample.size(); ++i)
    sample_index[sample[i]] = static_cast<int>(i);
  std::vector<std::vector<int>> sample_observations(sample.size());
  for (size_t k = 0; k < observations_.size(); ++k) {
    const Observation& obs = observations_[k];
    if (obs.point < 0 || obs.size != 2) continue;
    const auto it = sample_index.find(obs.point);
    if (it != sample_index.end())
      sample_observations[it->second].push_back(static_cast<int>(k));
  }

  const Eigen::Matrix3d nominal = project_.nominal_body_from_camera;
  const Eigen::Vector3d a_priori = calibration_.boresight_rpy_rad;
  auto mounting_for = [&](double yaw_offset) {
    return BodyFromCamera(nominal,
                          a_priori + Eigen::Vector3d(0.0, 0.0, yaw_offset));
  };
  const double base_score =
      ScoreMounting(mounting_for(0.0), sample_observations);
  const double step_rad = options_.boresight_search_step_rad;
  double best_offset = 0.0, best_score = base_score;
  const int n = static_cast<int>(std::ceil(2.0 * kPi / step_rad));
  for (int k = 1; k < n; ++k) {
    const double offset = WrapAngle(k * step_rad);
    const double score =
        ScoreMounting(mounting_for(offset), sample_observations);
    if (score < best_score) {
      best_score = score;
      best_offset = offset;
    }
  }
  // Refine on a grid ten times finer around the best candidate.
  const double center = best_offset;
  for (int k = -10; k <= 10; ++k) {
    if (k == 0) continue;
    const double offset = WrapAngle(center + k * step_rad / 10.0);
    const double score =
        ScoreMounting(mounting_for(offset), sample_observations);
    if (score < best_score) {
      best_score = score;
      best_offset = offset;
    }
  }
  if (best_offset != 0.0 && best_score < 0.5 * base_score) {
    calibration_.boresight_rpy_rad =
        a_priori + Eigen::Vector3d(0, 0, best_offset);
    calibration_.boresight_rpy_rad.z() =
        WrapAngle(calibration_.boresight_rpy_rad.z());
    EigenQuaternionFromRotation(BodyFromCameraOf(project_, calibration_),
                                mounting_);
    summary_.initial_boresight_yaw_rad = calibration_.boresight_rpy_rad.z();
    LOG(INFO) << "adjustment: boresight yaw search moved the initial yaw by "
              << RadToDeg(best_offset) << " deg (median intersection residual "
              << base_score * 1e3 << " -> " << best_score * 1e3 << " um)";
  }
}

void Adjustment::UpdatePointActivity(const std::string& stage) {
  for (PointBlock& point : points_) point.num_rays = 0;
  std::vector<int> last_ray(points_.size(), -1);
  for (size_t k = 0; k < observations_.size(); ++k) {
    const Observation& obs = observations_[k];
    if (obs.active && obs.point >= 0 && obs.size == 2 &&
        points_[obs.point].active) {
      ++points_[obs.point].num_rays;
      last_ray[obs.point] = static_cast<int>(k);
    }
  }
  for (size_t p = 0; p < points_.size(); ++p) {
    PointBlock& point = points_[p];
    if (!point.active) continue;
    const bool needs_two = point.kind != AdjustedPointKind::CONTROL;
    if ((needs_two && point.num_rays < 2) || point.num_rays == 0) {
      point.active = false;
      if (point.kind != AdjustedPointKind::CONTROL)
        ++summary_.num_dropped_points;
      // A tie point left with one ray after a rejection: the error cannot be
      // attributed to either ray (two rays have one redundant coordinate), so
      // the remaining ray is listed as removed too.
      if (!stage.empty() && last_ray[p] >= 0) {
        Observation& obs = observations_[last_ray[p]];
        obs.active = false;
        int component = 0;
        RejectedObservation rejected;
        rejected.group = obs.group;
        rejected.image = ObservationImage(obs);
        rejected.point = ObservationPoint(obs);
        rejected.normalized_residual =
            obs.whitened.head<2>().cwiseAbs().maxCoeff(&component);
        rejected.normalized_residual = obs.whitened[component];
        rejected.component = component;
        rejected.stage = stage + " (last ray of its point)";
        summary_.rejected.push_back(rejected);
      }
    }
  }
}

void Adjustment::InitializePoints() {
  std::vector<Camera> cameras;
  for (const CameraBlock& block : cameras_) {
    Camera camera = block.certificate;
    camera.SetParams(block.a_priori);
    cameras.push_back(camera);
  }
  std::vector<std::vector<int>> obs_of_point(points_.size());
  for (size_t k = 0; k < observations_.size(); ++k) {
    const Observation& obs = observations_[k];
    if (obs.point >= 0 && obs.size == 2) obs_of_point[obs.point].push_back(k);
  }
  IntersectionOptions intersection;
  intersection.min_angle_rad = options_.min_intersection_angle_rad;
  for (size_t p = 0; p < points_.size(); ++p) {
    PointBlock& point = points_[p];
    if (point.kind == AdjustedPointKind::CONTROL) continue;
    std::vector<IntersectionRay> rays;
    for (int k : obs_of_point[p]) {
      const Observation& obs = observations_[k];
      const ImageBlock& image = images_[obs.image];
      IntersectionRay ray;
      ray.camera = &cameras[image.camera];
      ray.eo =
          OrientationAtRow(image, cameras[image.camera], obs.value.head<2>());
      ray.xy_mm = obs.value.head<2>();
      ray.sigma_mm = obs.sigma[0];
      rays.push_back(ray);
    }
    const IntersectionResult result = IntersectRays(rays, intersection);
    if (!result.success) {
      point.active = false;
      ++summary_.num_dropped_points;
      continue;
    }
    for (int i = 0; i < 3; ++i) point.xyz[i] = result.point_in_mapping[i];
  }
}

bool Adjustment::IsEstimatedBlock(const double* block) const {
  return problem_->HasParameterBlock(block) &&
         !problem_->IsParameterBlockConstant(block);
}

void Adjustment::BuildProblem(bool robust) {
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  problem_ = std::make_unique<ceres::Problem>(problem_options);
  ceres::Problem& problem = *problem_;
  ceres::LossFunction* loss = nullptr;
  if (robust) {
    const double a = options_.tie_point_loss_scale;
    if (options_.tie_point_loss == LossType::HUBER)
      loss = new ceres::HuberLoss(a);
    if (options_.tie_point_loss == LossType::CAUCHY)
      loss = new ceres::CauchyLoss(a);
  }
  bool loss_used = false;
  const LeverArm& lever = project_.lever_arm;
  for (Observation& obs : observations_) {
    obs.residual_block = nullptr;
    if (!obs.active || (obs.point >= 0 && !points_[obs.point].active)) continue;
    switch (obs.group) {
      case ObservationGroup::TIE_IMAGE:
      case ObservationGroup::CONTROL_IMAGE: {
        ImageBlock& image = images_[obs.image];
        const bool use_loss = loss && obs.group == ObservationGroup::TIE_IMAGE;
        loss_used |= use_loss;
        const Camera& camera = cameras_[image.camera].certificate;
        if (camera.rolling_shutter_readout_s > 0.0) {
          obs.residual_block = problem.AddResidualBlock(
              RollingShutterReprojectionCostFunctor::Create(
                  obs.value.head<2>(),
                  obs.sigma[0],
                  RollingShutterReprojectionCostFunctor::RowTime(
                      obs.value.head<2>(),
                      camera.HeightMm(),
                      camera.rolling_shutter_readout_s),
                  image.velocity),
              use_loss ? loss : nullptr,
              cameras_[image.camera].params,
              image.center,
              image.rotation,
              points_[obs.point].xyz,
              image.rate);
          break;
        }
        obs.residual_block = problem.AddResidualBlock(
            new ReprojectionCostFunction(obs.value.head<2>(), obs.sigma[0]),
            use_loss ? loss : nullptr,
            cameras_[image.camera].params,
            image.center,
            image.rotation,
            points_[obs.point].xyz);
        break;
      }
      case ObservationGroup::GCP:
        obs.residual_block = problem.AddResidualBlock(
            GcpCostFunctor::Create(obs.value, obs.sigma),
            nullptr,
            points_[obs.point].xyz);
        break;
      case ObservationGroup::GNSS: {
        ImageBlock& image = images_[obs.image];
        StripBlock& strip = strips_[image.strip];
        std::vector<double*> blocks = {image.center,
                                       image.rotation,
                                       mounting_,
                                       lever_arm_,
                                       gnss_shift_,
                                       strip.gnss_shift,
                                       strip.gnss_drift,
                                       time_offset_};
        obs.residual_block = problem.AddResidualBlock(
            GnssPositionCostFunctor::Create(obs.value,
                                            obs.sigma,
                                            lever.offset_m,
                                            lever.frame,
                                            image.image->time_s - strip.t0_s,
                                            image.velocity),
            nullptr,
            blocks);
        break;
      }
      case ObservationGroup::IMU: {
        ImageBlock& image = images_[obs.image];
        StripBlock& strip = strips_[image.strip];
        obs.residual_block =
            problem.AddResidualBlock(ImuAttitudeCostFunctor::Create(
                                         obs.value,
                                         obs.sigma,
                                         image.image->gnss_imu.mapping_from_nav,
                                         image.image->time_s - strip.t0_s),
                                     nullptr,
                                     image.rotation,
                                     mounting_,
                                     strip.attitude_shift,
                                     strip.attitude_drift);
        break;
      }
      case ObservationGroup::PRIOR: {
        ceres::CostFunction* cost = nullptr;
        if (obs.joint_prior) {
          auto* joint =
              new ceres::DynamicAutoDiffCostFunction<CorrelatedPriorFunctor, 4>(
                  new CorrelatedPriorFunctor(*obs.joint_prior));
          for (int size : obs.prior_block_sizes) joint->AddParameterBlock(size);
          joint->SetNumResiduals(obs.size);
          obs.residual_block =
              problem.AddResidualBlock(joint, nullptr, obs.prior_blocks);
          break;
        }
        if (obs.prior_is_boresight) {
          Eigen::Vector3d sigma;
          for (int i = 0; i < 3; ++i) {
            sigma[i] =
                obs.prior_weight[i] > 0 ? 1.0 / obs.prior_weight[i] : 1e12;
          }
          cost = BoresightPriorCostFunctor::Create(
              project_.nominal_body_from_camera, obs.prior_value, sigma);
        } else if (obs.size == 1) {
          cost = ParameterPriorCostFunctor<1>::Create(obs.prior_value,
                                                      obs.prior_weight);
        } else if (obs.size == 3) {
          cost = ParameterPriorCostFunctor<3>::Create(obs.prior_value,
                                                      obs.prior_weight);
        } else {
          cost = ParameterPriorCostFunctor<kNumCameraParams>::Create(
              obs.prior_value, obs.prior_weight);
        }
        obs.residual_block =
            problem.AddResidualBlock(cost, nullptr, obs.prior_block);
        break;
      }
    }
  }
  if (loss && !loss_used) delete loss;

  // Manifolds and constant blocks.
  auto set_constant = [&problem](double* block, bool constant) {
    if (constant && problem.HasParameterBlock(block)) {
      problem.SetParameterBlockConstant(block);
    }
  };
  for (ImageBlock& image : images_) {
    if (!problem.HasParameterBlock(image.rotation)) continue;
    problem.SetManifold(image.rotation, new ceres::EigenQuaternionManifold);
    set_constant(image.center, image.constant);
    set_constant(image.rotation, image.constant);
    set_constant(image.rate,
                 image.constant || !config_.rolling_shutter.IsEstimated());
  }
  if (problem.HasParameterBlock(mounting_)) {
    problem.SetManifold(mounting_, new ceres::EigenQuaternionManifold);
  }
  set_constant(mounting_, !config_.boresight.IsEstimated());
  set_constant(lever_arm_, !config_.lever_arm.IsEstimated());
  set_constant(gnss_shift_, !config_.gnss_shift.IsEstimated());
  set_constant(time_offset_, !config_.time_offset.IsEstimated());
  for (StripBlock& strip : strips_) {
    set_constant(strip.gnss_shift, !config_.strip_gnss_shift.IsEstimated());
    set_constant(strip.gnss_drift, !config_.strip_gnss_drift.IsEstimated());
    set_constant(strip.attitude_shift,
                 !config_.strip_attitude_shift.IsEstimated());
    set_constant(strip.attitude_drift,
                 !config_.strip_attitude_drift.IsEstimated());
  }
  for (CameraBlock& camera : cameras_) {
    if (!problem.HasParameterBlock(camera.params)) continue;
    if (static_cast<int>(camera.constant_indices.size()) == kNumCameraParams) {
      problem.SetParameterBlockConstant(camera.params);
    } else if (!camera.constant_indices.empty()) {
      problem.SetManifold(
          camera.params,
          new ceres::SubsetManifold(kNumCameraParams, camera.constant_indices));
    }
  }
  point_blocks_.clear();
  for (PointBlock& point : points_) {
    if (point.active && problem.HasParameterBlock(point.xyz)) {
      point_blocks_.insert(point.xyz);
    }
  }
}

bool Adjustment::SolvePass(bool robust,
                           const std::string& label,
                           bool preliminary) {
  const auto build_start = Clock::now();
  BuildProblem(robust);
  const double build_s = SecondsSince(build_start);
  ceres::Solver::Options solver_options = options_.solver_options;
  if (summary_.num_passes > 0) {
    // Warm start from the previous pass: close to the solution, where
    // Levenberg-Marquardt with a wide trust region is Gauss-Newton.
    solver_options.initial_trust_region_radius =
        std::max(solver_options.initial_trust_region_radius, 1e8);
  }
  if (preliminary) {
    // A start for the next pass or a search for blunders: the final passes
    // converge tightly from there.
    solver_options.function_tolerance =
        std::max(solver_options.function_tolerance,
                 options_.preliminary_function_tolerance);
    solver_options.parameter_tolerance =
        std::max(solver_options.parameter_tolerance, 1e-8);
    solver_options.max_num_iterations =
        std::min(solver_options.max_num_iterations, 50);
  }
  solver_options.num_threads =
      options_.num_threads > 0
          ? options_.num_threads
          : std::max(1u, std::thread::hardware_concurrency());
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<double*> blocks;
  problem_->GetParameterBlocks(&blocks);
  // Tie points are eliminated (Schur complement); control points stay with
  // the orientation: their coordinate observations have three rows, and rows
  // of one size (two) on the eliminated blocks let Ceres use its compiled
  // <2, 3, 3> Schur eliminator.
  std::unordered_set<const double*> control_blocks;
  for (const PointBlock& point : points_) {
    if (point.kind == AdjustedPointKind::CONTROL)
      control_blocks.insert(point.xyz);
  }
  for (double* block : blocks) {
    const bool eliminated =
        point_blocks_.count(block) > 0 && control_blocks.count(block) == 0;
    ordering->AddElementToGroup(block, eliminated ? 0 : 1);
  }
  solver_options.linear_solver_ordering = ordering;
  ceres::Solver::Summary ceres_summary;
  const double ordering_s = SecondsSince(build_start) - build_s;
  const auto start = Clock::now();
  ceres::Solve(solver_options, problem_.get(), &ceres_summary);
  summary_.solve_time_s += SecondsSince(start);
  summary_.num_iterations += static_cast<int>(ceres_summary.iterations.size());
  ++summary_.num_passes;
  summary_.initial_cost = ceres_summary.initial_cost;
  summary_.final_cost = ceres_summary.final_cost;
  last_final_cost_ = ceres_summary.final_cost;
  last_pass_converged_ = ceres_summary.termination_type == ceres::CONVERGENCE ||
                         ceres_summary.termination_type == ceres::USER_SUCCESS;
  VLOG(1) << "adjustment pass '" << label
          << "': " << ceres_summary.BriefReport() << "; times: build "
          << FormatDouble(build_s) << " s, ordering "
          << FormatDouble(ordering_s) << " s, preprocessor "
          << FormatDouble(ceres_summary.preprocessor_time_in_seconds)
          << " s, minimizer "
          << FormatDouble(ceres_summary.minimizer_time_in_seconds)
          << " s (residuals "
          << FormatDouble(ceres_summary.residual_evaluation_time_in_seconds)
          << " s, jacobians "
          << FormatDouble(ceres_summary.jacobian_evaluation_time_in_seconds)
          << " s, linear solver "
          << FormatDouble(ceres_summary.linear_solver_time_in_seconds)
          << " s), postprocessor "
          << FormatDouble(ceres_summary.postprocessor_time_in_seconds) << " s";
  if (VLOG_IS_ON(1)) {
    std::ostringstream costs;
    for (const ceres::IterationSummary& it : ceres_summary.iterations) {
      costs << " " << std::setprecision(7) << it.cost;
    }
    VLOG(1) << "adjustment pass '" << label << "': cost per iteration"
            << costs.str();
  }
  if (!ceres_summary.IsSolutionUsable()) {
    summary_.message =
        "solver failed in " + label + ": " + ceres_summary.message;
    return false;
  }
  const auto evaluate_start = Clock::now();
  EvaluateResiduals();
  VLOG(1) << "adjustment pass '" << label << "': residuals evaluated in "
          << FormatDouble(SecondsSince(evaluate_start)) << " s";
  return true;
}

void Adjustment::EvaluateResiduals() {
  for (Observation& obs : observations_) {
    obs.whitened.setZero();
    obs.has_redundancy = false;
    if (obs.residual_block == nullptr) continue;
    double cost = 0.0;
    std::vector<double> residuals(
        problem_->GetCostFunctionForResidualBlock(obs.residual_block)
            ->num_residuals());
    problem_->EvaluateResidualBlock(
        obs.residual_block, false, &cost, residuals.data(), nullptr);
    for (int i = 0; i < std::min(obs.size, 3); ++i)
      obs.whitened[i] = residuals[i];
  }
}

void Adjustment::RejectTieOutliers() {
  for (Observation& obs : observations_) {
    if (obs.group != ObservationGroup::TIE_IMAGE ||
        obs.residual_block == nullptr) {
      continue;
    }
    int component = 0;
    const double worst = obs.whitened.head<2>().cwiseAbs().maxCoeff(&component);
    if (worst > options_.tie_point_rejection_threshold) {
      obs.active = false;
      RejectedObservation rejected;
      rejected.group = obs.group;
      rejected.image = ObservationImage(obs);
      rejected.point = ObservationPoint(obs);
      rejected.component = component;
      rejected.normalized_residual = obs.whitened[component];
      rejected.stage = "robust pass";
      summary_.rejected.push_back(rejected);
    }
  }
  UpdatePointActivity("robust pass");
}

void Adjustment::IntersectCheckPoints() {
  std::vector<Camera> cameras;
  for (const CameraBlock& camera : cameras_) {
    Camera c = camera.certificate;
    c.SetParams(Eigen::Map<const Eigen::Matrix<double, kNumCameraParams, 1>>(
        camera.params));
    cameras.push_back(c);
  }
  for (CheckPointBlock& check : check_points_) {
    check.intersected = false;
    check.covariance_valid = false;
    if (check.rays.size() < 2) continue;
    std::vector<IntersectionRay> rays;
    for (const CheckRay& r : check.rays) {
      const ImageBlock& image = images_[r.image];
      IntersectionRay ray;
      ray.camera = &cameras[image.camera];
      ray.eo = OrientationAtRow(image, cameras[image.camera], r.xy_mm);
      ray.xy_mm = r.xy_mm;
      ray.sigma_mm = r.sigma_mm;
      rays.push_back(ray);
    }
    const IntersectionResult result = IntersectRays(rays);
    if (!result.success) continue;
    check.xyz = result.point_in_mapping;
    check.intersected = true;
  }
}

bool Adjustment::AnalyseNormals(NormalAnalysis* analysis,
                                bool want_point_covariance) {
  // Column blocks: every estimated non-point parameter block, images first.
  std::vector<std::pair<double*, std::vector<std::string>>> others;
  auto names3 = [](const std::string& prefix, const char* const* axes) {
    return std::vector<std::string>{
        prefix + axes[0], prefix + axes[1], prefix + axes[2]};
  };
  for (ImageBlock& image : images_) {
    const std::string& n = image.image->name;
    others.push_back({image.center, {n + ".X0", n + ".Y0", n + ".Z0"}});
    others.push_back({image.rotation, names3(n + ".rotation_", kXyz)});
  }
  const size_t num_image_entries = others.size();
  for (ImageBlock& image : images_) {
    others.push_back(
        {image.rate, names3(image.image->name + ".shutter_rate_", kXyz)});
  }
  others.push_back({mounting_, names3("boresight_", kRpy)});
  others.push_back({gnss_shift_, names3("gnss_shift_", kXyz)});
  others.push_back({lever_arm_, names3("lever_arm_", kXyz)});
  others.push_back({time_offset_, {"time_offset"}});
  for (CameraBlock& camera : cameras_) {
    std::vector<std::string> names;
    for (int i = 0; i < kNumCameraParams; ++i) {
      if (std::binary_search(camera.constant_indices.begin(),
                             camera.constant_indices.end(),
                             i)) {
        continue;
      }
      std::string name = CameraParamName(i);
      if (i <= kParamY0) name = "d" + name;
      names.push_back(name + camera.suffix);
    }
    others.push_back({camera.params, names});
  }
  for (StripBlock& strip : strips_) {
    const std::string s = "strip" + std::to_string(strip.id) + ".";
    others.push_back({strip.gnss_shift, names3(s + "gnss_shift_", kXyz)});
    others.push_back({strip.gnss_drift, names3(s + "gnss_drift_", kXyz)});
    others.push_back(
        {strip.attitude_shift, names3(s + "attitude_shift_", kRpy)});
    others.push_back(
        {strip.attitude_drift, names3(s + "attitude_drift_", kRpy)});
  }
  analysis->columns.clear();
  analysis->column_names.clear();
  int nc = 0;
  int num_image_column_blocks = 0;
  std::vector<int> block_sizes;
  for (size_t e = 0; e < others.size(); ++e) {
    auto& [block, names] = others[e];
    if (!IsEstimatedBlock(block)) continue;
    ColumnBlock column;
    column.block = block;
    column.offset = nc;
    column.size = problem_->ParameterBlockTangentSize(block);
    THROW_CHECK_EQ(column.size, static_cast<int>(names.size()));
    analysis->column_of_block[block] =
        static_cast<int>(analysis->columns.size());
    analysis->columns.push_back(column);
    block_sizes.push_back(column.size);
    for (const std::string& name : names)
      analysis->column_names.push_back(name);
    nc += column.size;
    if (e < num_image_entries) ++num_image_column_blocks;
  }
  std::unordered_map<const double*, int> point_of_block;
  for (size_t p = 0; p < points_.size(); ++p) {
    if (points_[p].active && IsEstimatedBlock(points_[p].xyz))
      point_of_block[points_[p].xyz] = static_cast<int>(p);
  }
  analysis->num_point_columns = 3 * static_cast<int>(point_of_block.size());
  analysis->num_other_columns = nc;
  if (nc == 0) return false;

  // Observations grouped by the estimated object point they see (image
  // coordinates, GCP coordinates); the others (GNSS, IMU, priors, images of
  // fixed points) on their own.
  std::vector<std::vector<int>> obs_of_point(points_.size());
  std::vector<int> point_list;
  std::vector<int> other_obs;
  for (size_t k = 0; k < observations_.size(); ++k) {
    const ceres::ResidualBlockId rb = observations_[k].residual_block;
    if (rb == nullptr) continue;
    std::vector<double*> blocks;
    problem_->GetParameterBlocksForResidualBlock(rb, &blocks);
    int point = -1;
    for (double* block : blocks) {
      const auto it = point_of_block.find(block);
      if (it != point_of_block.end()) point = it->second;
    }
    if (point < 0) {
      other_obs.push_back(static_cast<int>(k));
    } else {
      if (obs_of_point[point].empty()) point_list.push_back(point);
      obs_of_point[point].push_back(static_cast<int>(k));
    }
  }

  // Manifold Jacobians (ambient x tangent, row-major) of the column blocks
  // at the current values.
  std::unordered_map<const double*, Eigen::MatrixXd> plus_jacobian;
  for (const ColumnBlock& column : analysis->columns) {
    const ceres::Manifold* manifold = problem_->GetManifold(column.block);
    if (manifold == nullptr) continue;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> j(
        manifold->AmbientSize(), manifold->TangentSize());
    THROW_CHECK(manifold->PlusJacobian(column.block, j.data()));
    plus_jacobian[column.block] = j;
  }
  for (const auto& [block, p] : point_of_block) {
    THROW_CHECK_MSG(
        problem_->GetManifold(const_cast<double*>(block)) == nullptr,
        "object points have no manifold");
  }

  // The whitened Jacobian of a set of observations: point part (rows x 3)
  // and the part of the column blocks they touch (rows x k, local order).
  // Thread-safe: evaluates the cost functions directly.
  struct Local {
    std::vector<int> blocks;    // column block indices, ascending
    std::vector<int> offsets;   // local column offsets
    std::vector<int> columns;   // global scalar columns
    std::vector<int> obs_rows;  // first row of each observation
    Eigen::MatrixXd jp, jc;
  };
  // One residual term: its cost function and parameter blocks.
  struct Term {
    const ceres::CostFunction* cost = nullptr;
    std::vector<double*> blocks;
  };
  // `point_xyz`: the block whose Jacobian goes to jp (nullptr: none).
  auto evaluate_terms = [&](const std::vector<Term>& terms,
                            const double* point_xyz,
                            Local* local) {
    local->blocks.clear();
    int rows = 0;
    for (const Term& term : terms) {
      for (double* block : term.blocks) {
        const auto it = analysis->column_of_block.find(block);
        if (it != analysis->column_of_block.end())
          local->blocks.push_back(it->second);
      }
      rows += term.cost->num_residuals();
    }
    std::sort(local->blocks.begin(), local->blocks.end());
    local->blocks.erase(std::unique(local->blocks.begin(), local->blocks.end()),
                        local->blocks.end());
    local->offsets.clear();
    local->columns.clear();
    int k = 0;
    for (int b : local->blocks) {
      local->offsets.push_back(k);
      const ColumnBlock& column = analysis->columns[b];
      for (int i = 0; i < column.size; ++i)
        local->columns.push_back(column.offset + i);
      k += column.size;
    }
    local->jp = Eigen::MatrixXd::Zero(rows, point_xyz != nullptr ? 3 : 0);
    local->jc = Eigen::MatrixXd::Zero(rows, k);
    local->obs_rows.clear();
    using RowMajor =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    int row = 0;
    for (const Term& term : terms) {
      const ceres::CostFunction* cost = term.cost;
      const int m = cost->num_residuals();
      const std::vector<double*>& blocks = term.blocks;
      std::vector<RowMajor> ambient(blocks.size());
      std::vector<double*> jacobians(blocks.size(), nullptr);
      for (size_t b = 0; b < blocks.size(); ++b) {
        const bool wanted = analysis->column_of_block.count(blocks[b]) > 0 ||
                            (point_xyz != nullptr && blocks[b] == point_xyz);
        if (!wanted) continue;
        ambient[b].resize(m, cost->parameter_block_sizes()[b]);
        jacobians[b] = ambient[b].data();
      }
      Eigen::VectorXd residuals(m);
      THROW_CHECK(
          cost->Evaluate(blocks.data(), residuals.data(), jacobians.data()));
      for (size_t b = 0; b < blocks.size(); ++b) {
        if (jacobians[b] == nullptr) continue;
        if (point_xyz != nullptr && blocks[b] == point_xyz) {
          local->jp.middleRows(row, m) = ambient[b];
          continue;
        }
        const int index = analysis->column_of_block.at(blocks[b]);
        const int position = static_cast<int>(
            std::lower_bound(
                local->blocks.begin(), local->blocks.end(), index) -
            local->blocks.begin());
        const int size = analysis->columns[index].size;
        const auto pj = plus_jacobian.find(blocks[b]);
        if (pj == plus_jacobian.end()) {
          local->jc.block(row, local->offsets[position], m, size) = ambient[b];
        } else {
          local->jc.block(row, local->offsets[position], m, size) =
              ambient[b] * pj->second;
        }
      }
      local->obs_rows.push_back(row);
      row += m;
    }
  };
  auto evaluate =
      [&](const std::vector<int>& obs_indices, int point, Local* local) {
        std::vector<Term> terms(obs_indices.size());
        for (size_t o = 0; o < obs_indices.size(); ++o) {
          const ceres::ResidualBlockId rb =
              observations_[obs_indices[o]].residual_block;
          terms[o].cost = problem_->GetCostFunctionForResidualBlock(rb);
          problem_->GetParameterBlocksForResidualBlock(rb, &terms[o].blocks);
        }
        evaluate_terms(terms, point >= 0 ? points_[point].xyz : nullptr, local);
      };

  // Pass 1: S = sum over points of (N_cc - N_cp N_pp^-1 N_pc) plus the
  // other observations' J^T J, accumulated per thread.
  const auto timer = Clock::now();
  const int num_threads =
      std::max(1,
               options_.num_threads > 0
                   ? options_.num_threads
                   : static_cast<int>(std::thread::hardware_concurrency()));
  const int num_tasks = static_cast<int>(point_list.size() + other_obs.size());
  auto run_parallel = [&](const std::function<void(int, int)>& fn) {
    std::vector<std::thread> threads;
    for (int t = 0; t < num_threads; ++t)
      threads.emplace_back([&, t] {
        for (int i = t; i < num_tasks; i += num_threads) fn(t, i);
      });
    for (std::thread& thread : threads) thread.join();
  };
  std::vector<Eigen::Matrix3d> npp_inv(points_.size(), Eigen::Matrix3d::Zero());
  std::vector<int> undetermined(num_threads, 0);
  std::vector<ReducedNormalMatrix> partial(num_threads,
                                           ReducedNormalMatrix(block_sizes));
  auto scatter = [&](const Local& local,
                     const Eigen::MatrixXd& s_local,
                     ReducedNormalMatrix* s) {
    for (size_t a = 0; a < local.blocks.size(); ++a) {
      const int sa = analysis->columns[local.blocks[a]].size;
      for (size_t b = a; b < local.blocks.size(); ++b) {
        const int sb = analysis->columns[local.blocks[b]].size;
        s->Add(local.blocks[a],
               local.blocks[b],
               s_local.block(local.offsets[a], local.offsets[b], sa, sb));
      }
    }
  };
  run_parallel([&](int thread, int task) {
    Local local;
    if (task < static_cast<int>(point_list.size())) {
      const int p = point_list[task];
      evaluate(obs_of_point[p], p, &local);
      const Eigen::Matrix3d npp = local.jp.transpose() * local.jp;
      const Eigen::MatrixXd npc = local.jp.transpose() * local.jc;
      Eigen::FullPivLU<Eigen::Matrix3d> lu(npp);
      Eigen::MatrixXd s_local = local.jc.transpose() * local.jc;
      if (lu.isInvertible()) {
        npp_inv[p] = lu.inverse();
        s_local -= npc.transpose() * npp_inv[p] * npc;
      } else {
        ++undetermined[thread];
      }
      scatter(local, s_local, &partial[thread]);
    } else {
      const int k = other_obs[task - point_list.size()];
      evaluate({k}, -1, &local);
      scatter(local, local.jc.transpose() * local.jc, &partial[thread]);
    }
  });
  ReducedNormalMatrix& s = partial[0];
  for (int t = 1; t < num_threads; ++t) s.Merge(partial[t]);
  partial.erase(partial.begin() + 1, partial.end());
  // The calibration parameters form a dense block of the inverse (their
  // correlation matrix is reported).
  for (int a = num_image_column_blocks; a < s.NumBlocks(); ++a) {
    for (int b = a; b < s.NumBlocks(); ++b) s.Touch(a, b);
  }
  // Check points: their rays' Jacobians (never part of S), and the pairs of
  // blocks they see declared, so that the inverse has the entries their
  // prediction needs.
  IntersectCheckPoints();
  std::vector<Local> check_locals(check_points_.size());
  for (size_t c = 0; c < check_points_.size(); ++c) {
    CheckPointBlock& check = check_points_[c];
    if (!check.intersected) continue;
    std::vector<std::unique_ptr<ceres::CostFunction>> costs;
    std::vector<Term> terms;
    for (const CheckRay& ray : check.rays) {
      ImageBlock& image = images_[ray.image];
      costs.push_back(
          std::make_unique<ReprojectionCostFunction>(ray.xy_mm, ray.sigma_mm));
      terms.push_back({costs.back().get(),
                       {cameras_[image.camera].params,
                        image.center,
                        image.rotation,
                        check.xyz.data()}});
    }
    evaluate_terms(terms, check.xyz.data(), &check_locals[c]);
    const std::vector<int>& blocks = check_locals[c].blocks;
    for (size_t a = 0; a < blocks.size(); ++a) {
      for (size_t b = a; b < blocks.size(); ++b) s.Touch(blocks[a], blocks[b]);
    }
  }
  int undetermined_points = 0;
  for (int u : undetermined) undetermined_points += u;
  if (undetermined_points > 0) {
    Degenerate(std::to_string(undetermined_points) +
               " object points are not determined (rank deficient)");
  }
  VLOG(1) << "normal analysis: reduced matrix (" << nc << " columns) at "
          << SecondsSince(timer) << " s";

  // Unit-diagonal scaling, then Cholesky: sparse (AMD ordering, inverse on
  // the factor's pattern) for large blocks, dense for small ones; a failed
  // or ill-conditioned factorisation goes to the eigen-decomposition, which
  // names the rank-deficient directions.
  Eigen::SparseMatrix<double> s_sparse = s.ToSparse();
  const Eigen::VectorXd diagonal = s_sparse.diagonal();
  Eigen::VectorXd d(nc);
  const double max_diag = diagonal.maxCoeff();
  analysis->unobserved.clear();
  for (int i = 0; i < nc; ++i) {
    if (!(diagonal[i] > 1e-14 * max_diag)) {
      analysis->unobserved.push_back(analysis->column_names[i]);
      d[i] = 1.0;
    } else {
      d[i] = 1.0 / std::sqrt(diagonal[i]);
    }
  }
  for (const std::string& name : analysis->unobserved) {
    Degenerate(name + " is not determined by the observations");
  }
  s_sparse = d.asDiagonal() * s_sparse * d.asDiagonal();
  analysis->rank_messages.clear();
  bool solved = false;
  if (nc > options_.max_dense_inverse_parameters &&
      analysis->unobserved.empty()) {
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>,
                         Eigen::Lower,
                         Eigen::AMDOrdering<int>>
        llt(s_sparse);
    if (llt.info() == Eigen::Success) {
      const Eigen::SparseMatrix<double> l = llt.matrixL().nestedExpression();
      // Pivots of the unit-diagonal matrix: their spread bounds the
      // condition number from below.
      double min_pivot = std::numeric_limits<double>::infinity();
      double max_pivot = 0.0;
      for (int j = 0; j < nc; ++j) {
        const double pivot = l.valuePtr()[l.outerIndexPtr()[j]];
        min_pivot = std::min(min_pivot, pivot * pivot);
        max_pivot = std::max(max_pivot, pivot * pivot);
      }
      if (min_pivot > options_.rank_tolerance * max_pivot) {
        const auto& indices = llt.permutationP().indices();
        const std::vector<int> perm(indices.data(), indices.data() + nc);
        VLOG(1) << "normal analysis: sparse factor " << l.nonZeros()
                << " non-zeros at " << SecondsSince(timer) << " s";
        analysis->q = InverseSubset::FromCholeskyFactor(l, perm, d);
        solved = true;
      }
    }
    if (!solved && nc > options_.max_covariance_parameters) {
      Degenerate("rank deficient: the reduced normal matrix (" +
                 std::to_string(nc) +
                 " parameters) is singular; too large to name the "
                 "directions (max_covariance_parameters)");
      return false;
    }
  }
  if (!solved) {
    const Eigen::MatrixXd sn = Eigen::MatrixXd(s_sparse);
    s_sparse.resize(0, 0);
    Eigen::MatrixXd qn;
    Eigen::LLT<Eigen::MatrixXd> llt(sn);
    bool full_rank =
        llt.info() == Eigen::Success && analysis->unobserved.empty();
    // LLT::rcond is an estimate of the reciprocal condition number.
    if (full_rank && !(llt.rcond() > options_.rank_tolerance))
      full_rank = false;
    if (full_rank) {
      qn = llt.solve(Eigen::MatrixXd::Identity(nc, nc));
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(sn);
      const Eigen::VectorXd& lambda = eigen.eigenvalues();
      const double lambda_max = lambda.maxCoeff();
      Eigen::VectorXd inv_lambda = Eigen::VectorXd::Zero(nc);
      int deficiency = 0;
      for (int i = 0; i < nc; ++i) {
        if (lambda[i] > options_.rank_tolerance * lambda_max) {
          inv_lambda[i] = 1.0 / lambda[i];
          continue;
        }
        ++deficiency;
        if (deficiency > 5) continue;
        analysis->rank_messages.push_back(DescribeNullVector(
            eigen.eigenvectors().col(i), analysis->column_names));
      }
      if (deficiency > 5) {
        analysis->rank_messages.push_back(
            "rank deficient by " + std::to_string(deficiency) + " in total");
      }
      for (const std::string& message : analysis->rank_messages)
        Degenerate(message);
      qn = eigen.eigenvectors() * inv_lambda.asDiagonal() *
           eigen.eigenvectors().transpose();
    }
    analysis->q =
        InverseSubset::FromDense(d.asDiagonal() * qn * d.asDiagonal());
  }
  s_sparse.resize(0, 0);
  VLOG(1) << "normal analysis: inverse done at " << SecondsSince(timer) << " s";

  // Pass 2: redundancy numbers r_i = 1 - j_i N^-1 j_i^T; with the points
  // eliminated, j N^-1 j^T = j_p N_pp^-1 j_p^T + g Q_cc g^T where
  // g = j_c - j_p B and B = N_pp^-1 N_pc. Point covariances (unscaled):
  // N_pp^-1 + B Q_cc B^T.
  // Q on the block pattern of S: every local gather below is a pair of
  // blocks that share an observation or a point.
  const ReducedNormalMatrix q_blocks = s.InverseOnPattern(analysis->q);
  s = ReducedNormalMatrix(block_sizes);
  point_covariances_.assign(points_.size(), Eigen::Matrix3d::Zero());
  point_covariance_valid_.assign(points_.size(), 0);
  run_parallel([&](int, int task) {
    Local local;
    const bool is_point = task < static_cast<int>(point_list.size());
    const int p = is_point ? point_list[task] : -1;
    const std::vector<int> single =
        is_point ? std::vector<int>()
                 : std::vector<int>{other_obs[task - point_list.size()]};
    const std::vector<int>& obs_indices = is_point ? obs_of_point[p] : single;
    evaluate(obs_indices, p, &local);
    const Eigen::MatrixXd q_sub = q_blocks.Gather(local.blocks);
    Eigen::MatrixXd g = local.jc;
    Eigen::VectorXd jqj = Eigen::VectorXd::Zero(g.rows());
    Eigen::MatrixXd b;
    if (is_point) {
      b = npp_inv[p] * (local.jp.transpose() * local.jc);
      g -= local.jp * b;
      jqj += (local.jp * npp_inv[p]).cwiseProduct(local.jp).rowwise().sum();
    }
    jqj += (g * q_sub).cwiseProduct(g).rowwise().sum();
    for (size_t o = 0; o < obs_indices.size(); ++o) {
      Observation& obs = observations_[obs_indices[o]];
      obs.has_redundancy = true;
      const int end = o + 1 < obs_indices.size() ? local.obs_rows[o + 1]
                                                 : static_cast<int>(jqj.size());
      for (int i = 0; i < 3 && local.obs_rows[o] + i < end; ++i) {
        obs.redundancy[i] =
            std::clamp(1.0 - jqj[local.obs_rows[o] + i], 0.0, 1.0);
        const double r = obs.redundancy[i];
        obs.normalized[i] = r >= options_.min_redundancy_number
                                ? obs.whitened[i] / std::sqrt(r)
                                : 0.0;
      }
    }
    if (is_point && (want_point_covariance ||
                     points_[p].kind == AdjustedPointKind::CONTROL)) {
      point_covariances_[p] = npp_inv[p] + b * q_sub * b.transpose();
      point_covariance_valid_[p] = 1;
    }
  });
  // Check point predictions (unscaled): (A^T A)^-1 + G Q G^T with
  // G = (A^T A)^-1 A^T B.
  for (size_t c = 0; c < check_points_.size(); ++c) {
    CheckPointBlock& check = check_points_[c];
    if (!check.intersected) continue;
    const Local& local = check_locals[c];
    Eigen::FullPivLU<Eigen::Matrix3d> lu(local.jp.transpose() * local.jp);
    if (!lu.isInvertible()) continue;
    const Eigen::Matrix3d npp_inv_check = lu.inverse();
    check.covariance = npp_inv_check;
    if (!local.blocks.empty()) {
      const Eigen::MatrixXd g =
          npp_inv_check * (local.jp.transpose() * local.jc);
      check.covariance += g * q_blocks.Gather(local.blocks) * g.transpose();
    }
    check.covariance_valid = true;
  }
  VLOG(1) << "normal analysis: redundancy and points done at "
          << SecondsSince(timer) << " s";
  analysis->ok = true;
  return true;
}

bool Adjustment::EstimateVarianceComponents() {
  // Automatic tie points only: measured image coordinates of check points
  // entering as tie points keep their stated sigma.
  auto is_automatic_tie = [&](const Observation& obs) {
    return obs.group == ObservationGroup::TIE_IMAGE &&
           points_[obs.point].kind == AdjustedPointKind::TIE;
  };
  // The groups re-weighted: 0 automatic ties, 1 GNSS, 2 IMU.
  auto group_of = [&](const Observation& obs) {
    if (options_.estimate_tie_point_sigma && is_automatic_tie(obs)) return 0;
    if (options_.estimate_gnss_imu_sigmas) {
      if (obs.group == ObservationGroup::GNSS) return 1;
      if (obs.group == ObservationGroup::IMU) return 2;
    }
    return -1;
  };
  // Fewer redundancy than this in a group: its estimate would be noise.
  constexpr double kMinGroupRedundancy = 3.0;
  for (int iteration = 1;
       iteration <= options_.max_variance_component_iterations;
       ++iteration) {
    // Degeneracy messages of the intermediate analyses are not kept.
    const auto degeneracies = summary_.degeneracies;
    const auto warnings = summary_.warnings;
    NormalAnalysis analysis;
    const bool analysed = AnalyseNormals(&analysis, false);
    summary_.degeneracies = degeneracies;
    summary_.warnings = warnings;
    if (!analysed) return true;
    double vtpv[3] = {0.0, 0.0, 0.0}, redundancy[3] = {0.0, 0.0, 0.0};
    for (const Observation& obs : observations_) {
      const int g = group_of(obs);
      if (g < 0 || obs.residual_block == nullptr || !obs.has_redundancy ||
          !obs.active) {
        continue;
      }
      for (int i = 0; i < std::min(obs.size, 3); ++i) {
        vtpv[g] += obs.whitened[i] * obs.whitened[i];
        redundancy[g] += obs.redundancy[i];
      }
    }
    double factor[3] = {1.0, 1.0, 1.0};
    bool changed = false;
    for (int g = 0; g < 3; ++g) {
      if (redundancy[g] < kMinGroupRedundancy) continue;
      factor[g] = std::sqrt(vtpv[g] / redundancy[g]);
      changed |= std::abs(factor[g] - 1.0) >= 0.01;
      VLOG(1) << "variance component " << iteration << ": group " << g
              << " sigma x " << factor[g] << " (redundancy " << redundancy[g]
              << ")";
    }
    ++summary_.num_variance_component_iterations;
    if (!changed) return true;
    summary_.tie_sigma_um *= factor[0];
    summary_.gnss_sigma_factor *= factor[1];
    summary_.imu_sigma_factor *= factor[2];
    for (Observation& obs : observations_) {
      const int g = group_of(obs);
      if (g >= 0) obs.sigma *= factor[g];
    }
    if (!SolvePass(false, "variance component " + std::to_string(iteration)))
      return false;
  }
  return true;
}

int Adjustment::SnoopingRound(int round) {
  const std::string stage = "data snooping round " + std::to_string(round);
  int rejected = 0;
  auto reject = [&](Observation& obs, int component) {
    obs.active = false;
    RejectedObservation r;
    r.group = obs.group;
    r.image = ObservationImage(obs);
    r.point = obs.group == ObservationGroup::GNSS ||
                      obs.group == ObservationGroup::IMU
                  ? std::string()
                  : ObservationPoint(obs);
    r.component = component;
    r.normalized_residual = obs.normalized[component];
    r.redundancy_number = obs.redundancy[component];
    r.stage = stage;
    summary_.rejected.push_back(r);
    ++rejected;
  };
  // The worst of the GCP, GNSS, IMU and GCP-image observations.
  Observation* worst = nullptr;
  int worst_component = 0;
  double worst_value = options_.snooping_threshold;
  std::unordered_map<int, std::pair<Observation*, int>> worst_tie;  // by point
  for (Observation& obs : observations_) {
    if (obs.residual_block == nullptr || !obs.has_redundancy) continue;
    if (obs.group == ObservationGroup::PRIOR) continue;
    const int n = std::min(obs.size, 3);
    int component = 0;
    const double value = obs.normalized.head(n).cwiseAbs().maxCoeff(&component);
    if (obs.group == ObservationGroup::TIE_IMAGE) {
      if (!options_.snoop_tie_points ||
          value <= options_.tie_point_snooping_threshold) {
        continue;
      }
      auto it = worst_tie.find(obs.point);
      if (it == worst_tie.end() ||
          value > std::abs(it->second.first->normalized[it->second.second])) {
        worst_tie[obs.point] = {&obs, component};
      }
      continue;
    }
    if (value > worst_value) {
      worst_value = value;
      worst = &obs;
      worst_component = component;
    }
  }
  if (worst != nullptr) reject(*worst, worst_component);
  for (auto& [point, entry] : worst_tie) reject(*entry.first, entry.second);
  if (rejected > 0) UpdatePointActivity(stage);
  return rejected;
}

void Adjustment::Finish(const NormalAnalysis* analysis,
                        BundleAdjustmentResult* result) {
  // Counts, redundancy and sigma0.
  int num_residuals = 0;
  for (const Observation& obs : observations_) {
    if (obs.residual_block == nullptr) continue;
    if (obs.group == ObservationGroup::PRIOR) {
      for (int i = 0; i < obs.prior_weight.size(); ++i) {
        if (obs.prior_weight[i] > 0.0) ++num_residuals;
      }
    } else {
      num_residuals += obs.size;
    }
  }
  int num_parameters = 0;
  std::vector<double*> blocks;
  problem_->GetParameterBlocks(&blocks);
  for (double* block : blocks) {
    if (!problem_->IsParameterBlockConstant(block)) {
      num_parameters += problem_->ParameterBlockTangentSize(block);
    }
  }
  summary_.num_residuals = num_residuals;
  summary_.num_parameters = num_parameters;
  summary_.redundancy = num_residuals - num_parameters;
  summary_.sum_of_redundancy_numbers = 0.0;
  if (analysis != nullptr && analysis->ok) {
    for (const Observation& obs : observations_) {
      if (obs.residual_block == nullptr || !obs.has_redundancy) continue;
      const int n = obs.group == ObservationGroup::PRIOR
                        ? static_cast<int>(obs.prior_weight.size())
                        : std::min(obs.size, 3);
      for (int i = 0; i < n && i < 3; ++i) {
        if (obs.group == ObservationGroup::PRIOR && !(obs.prior_weight[i] > 0))
          continue;
        summary_.sum_of_redundancy_numbers += obs.redundancy[i];
      }
    }
  }
  summary_.sigma0 =
      summary_.redundancy > 0
          ? std::sqrt(2.0 * last_final_cost_ / summary_.redundancy)
          : 0.0;
  summary_.sigma0_um = summary_.sigma0 * summary_.image_sigma_um;
  summary_.num_tie_points = 0;
  summary_.num_control_points = 0;
  for (const PointBlock& point : points_) {
    if (!point.active) continue;
    if (point.kind == AdjustedPointKind::CONTROL) {
      ++summary_.num_control_points;
    } else {
      ++summary_.num_tie_points;
    }
  }

  // Residual statistics per group.
  const ObservationGroup kGroups[] = {ObservationGroup::TIE_IMAGE,
                                      ObservationGroup::CONTROL_IMAGE,
                                      ObservationGroup::GCP,
                                      ObservationGroup::GNSS,
                                      ObservationGroup::IMU,
                                      ObservationGroup::PRIOR};
  for (ObservationGroup group : kGroups) {
    ResidualGroupStatistics stats;
    stats.group = group;
    const int n = group == ObservationGroup::TIE_IMAGE ||
                          group == ObservationGroup::CONTROL_IMAGE
                      ? 2
                      : 3;
    stats.rms = Eigen::VectorXd::Zero(n);
    double sum_normalized = 0.0;
    double sum_weighted = 0.0;  // v'Pv of the components with redundancy
    int count_components = 0;
    bool any = false;
    for (const Observation& obs : observations_) {
      if (obs.group != group) continue;
      any = true;
      if (obs.residual_block == nullptr) continue;
      ++stats.num_observations;
      for (int i = 0; i < std::min(obs.size, n); ++i) {
        double v = obs.whitened[i];
        sum_normalized += v * v;
        ++count_components;
        if (obs.has_redundancy) {
          stats.redundancy += obs.redundancy[i];
          sum_weighted += v * v;
        }
        if (group == ObservationGroup::PRIOR) {
          stats.rms[i] += v * v;
          continue;
        }
        v *= obs.sigma[i];
        if (n == 2) v *= 1e3;  // mm -> um
        if (group == ObservationGroup::IMU) v = RadToMgon(v);
        stats.rms[i] += v * v;
      }
    }
    if (!any) continue;
    for (const RejectedObservation& r : summary_.rejected) {
      if (r.group == group) ++stats.num_rejected;
    }
    if (stats.num_observations > 0) {
      stats.rms = (stats.rms / stats.num_observations).cwiseSqrt();
      stats.rms_normalized = std::sqrt(sum_normalized / count_components);
    }
    if (stats.redundancy > 0.5)
      stats.sigma0 = std::sqrt(sum_weighted / stats.redundancy);
    stats.unit = n == 2                             ? "um"
                 : group == ObservationGroup::IMU   ? "mgon"
                 : group == ObservationGroup::PRIOR ? "sigma"
                                                    : "m";
    summary_.groups.push_back(stats);
  }
  // sigma0 in image space: the a-posteriori sigma of a tie image coordinate,
  // the tie group's sigma0 times the tie sigma it was weighted with (the
  // stated image sigma, or its variance-component estimate); without tie
  // redundancy, sigma0 times the image sigma.
  for (const ResidualGroupStatistics& g : summary_.groups) {
    if (g.group == ObservationGroup::TIE_IMAGE && g.sigma0 > 0)
      summary_.sigma0_um = g.sigma0 * summary_.tie_sigma_um;
  }

  // Tie-point residuals in pixels.
  double sum_px2 = 0.0;
  int num_px = 0;
  for (const Observation& obs : observations_) {
    if (obs.group != ObservationGroup::TIE_IMAGE ||
        obs.residual_block == nullptr) {
      continue;
    }
    const double pitch_mm =
        cameras_[images_[obs.image].camera].certificate.pixel_pitch_mm;
    for (int i = 0; i < 2; ++i) {
      const double v_px = obs.whitened[i] * obs.sigma[i] / pitch_mm;
      sum_px2 += v_px * v_px;
      ++num_px;
    }
  }
  summary_.tie_rms_px = num_px > 0 ? std::sqrt(sum_px2 / num_px) : 0.0;

  // GNSS and IMU residuals per image (v = whitened residual times sigma).
  std::map<ImageId, ImageGnssImuResiduals> per_image;
  for (const Observation& obs : observations_) {
    if ((obs.group != ObservationGroup::GNSS &&
         obs.group != ObservationGroup::IMU) ||
        obs.image < 0) {
      continue;
    }
    const Image& image = *images_[obs.image].image;
    ImageGnssImuResiduals& r = per_image[image.image_id];
    r.image_id = image.image_id;
    r.image = image.name;
    r.strip_id = image.strip_id;
    if (obs.residual_block == nullptr) continue;
    const Eigen::Vector3d v = obs.whitened.cwiseProduct(obs.sigma);
    if (obs.group == ObservationGroup::GNSS) {
      r.gnss_m = v;
      if (obs.has_redundancy) r.gnss_normalized = obs.normalized;
    } else {
      r.imu_rad = v;
      if (obs.has_redundancy) r.imu_normalized = obs.normalized;
    }
  }
  summary_.image_residuals.clear();
  for (const auto& [id, r] : per_image) summary_.image_residuals.push_back(r);

  // Scale of the covariance.
  const double scale =
      options_.scale_covariance_by_sigma0 && summary_.sigma0 > 0
          ? summary_.sigma0 * summary_.sigma0
          : 1.0;
  const bool have_q = analysis != nullptr && analysis->ok;
  summary_.covariance_computed = have_q;
  auto q_block = [&](const double* block_a,
                     const double* block_b) -> std::optional<Eigen::MatrixXd> {
    if (!have_q) return std::nullopt;
    const auto a = analysis->column_of_block.find(block_a);
    const auto b = analysis->column_of_block.find(block_b);
    if (a == analysis->column_of_block.end() ||
        b == analysis->column_of_block.end()) {
      return std::nullopt;
    }
    const ColumnBlock& ca = analysis->columns[a->second];
    const ColumnBlock& cb = analysis->columns[b->second];
    return Eigen::MatrixXd(
        scale * analysis->q.Block(ca.offset, ca.size, cb.offset, cb.size));
  };

  // Calibration parameters: (name, unit, value, a priori, block, component,
  // jacobian row over the block's tangent).
  struct CalEntry {
    CalibrationParameterEstimate estimate;
    const double* block = nullptr;
    Eigen::VectorXd jacobian;  // over the block's tangent
  };
  std::vector<CalEntry> entries;
  const Eigen::Matrix3d mounting = RotationFromEigenQuaternion(mounting_);
  const Eigen::Matrix3d nominal = project_.nominal_body_from_camera;
  const Eigen::Vector3d boresight = BoresightFromMounting(nominal, mounting);
  const Eigen::Matrix3d boresight_jacobian =
      AngleJacobian(RotationManifoldOf(problem_.get(), mounting_),
                    mounting_,
                    [&nominal](const Eigen::Matrix3d& r) {
                      return BoresightFromMounting(nominal, r);
                    });
  auto add_entry = [&](const std::string& name,
                       const std::string& unit,
                       double value,
                       double a_priori,
                       const double* block,
                       const Eigen::VectorXd& jacobian) {
    CalEntry entry;
    entry.estimate.name = name;
    entry.estimate.unit = unit;
    entry.estimate.value = value;
    entry.estimate.a_priori = a_priori;
    entry.block = block;
    entry.jacobian = jacobian;
    entries.push_back(entry);
  };
  auto unit_row = [](int size, int index) {
    Eigen::VectorXd row = Eigen::VectorXd::Zero(size);
    row[index] = 1.0;
    return row;
  };
  const SystemCalibration& prior = project_.calibration;
  for (int i = 0; i < 3; ++i) {
    add_entry(std::string("boresight_") + kRpy[i],
              "rad",
              boresight[i],
              prior.boresight_rpy_rad[i],
              mounting_,
              boresight_jacobian.row(i).transpose());
  }
  for (int i = 0; i < 3; ++i) {
    add_entry(std::string("gnss_shift_") + kXyz[i],
              "m",
              gnss_shift_[i],
              prior.gnss_shift_m[i],
              gnss_shift_,
              unit_row(3, i));
  }
  for (int i = 0; i < 3; ++i) {
    add_entry(std::string("lever_arm_") + kXyz[i],
              "m",
              lever_arm_[i],
              prior.lever_arm_correction_m[i],
              lever_arm_,
              unit_row(3, i));
  }
  add_entry("time_offset",
            "s",
            time_offset_[0],
            prior.time_offset_s,
            time_offset_,
            unit_row(1, 0));
  for (const CameraBlock& camera : cameras_) {
    int tangent = 0;
    const int tangent_size =
        kNumCameraParams - static_cast<int>(camera.constant_indices.size());
    const Eigen::Matrix<double, kNumCameraParams, 1> prior_correction =
        prior.InteriorCorrection(camera.id);
    for (int i = 0; i < kNumCameraParams; ++i) {
      std::string name = CameraParamName(i);
      if (i <= kParamY0) name = "d" + name;
      const bool fixed = std::binary_search(
          camera.constant_indices.begin(), camera.constant_indices.end(), i);
      const std::string unit = i <= kParamY0 ? "mm" : "";
      add_entry(name + camera.suffix,
                unit,
                camera.params[i] - camera.certificate.Params()[i],
                prior_correction[i],
                fixed ? nullptr : camera.params,
                fixed ? Eigen::VectorXd() : unit_row(tangent_size, tangent));
      if (!fixed) ++tangent;
    }
  }
  const bool strips_estimated = config_.strip_gnss_shift.IsEstimated() ||
                                config_.strip_gnss_drift.IsEstimated() ||
                                config_.strip_attitude_shift.IsEstimated() ||
                                config_.strip_attitude_drift.IsEstimated();
  if (strips_estimated) {
    for (const StripBlock& strip : strips_) {
      const std::string s = "strip" + std::to_string(strip.id) + ".";
      for (int i = 0; i < 3; ++i) {
        add_entry(s + "gnss_shift_" + kXyz[i],
                  "m",
                  strip.gnss_shift[i],
                  strip.a_priori.gnss_shift_m[i],
                  strip.gnss_shift,
                  unit_row(3, i));
        add_entry(s + "gnss_drift_" + kXyz[i],
                  "m/s",
                  strip.gnss_drift[i],
                  strip.a_priori.gnss_drift_m_per_s[i],
                  strip.gnss_drift,
                  unit_row(3, i));
        add_entry(s + "attitude_shift_" + kRpy[i],
                  "rad",
                  strip.attitude_shift[i],
                  strip.a_priori.attitude_shift_rad[i],
                  strip.attitude_shift,
                  unit_row(3, i));
        add_entry(s + "attitude_drift_" + kRpy[i],
                  "rad/s",
                  strip.attitude_drift[i],
                  strip.a_priori.attitude_drift_rad_per_s[i],
                  strip.attitude_drift,
                  unit_row(3, i));
      }
    }
  }
  // Covariance of the estimated entries.
  std::vector<int> estimated;
  for (size_t k = 0; k < entries.size(); ++k) {
    if (entries[k].block != nullptr && have_q &&
        analysis->column_of_block.count(entries[k].block)) {
      estimated.push_back(static_cast<int>(k));
    }
  }
  const int ne = static_cast<int>(estimated.size());
  Eigen::MatrixXd cal_cov = Eigen::MatrixXd::Zero(ne, ne);
  for (int a = 0; a < ne; ++a) {
    for (int b = 0; b < ne; ++b) {
      const CalEntry& ea = entries[estimated[a]];
      const CalEntry& eb = entries[estimated[b]];
      const auto q = q_block(ea.block, eb.block);
      cal_cov(a, b) = ea.jacobian.dot(*q * eb.jacobian);
    }
  }
  summary_.calibration.clear();
  for (CalEntry& entry : entries)
    summary_.calibration.push_back(entry.estimate);
  summary_.calibration_correlation_names.clear();
  summary_.calibration_correlation = Eigen::MatrixXd::Identity(ne, ne);
  for (int a = 0; a < ne; ++a) {
    summary_.calibration[estimated[a]].sigma =
        std::sqrt(std::max(0.0, cal_cov(a, a)));
    summary_.calibration_correlation_names.push_back(
        entries[estimated[a]].estimate.name);
  }
  for (int a = 0; a < ne; ++a) {
    for (int b = 0; b < ne; ++b) {
      const double denom = std::sqrt(cal_cov(a, a) * cal_cov(b, b));
      summary_.calibration_correlation(a, b) =
          denom > 0 ? cal_cov(a, b) / denom : (a == b ? 1.0 : 0.0);
    }
  }
  for (int a = 0; a < ne; ++a) {
    for (int b = a + 1; b < ne; ++b) {
      const double rho = summary_.calibration_correlation(a, b);
      if (std::abs(rho) > options_.max_correlation) {
        Degenerate(summary_.calibration_correlation_names[a] + " vs " +
                   summary_.calibration_correlation_names[b] +
                   ": rho = " + FormatDouble(rho, 3) + " (not separable)");
      }
    }
  }

  if (result == nullptr) return;
  // The adjusted block.
  result->calibration = project_.calibration;
  result->calibration.boresight_rpy_rad = boresight;
  for (int i = 0; i < 3; ++i) {
    result->calibration.gnss_shift_m[i] = gnss_shift_[i];
    result->calibration.lever_arm_correction_m[i] = lever_arm_[i];
  }
  result->calibration.time_offset_s = time_offset_[0];
  result->cameras.clear();
  for (const CameraBlock& camera : cameras_) {
    Eigen::Matrix<double, kNumCameraParams, 1> params;
    for (int i = 0; i < kNumCameraParams; ++i) params[i] = camera.params[i];
    Camera adjusted = camera.certificate;
    adjusted.SetParams(params);
    result->cameras[camera.id] = adjusted;
    const Eigen::Matrix<double, kNumCameraParams, 1> correction =
        params - camera.certificate.Params();
    if (correction.cwiseAbs().maxCoeff() > 0.0 ||
        result->calibration.interior_corrections.count(camera.id)) {
      result->calibration.interior_corrections[camera.id] = correction;
    }
  }
  if (strips_estimated) {
    for (const StripBlock& strip : strips_) {
      StripSystematics& s = result->calibration.strips[strip.id];
      s.t0_s = strip.t0_s;
      s.gnss_shift_m = Eigen::Map<const Eigen::Vector3d>(strip.gnss_shift);
      s.gnss_drift_m_per_s =
          Eigen::Map<const Eigen::Vector3d>(strip.gnss_drift);
      s.attitude_shift_rad =
          Eigen::Map<const Eigen::Vector3d>(strip.attitude_shift);
      s.attitude_drift_rad_per_s =
          Eigen::Map<const Eigen::Vector3d>(strip.attitude_drift);
    }
  }
  std::vector<int> image_points(images_.size(), 0);
  for (const Observation& obs : observations_) {
    if ((obs.group == ObservationGroup::TIE_IMAGE ||
         obs.group == ObservationGroup::CONTROL_IMAGE) &&
        obs.residual_block != nullptr) {
      ++image_points[obs.image];
    }
  }
  std::vector<std::string> weak_images;
  result->images.clear();
  for (const ImageBlock& image : images_) {
    AdjustedImage adjusted;
    adjusted.num_image_points = image_points[&image - images_.data()];
    if (adjusted.num_image_points < kMinImagePointsForOrientation)
      weak_images.push_back(image.image->name);
    adjusted.image_id = image.image->image_id;
    adjusted.eo.center_in_mapping =
        Eigen::Map<const Eigen::Vector3d>(image.center);
    adjusted.eo.mapping_from_camera =
        RotationFromEigenQuaternion(image.rotation);
    const auto qc = q_block(image.center, image.center);
    const auto qr = q_block(image.rotation, image.rotation);
    if (qc && qr) {
      const Eigen::Matrix3d jr = AngleJacobian(
          RotationManifoldOf(problem_.get(), image.rotation),
          image.rotation,
          [](const Eigen::Matrix3d& r) { return OpkFromRotation(r); });
      const Eigen::Matrix3d opk_cov =
          jr * Eigen::Matrix3d(*qr) * jr.transpose();
      Eigen::Matrix<double, 6, 1> sigma;
      for (int i = 0; i < 3; ++i) {
        sigma[i] = std::sqrt(std::max(0.0, (*qc)(i, i)));
        sigma[3 + i] = std::sqrt(std::max(0.0, opk_cov(i, i)));
      }
      adjusted.sigma = sigma;
    } else if (image.constant && have_q) {
      adjusted.sigma = Eigen::Matrix<double, 6, 1>::Zero();
    }
    if (ReadoutOf(image) > 0.0) {
      adjusted.shutter_rate_rad_s =
          Eigen::Map<const Eigen::Vector3d>(image.rate);
      summary_.shutter_rates_rad_s[image.image->name] =
          *adjusted.shutter_rate_rad_s;
    }
    result->images.push_back(adjusted);
  }
  if (!summary_.shutter_rates_rad_s.empty()) {
    // One line on the rolling shutter: the rates the images needed.
    double sum2 = 0.0, largest = 0.0, readout = 0.0;
    std::string largest_name;
    for (const auto& [name, rate] : summary_.shutter_rates_rad_s) {
      sum2 += rate.squaredNorm();
      if (rate.norm() >= largest) {
        largest = rate.norm();
        largest_name = name;
      }
    }
    for (const CameraBlock& camera : cameras_)
      readout = std::max(readout, camera.certificate.rolling_shutter_readout_s);
    const double n = static_cast<double>(summary_.shutter_rates_rad_s.size());
    std::ostringstream note;
    note << "rolling shutter: readout " << FormatDouble(readout * 1e3, 1)
         << " ms, " << summary_.shutter_rates_rad_s.size()
         << " images, angular rate during the readout "
         << (config_.rolling_shutter.IsEstimated() ? "estimated" : "held at 0")
         << ": RMS " << FormatDouble(RadToDeg(std::sqrt(sum2 / n)), 1)
         << " deg/s, largest " << FormatDouble(RadToDeg(largest), 1)
         << " deg/s (" << largest_name << ")";
    summary_.notes.push_back(note.str());
  }
  if (!weak_images.empty()) {
    std::string names;
    for (size_t i = 0; i < weak_images.size() && i < 5; ++i)
      names += (i ? ", " : "") + weak_images[i];
    if (weak_images.size() > 5) names += ", ...";
    summary_.warnings.push_back(
        std::to_string(weak_images.size()) + " of " +
        std::to_string(images_.size()) + " images have fewer than " +
        std::to_string(kMinImagePointsForOrientation) +
        " image points in the adjustment (" + names +
        "): not tied into the block, their orientation rests on GNSS/IMU "
        "alone");
    LOG(WARNING) << "adjustment: " << summary_.warnings.back();
  }
  result->points.clear();
  for (size_t p = 0; p < points_.size(); ++p) {
    const PointBlock& point = points_[p];
    if (!point.active) continue;
    AdjustedPoint adjusted;
    adjusted.kind = point.kind;
    adjusted.point_id = point.id;
    adjusted.name = point.name;
    adjusted.position_in_mapping = Eigen::Map<const Eigen::Vector3d>(point.xyz);
    adjusted.num_rays = point.num_rays;
    if (p < point_covariance_valid_.size() && point_covariance_valid_[p]) {
      adjusted.covariance = scale * point_covariances_[p];
    }
    result->points.push_back(adjusted);
  }
  // Check points: intersected with the final parameters (the analysis
  // intersected them already when it ran).
  if (!have_q) IntersectCheckPoints();
  result->check_points.clear();
  for (const CheckPointBlock& check : check_points_) {
    if (!check.intersected) continue;
    CheckPointPrediction prediction;
    prediction.point_id = check.ground->point_id;
    prediction.name = check.ground->name;
    prediction.position_in_mapping = check.xyz;
    prediction.num_rays = static_cast<int>(check.rays.size());
    if (have_q && check.covariance_valid)
      prediction.covariance = scale * check.covariance;
    result->check_points.push_back(prediction);
  }
}

BundleAdjustmentSummary Adjustment::Run(
    const std::vector<ImageMeasurement>& tie_measurements,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations,
    BundleAdjustmentResult* result) {
  const auto start = Clock::now();
  if (!Setup(tie_measurements, initial_orientations)) return summary_;
  VLOG(1) << "adjustment: set-up in " << FormatDouble(SecondsSince(start))
          << " s";
  if (!HasDatum()) {
    summary_.message =
        "no datum: the block has no GNSS positions and fewer than three "
        "control points";
    summary_.degeneracies.push_back(summary_.message);
    return summary_;
  }
  int num_gcps = 0;
  for (const Observation& obs : observations_) {
    if (obs.group == ObservationGroup::GCP) ++num_gcps;
  }
  if (config_.gnss_shift.mode == ParameterMode::FREE && num_gcps == 0) {
    Degenerate(
        "gnss_shift is free but there are no control points: the shift is "
        "not separable from the block position");
  }
  if (config_.time_offset.IsEstimated()) {
    bool moving = false;
    for (const ImageBlock& image : images_) moving |= image.velocity.norm() > 0;
    if (!moving) Degenerate("time_offset is free but no image has a velocity");
  }
  if (options_.strict && !summary_.degeneracies.empty()) {
    summary_.message = "degenerate (strict): " + summary_.degeneracies.front();
    summary_.total_time_s = SecondsSince(start);
    return summary_;
  }

  // Initial values.
  if (options_.boresight_yaw_search && config_.boresight.IsEstimated() &&
      config_.use_imu) {
    const auto search_start = Clock::now();
    SearchBoresightYaw();
    VLOG(1) << "adjustment: boresight yaw search in "
            << FormatDouble(SecondsSince(search_start)) << " s";
  }
  const auto init_start = Clock::now();
  InitializeOrientations();
  InitializePoints();
  UpdatePointActivity();
  VLOG(1) << "adjustment: initial orientations and points in "
          << FormatDouble(SecondsSince(init_start)) << " s";

  // Robust pass, rejection, plain pass.
  bool has_ties = false;
  for (const Observation& obs : observations_) {
    has_ties |= obs.group == ObservationGroup::TIE_IMAGE;
  }
  if (has_ties && options_.tie_point_loss != LossType::TRIVIAL) {
    // A plain pass first: from direct georeferencing every residual is large
    // and a redescending loss started there can settle a point on its
    // blunder (all other rays down-weighted); from the least-squares
    // solution the robust pass only has the blunders to down-weight.
    if (!SolvePass(false, "initial least squares", true)) return summary_;
    if (!SolvePass(true, "robust", true)) return summary_;
    RejectTieOutliers();
  }
  if (!SolvePass(false, "least squares")) return summary_;

  // Variance component of the tie points (their sigma re-estimated).
  summary_.tie_sigma_um = summary_.image_sigma_um;
  const bool estimate_components =
      (has_ties && options_.estimate_tie_point_sigma) ||
      options_.estimate_gnss_imu_sigmas;
  if (estimate_components && !EstimateVarianceComponents()) {
    return summary_;
  }

  // Data snooping; the analysis of the last round is the final one.
  NormalAnalysis analysis;
  bool analysed = false;
  const bool want_analysis =
      options_.compute_covariance || options_.data_snooping;
  const auto covariance_start = Clock::now();
  double covariance_time = 0.0;
  if (options_.data_snooping) {
    for (int round = 1; round <= options_.max_snooping_iterations; ++round) {
      // Degeneracy messages of the intermediate rounds are not kept.
      const auto degeneracies = summary_.degeneracies;
      const auto warnings = summary_.warnings;
      analysis = NormalAnalysis();
      const auto t0 = Clock::now();
      analysed = AnalyseNormals(&analysis, options_.compute_point_covariance);
      covariance_time += SecondsSince(t0);
      if (!analysed) break;
      const int rejected = SnoopingRound(round);
      if (rejected == 0) break;
      summary_.degeneracies = degeneracies;
      summary_.warnings = warnings;
      analysed = false;
      if (!SolvePass(false, "snooping round " + std::to_string(round))) {
        return summary_;
      }
    }
  }
  // The tie sigma again on the cleaned block (snooping removes the tails).
  if (estimate_components) {
    const int passes = summary_.num_passes;
    if (!EstimateVarianceComponents()) return summary_;
    if (summary_.num_passes != passes) analysed = false;
  }
  if (!analysed && want_analysis) {
    analysis = NormalAnalysis();
    const auto t0 = Clock::now();
    analysed = AnalyseNormals(&analysis, options_.compute_point_covariance);
    covariance_time += SecondsSince(t0);
  }
  (void)covariance_start;
  summary_.covariance_time_s = covariance_time;
  const auto finish_start = Clock::now();
  Finish(analysed && options_.compute_covariance ? &analysis : nullptr, result);
  VLOG(1) << "adjustment: results in "
          << FormatDouble(SecondsSince(finish_start)) << " s";
  summary_.success = last_pass_converged_;
  if (!last_pass_converged_) {
    summary_.message = "the solver did not converge";
  }
  if (options_.strict && !summary_.degeneracies.empty()) {
    summary_.success = false;
    summary_.message = "degenerate (strict): " + summary_.degeneracies.front();
  }
  summary_.total_time_s = SecondsSince(start);
  return summary_;
}

}  // namespace

std::string BundleAdjustmentSummary::BriefReport() const {
  std::ostringstream s;
  s << "Bundle adjustment: " << (success ? "success" : "FAILURE");
  if (!message.empty()) s << " (" << message << ")";
  s << "\n  images " << num_images << ", tie points " << num_tie_points
    << ", control points " << num_control_points << ", dropped points "
    << num_dropped_points << "\n  observations " << num_residuals
    << ", parameters " << num_parameters << ", redundancy " << redundancy
    << "\n  sigma0 " << FormatDouble(sigma0_um, 2) << " um ("
    << FormatDouble(sigma0, 3) << " x " << FormatDouble(image_sigma_um, 2)
    << " um), tie-point RMS " << FormatDouble(tie_rms_px, 3)
    << " px\n  tie sigma " << FormatDouble(tie_sigma_um, 2) << " um"
    << (num_variance_component_iterations > 0
            ? " (variance component, " +
                  std::to_string(num_variance_component_iterations) +
                  " iterations)"
            : std::string());
  if (gnss_sigma_factor != 1.0 || imu_sigma_factor != 1.0) {
    s << "\n  GNSS sigma x " << FormatDouble(gnss_sigma_factor, 2)
      << ", IMU sigma x " << FormatDouble(imu_sigma_factor, 2)
      << " (variance components of the priors)";
  }
  s << "\n  passes " << num_passes << ", iterations " << num_iterations
    << ", solve " << FormatDouble(solve_time_s, 2) << " s, covariance "
    << FormatDouble(covariance_time_s, 2) << " s, total "
    << FormatDouble(total_time_s, 2) << " s\n";
  for (const ResidualGroupStatistics& g : groups) {
    s << "  residuals " << ObservationGroupName(g.group) << ": "
      << g.num_observations << " obs, " << g.num_rejected << " rejected, RMS";
    for (int i = 0; i < g.rms.size(); ++i)
      s << " " << FormatDouble(g.rms[i], 4);
    s << " " << g.unit << " (normalised " << FormatDouble(g.rms_normalized, 3)
      << ")\n";
  }
  // The image with the largest GNSS residual, and the largest IMU one.
  const ImageGnssImuResiduals *worst_gnss = nullptr, *worst_imu = nullptr;
  for (const ImageGnssImuResiduals& r : image_residuals) {
    if (r.gnss_m && (worst_gnss == nullptr ||
                     r.gnss_m->norm() > worst_gnss->gnss_m->norm())) {
      worst_gnss = &r;
    }
    if (r.imu_rad && (worst_imu == nullptr ||
                      r.imu_rad->norm() > worst_imu->imu_rad->norm())) {
      worst_imu = &r;
    }
  }
  if (worst_gnss != nullptr) {
    s << "  largest GNSS residual: " << worst_gnss->image << " "
      << FormatDouble(worst_gnss->gnss_m->x(), 3) << " "
      << FormatDouble(worst_gnss->gnss_m->y(), 3) << " "
      << FormatDouble(worst_gnss->gnss_m->z(), 3) << " m (|v| "
      << FormatDouble(worst_gnss->gnss_m->norm(), 3) << " m)\n";
  }
  if (worst_imu != nullptr) {
    s << "  largest IMU residual: " << worst_imu->image << " "
      << FormatDouble(RadToMgon(worst_imu->imu_rad->x()), 1) << " "
      << FormatDouble(RadToMgon(worst_imu->imu_rad->y()), 1) << " "
      << FormatDouble(RadToMgon(worst_imu->imu_rad->z()), 1) << " mgon\n";
  }
  for (const std::string& note : notes) s << "  " << note << "\n";
  for (const CalibrationParameterEstimate& c : calibration) {
    if (c.sigma <= 0.0) continue;
    double value = c.value, sigma = c.sigma;
    std::string unit = c.unit;
    if (unit == "rad") {
      value = RadToGon(value);
      sigma = RadToMgon(sigma);
      s << "  " << c.name << " = " << FormatDouble(value, 5) << " gon +- "
        << FormatDouble(sigma, 2) << " mgon\n";
      continue;
    }
    if (unit == "mm") {
      s << "  " << c.name << " = " << FormatDouble(value * 1e3, 2) << " um +- "
        << FormatDouble(sigma * 1e3, 2) << " um\n";
      continue;
    }
    s << "  " << c.name << " = " << value << " " << unit << " +- " << sigma
      << " " << unit << "\n";
  }
  // DESIGN.md section 3: a time offset is nearly indistinguishable from a
  // principal-point shift in flight direction; show their correlation.
  const auto index_of = [&](const std::string& name) {
    for (size_t i = 0; i < calibration_correlation_names.size(); ++i) {
      if (calibration_correlation_names[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int dt = index_of("time_offset");
  if (dt >= 0) {
    for (const char* pp : {"dx0", "dy0"}) {
      const int k = index_of(pp);
      if (k >= 0) {
        s << "  correlation time_offset vs " << pp << ": "
          << FormatDouble(calibration_correlation(dt, k), 3) << "\n";
      }
    }
  }
  for (const std::string& d : degeneracies) s << "  DEGENERACY: " << d << "\n";
  for (const std::string& w : warnings) {
    if (std::find(degeneracies.begin(), degeneracies.end(), w) ==
        degeneracies.end()) {
      s << "  warning: " << w << "\n";
    }
  }
  s << "  rejected observations: " << rejected.size() << "\n";
  for (const RejectedObservation& r : rejected) {
    if (r.group == ObservationGroup::TIE_IMAGE) continue;
    s << "    " << ObservationGroupName(r.group) << " " << r.image << " "
      << r.point << " component " << r.component
      << ": w = " << FormatDouble(r.normalized_residual, 2)
      << ", r = " << FormatDouble(r.redundancy_number, 3) << " (" << r.stage
      << ")\n";
  }
  return s.str();
}

BundleAdjuster::BundleAdjuster(const BundleAdjustmentOptions& options,
                               const BundleAdjustmentConfig& config)
    : options_(options), config_(config) {
  THROW_CHECK(options_.Check());
}

BundleAdjustmentSummary BundleAdjuster::Solve(
    const Project& project,
    const std::vector<ImageMeasurement>& tie_measurements,
    BundleAdjustmentResult* result,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations) const {
  std::vector<std::string> notes;
  const BundleAdjustmentConfig config = config_.ResolveAuto(project, &notes);
  for (const std::string& note : notes) LOG(INFO) << "adjustment: " << note;
  Adjustment adjustment(options_, config, project);
  BundleAdjustmentSummary summary =
      adjustment.Run(tie_measurements, initial_orientations, result);
  summary.notes.insert(summary.notes.begin(), notes.begin(), notes.end());
  return summary;
}

}  // namespace aat

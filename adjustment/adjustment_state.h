// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The state of one integrated bundle adjustment (BundleAdjuster::Solve), for
// the steps that work on it (internal: not part of the public API):
//   adjustment_setup.h    the state built from the project: parameter blocks
//                         at their a-priori values, the observations with
//                         their sigma, the priors of the calibration groups;
//   initial_values.h      datum check, boresight-yaw search, initial EOs and
//                         object points, forward intersection of check points;
//   adjustment_problem.h  the Ceres problem of the active observations, the
//                         solver passes, residuals, rejection after the
//                         robust pass;
//   normal_analysis.h     the reduced normal matrix, its inverse, redundancy
//                         numbers, point and check-point covariances;
//   blunder_detection.h   data snooping and variance components;
//   adjustment_result.h   the summary and the adjusted block.
// Input observations (Observation) are set once by the set-up; what a pass
// changes is kept apart in each Observation's `pass` (ObservationPass) and in
// the parameter blocks.

#include "adjustment/bundle_adjuster.h"
#include "adjustment/cost_functors.h"
#include "adjustment/reduced_normals.h"
#include "core/camera.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/scene.h"
#include "core/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace aat {
namespace internal {

// Fixed-point text of `value` with `precision` decimals.
std::string FormatDouble(double value, int precision = 3);

// The manifold of a rotation block in `problem`; the one the problem would
// get (EigenQuaternionManifold) when the block is not in it.
const ceres::Manifold& RotationManifoldOf(const ceres::Problem* problem,
                                          const double* block);

inline const char* const kXyz[3] = {"x", "y", "z"};
inline const char* const kRpy[3] = {"roll", "pitch", "yaw"};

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

// What the passes make of an observation: the only part of an Observation
// that changes after BuildState (adjustment_problem.h, normal_analysis.h,
// blunder_detection.h write it; the result reads it).
struct ObservationPass {
  // In the problem; cleared by the rejection after the robust pass and by
  // data snooping.
  bool active = true;
  // The input sigma times the variance components estimated so far.
  Eigen::Vector3d sigma = Eigen::Vector3d::Ones();
  ceres::ResidualBlockId residual_block = nullptr;  // null: not in the problem
  Eigen::Vector3d whitened = Eigen::Vector3d::Zero();    // v / sigma
  Eigen::Vector3d redundancy = Eigen::Vector3d::Zero();  // r_i
  Eigen::Vector3d normalized = Eigen::Vector3d::Zero();  // w_i = v / sigma_v
  bool has_redundancy = false;  // redundancy and normalized computed
};

// One observation of the adjustment. Everything but `pass` is input, set
// once by BuildState (adjustment_setup.h) and read-only after it.
struct Observation {
  ObservationGroup group = ObservationGroup::TIE_IMAGE;
  int image = -1;
  int point = -1;
  int size = 0;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Ones();  // a priori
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

  ObservationPass pass;
};

// Columns of the reduced normal matrix analysis.
struct ColumnBlock {
  double* block = nullptr;
  int offset = 0;  // first column among the non-point columns
  int size = 0;    // tangent size
};

// The whitened Jacobian rows of one observation with the object points
// eliminated, g = j_c - j_p N_pp^-1 N_pc over the columns it touches: with
// them, H_ac = g_a Q g_c^T (+ j_p,a N_pp^-1 j_p,c^T when both see the same
// point) is the entry of the hat matrix J N^-1 J^T of two observations.
struct ObservationRows {
  std::vector<int> columns;    // non-point scalar columns of g
  Eigen::MatrixXd g;           // rows x columns.size()
  int point = -1;              // the eliminated point it sees (-1: none)
  Eigen::MatrixXd jp;          // rows x 3
  Eigen::MatrixXd jp_npp_inv;  // rows x 3: j_p N_pp^-1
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
  // The sparse factorisation of the inversion (null: q is dense, or the
  // analysis is not for several-per-round snooping) and its scale: S^-1 b =
  // D (D S D)^-1 D b (SolveReduced).
  std::shared_ptr<const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>,
                                             Eigen::Lower,
                                             Eigen::AMDOrdering<int>>>
      factor;
  Eigen::VectorXd factor_scale;
  // Rows of the data-snooping candidates (GCP, GNSS, IMU, GCP-image
  // observations whose |w| exceeds options.snooping_threshold), by
  // observation index; filled with options.snoop_several_per_round.
  std::unordered_map<int, ObservationRows> candidate_rows;
};

// S^-1 b for b with num_other_columns rows (unscaled, as q).
Eigen::MatrixXd SolveReduced(const NormalAnalysis& analysis,
                             const Eigen::MatrixXd& b);

// The orientation of `image` when the row of image point xy_mm was exposed
// (cost_functors.h RollingShutterReprojectionCostFunctor); its mid-exposure
// orientation for a global shutter.
ExteriorOrientation OrientationAtRow(const ImageBlock& image,
                                     const Camera& camera,
                                     const Eigen::Vector2d& xy_mm);

struct AdjustmentState {
  AdjustmentState(const BundleAdjustmentOptions& options,
                  const BundleAdjustmentConfig& config,
                  const Project& project)
      : options(options), config(config), project(project) {}

  // "image name" of an observation ("" for none).
  std::string ObservationImage(const Observation& obs) const;
  // "tie 17", a ground point's name, or a prior's label.
  std::string ObservationPoint(const Observation& obs) const;
  // Records an undeterminable parameter or configuration (a degeneracy and a
  // warning) and logs it.
  void Degenerate(const std::string& message);
  // In the current problem and not held constant.
  bool IsEstimatedBlock(const double* block) const;
  // The readout time of the image's camera, s (0: global shutter).
  double ReadoutOf(const ImageBlock& image) const {
    return cameras[image.camera].certificate.rolling_shutter_readout_s;
  }

  const BundleAdjustmentOptions& options;
  const BundleAdjustmentConfig& config;  // resolved: no group is AUTO
  const Project& project;
  BundleAdjustmentSummary summary;

  SystemCalibration calibration;  // a-priori (after the yaw search)
  std::vector<CameraBlock> cameras;
  std::map<CameraId, int> camera_index;
  std::vector<StripBlock> strips;
  std::map<StripId, int> strip_index;
  std::vector<ImageBlock> images;
  std::vector<PointBlock> points;
  std::vector<Observation> observations;
  std::vector<CheckPointBlock> check_points;
  double mounting[4] = {0, 0, 0, 1};
  double lever_arm[3] = {};
  double gnss_shift[3] = {};
  double time_offset[1] = {};
  std::unordered_set<const double*> point_blocks;
  std::unique_ptr<ceres::Problem> problem;
  double image_sigma_mm = 0.006;
  double last_final_cost = 0.0;
  bool last_pass_converged = false;
  std::vector<Eigen::Matrix3d> point_covariances;  // by point, if computed
  // One byte per point, not std::vector<bool>: the normal analysis sets the
  // flags from several threads, and vector<bool> packs neighbours into one
  // word (a data race that lost flags: SparseInverseEqualsDenseInverse
  // failed in half of its runs).
  std::vector<unsigned char> point_covariance_valid;
};

}  // namespace internal
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Cost functors of the integrated sensor orientation (DESIGN.md section 3,
// seed eqs. 1-5). One measurement, one functor; each residual is whitened by
// the observation's standard deviation, so a residual component of 1 is one
// sigma. Residuals are "predicted minus observed".
//
// Parameter blocks shared by the functors (all in the mapping frame `m`):
//   intrinsics[8]   camera parameters in CameraParam order (core/camera.h):
//                   c, x0, y0 (mm), k1, k2, k3, p1, p2 (dimensionless). The
//                   block holds the full values (certificate + correction).
//   center[3]       projection centre X0, m.
//   rotation[4]     R_c^m = R(omega, phi, kappa) (mapping_from_camera) as a
//                   unit quaternion in Eigen's memory order (x, y, z, w); use
//                   ceres::EigenQuaternionManifold.
//   point[3]        object point X, m.
//   mounting[4]     the full camera mounting R_c^b (body_from_camera) as a
//                   unit quaternion (x, y, z, w), EigenQuaternionManifold.
//                   The boresight angles are BoresightFromMounting(R_c^b0,
//                   R_c^b); parametrising the whole rotation lets a mounting
//                   off by any angle (160 gon) converge.
//   lever_arm[3]    lever-arm refinement added to the project's lever arm
//                   (in the lever arm's frame, body or camera), m.
//   gnss_shift[3]   block-wide GNSS shift, m.
//   strip_shift[3], strip_drift[3]      GNSS shift (m) and drift (m/s) of the
//                   exposure's strip (seed eq. 5).
//   attitude_shift[3], attitude_drift[3]  attitude shift (rad) and drift
//                   (rad/s) of the strip, added to roll, pitch, yaw.
//   time_offset[1]  GNSS/camera time offset dt, s.
//
// Angles are radians. Templated code paths use core/rotation.h and
// core/camera.h unchanged, so the adjustment's model is exactly the one of
// core/sensor_orientation.h (DirectGeoreference inverts it).

#include "core/camera.h"
#include "core/rotation.h"
#include "core/scene.h"
#include "core/units.h"

#include <Eigen/Core>
#include <ceres/autodiff_cost_function.h>
#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <cmath>
#include <vector>

namespace aat {

// ---------------------------------------------------------------------------
// Helpers shared by the functors.

// The scalar value of a double or a ceres::Jet (for branch decisions that must
// not carry derivatives).
inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return x.a;
}

// Wraps an angle (double or Jet) to (-pi, pi]; the derivative passes through.
template <typename T>
T WrapAngleT(const T& angle) {
  const double a = ScalarPart(angle);
  const double wrapped = WrapAngle(a);
  return angle + T(wrapped - a);
}

// Rotation matrix of a unit quaternion stored as (x, y, z, w) (Eigen's memory
// order). The quaternion is normalised first, so any non-zero 4-vector works.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromEigenQuaternion(const T* q_xyzw) {
  const T q_wxyz[4] = {q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]};
  Eigen::Matrix<T, 3, 3, Eigen::RowMajor> r;
  ceres::QuaternionToRotation(q_wxyz, r.data());
  return r;
}

// Quaternion (x, y, z, w) of a rotation matrix (for initial values).
void EigenQuaternionFromRotation(const Eigen::Matrix3d& rotation,
                                 double* q_xyzw);
Eigen::Matrix3d RotationFromEigenQuaternion(const double* q_xyzw);

// The whitened image residual (x'(params) - x'_obs) / sigma of a point given
// in the camera frame; false for a point behind the camera.
template <typename T>
bool WhitenedImageResidual(const T* intrinsics,
                           const T* point_in_camera,
                           const Eigen::Vector2d& observed_xy_mm,
                           double inv_sigma,
                           T* residuals) {
  T xy[2];
  if (!ProjectWithParams(intrinsics, point_in_camera, xy)) {
    return false;
  }
  residuals[0] = (xy[0] - T(observed_xy_mm.x())) * T(inv_sigma);
  residuals[1] = (xy[1] - T(observed_xy_mm.y())) * T(inv_sigma);
  return true;
}

// ---------------------------------------------------------------------------
// Image coordinates (seed eq. 1): x' = x0 + u + dx, y' = y0 + v + dy with
// (u, v) = -c (Px, Py)/Pz and P = R^T (X - X0) (core/camera.h).
//
//   residual[2] = (x'(params) - x'_obs) / sigma       (dimensionless)
//   blocks: intrinsics[8], center[3], rotation[4], point[3]
//
// Returns false (numerical failure) for a point behind the camera.
struct ReprojectionCostFunctor {
  ReprojectionCostFunctor(const Eigen::Vector2d& observed_xy_mm,
                          double sigma_mm)
      : observed_xy_mm_(observed_xy_mm), inv_sigma_(1.0 / sigma_mm) {}

  template <typename T>
  bool operator()(const T* intrinsics,
                  const T* center,
                  const T* rotation,
                  const T* point,
                  T* residuals) const {
    const Eigen::Matrix<T, 3, 3> mapping_from_camera =
        RotationFromEigenQuaternion(rotation);
    const Eigen::Matrix<T, 3, 1> delta(
        point[0] - center[0], point[1] - center[1], point[2] - center[2]);
    const Eigen::Matrix<T, 3, 1> point_in_camera =
        mapping_from_camera.transpose() * delta;
    return WhitenedImageResidual(intrinsics,
                                 point_in_camera.data(),
                                 observed_xy_mm_,
                                 inv_sigma_,
                                 residuals);
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_xy_mm,
                                     double sigma_mm) {
    return new ceres::AutoDiffCostFunction<ReprojectionCostFunctor,
                                           2,
                                           kNumCameraParams,
                                           3,
                                           4,
                                           3>(
        new ReprojectionCostFunctor(observed_xy_mm, sigma_mm));
  }

 private:
  Eigen::Vector2d observed_xy_mm_;
  double inv_sigma_;
};

// ---------------------------------------------------------------------------
// Image coordinates of a rolling-shutter camera (core/camera.h
// rolling_shutter_readout_s): the row of the observation is exposed at
//   tau = (row - (H-1)/2) / H * readout = -y'_obs / H_mm * readout   (s)
// from the image's mid-exposure, when the camera was at
//   X0(tau) = X0 + v tau,   R(tau) = R_c^m Exp([w]x tau)
// with v the image's velocity (mapping frame, m/s; a constant of the
// observation) and w its angular rate in the camera frame (rad/s, the
// estimated block `rate`). Then as ReprojectionCostFunctor:
//   P = R(tau)^T (X - X0(tau)),  residual[2] = (x'(params) - x'_obs) / sigma
//   blocks: intrinsics[8], center[3], rotation[4], point[3], rate[3]
// With w = 0 and v = 0 it is the frame camera's observation.
struct RollingShutterReprojectionCostFunctor {
  RollingShutterReprojectionCostFunctor(const Eigen::Vector2d& observed_xy_mm,
                                        double sigma_mm,
                                        double tau_s,
                                        const Eigen::Vector3d& velocity)
      : observed_xy_mm_(observed_xy_mm),
        inv_sigma_(1.0 / sigma_mm),
        tau_s_(tau_s),
        velocity_(velocity) {}

  // tau of an observation at image coordinates xy_mm (y' up, row 0 first).
  static double RowTime(const Eigen::Vector2d& xy_mm,
                        double height_mm,
                        double readout_s) {
    return -xy_mm.y() / height_mm * readout_s;
  }

  template <typename T>
  bool operator()(const T* intrinsics,
                  const T* center,
                  const T* rotation,
                  const T* point,
                  const T* rate,
                  T* residuals) const {
    const Eigen::Matrix<T, 3, 3> mapping_from_camera =
        RotationFromEigenQuaternion(rotation);
    const T angle_axis[3] = {
        rate[0] * T(tau_s_), rate[1] * T(tau_s_), rate[2] * T(tau_s_)};
    Eigen::Matrix<T, 3, 3, Eigen::RowMajor> increment;
    ceres::AngleAxisToRotationMatrix(
        angle_axis, ceres::RowMajorAdapter3x3(increment.data()));
    const Eigen::Matrix<T, 3, 3> rotation_at_row =
        mapping_from_camera * increment;
    const Eigen::Matrix<T, 3, 1> delta(
        point[0] - center[0] - T(velocity_[0] * tau_s_),
        point[1] - center[1] - T(velocity_[1] * tau_s_),
        point[2] - center[2] - T(velocity_[2] * tau_s_));
    const Eigen::Matrix<T, 3, 1> point_in_camera =
        rotation_at_row.transpose() * delta;
    return WhitenedImageResidual(intrinsics,
                                 point_in_camera.data(),
                                 observed_xy_mm_,
                                 inv_sigma_,
                                 residuals);
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_xy_mm,
                                     double sigma_mm,
                                     double tau_s,
                                     const Eigen::Vector3d& velocity) {
    return new ceres::AutoDiffCostFunction<
        RollingShutterReprojectionCostFunctor,
        2,
        kNumCameraParams,
        3,
        4,
        3,
        3>(new RollingShutterReprojectionCostFunctor(
        observed_xy_mm, sigma_mm, tau_s, velocity));
  }

 private:
  Eigen::Vector2d observed_xy_mm_;
  double inv_sigma_;
  double tau_s_;
  Eigen::Vector3d velocity_;
};

// ---------------------------------------------------------------------------
// Ground control point coordinates (3D), ICPs never get one.
//
//   residual[3] = (X - X_obs) / sigma        per axis of the mapping frame
//   blocks: point[3]
struct GcpCostFunctor {
  GcpCostFunctor(const Eigen::Vector3d& observed_in_mapping,
                 const Eigen::Vector3d& sigma_m)
      : observed_(observed_in_mapping), inv_sigma_(sigma_m.cwiseInverse()) {}

  template <typename T>
  bool operator()(const T* point, T* residuals) const {
    for (int i = 0; i < 3; ++i) {
      residuals[i] = (point[i] - T(observed_[i])) * T(inv_sigma_[i]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& observed_in_mapping,
                                     const Eigen::Vector3d& sigma_m) {
    return new ceres::AutoDiffCostFunction<GcpCostFunctor, 3, 3>(
        new GcpCostFunctor(observed_in_mapping, sigma_m));
  }

 private:
  Eigen::Vector3d observed_;
  Eigen::Vector3d inv_sigma_;
};

// ---------------------------------------------------------------------------
// GNSS antenna position (seed eqs. 3 and 5, core/sensor_orientation.h):
//
//   X_GNSS_pred = X0 + R_c^m d_c + shift + shift_s + (t - t0_s) drift_s - v dt
//   d_c = lever_offset + lever_arm            (camera-frame lever arm), or
//   d_c = (R_c^b)^T (lever_offset + lever_arm)   (body-frame lever arm)
//   residual[3] = (X_GNSS_pred - X_GNSS_obs) / sigma    per mapping axis
//
//   blocks: center[3], rotation[4], mounting[4], lever_arm[3], gnss_shift[3],
//           strip_shift[3], strip_drift[3], time_offset[1]
//
// Constants: the observation, its sigma (m), the project's lever-arm offset
// and frame, t - t0_s of the exposure (s) and the trajectory velocity v (m/s,
// mapping frame) used by the time offset.
struct GnssPositionCostFunctor {
  GnssPositionCostFunctor(const Eigen::Vector3d& observed_in_mapping,
                          const Eigen::Vector3d& sigma_m,
                          const Eigen::Vector3d& lever_offset_m,
                          LeverArmFrame lever_frame,
                          double time_since_strip_t0_s,
                          const Eigen::Vector3d& velocity_m_per_s)
      : observed_(observed_in_mapping),
        inv_sigma_(sigma_m.cwiseInverse()),
        lever_offset_(lever_offset_m),
        lever_frame_(lever_frame),
        dt_strip_(time_since_strip_t0_s),
        velocity_(velocity_m_per_s) {}

  template <typename T>
  bool operator()(const T* center,
                  const T* rotation,
                  const T* mounting,
                  const T* lever_arm,
                  const T* gnss_shift,
                  const T* strip_shift,
                  const T* strip_drift,
                  const T* time_offset,
                  T* residuals) const {
    Eigen::Matrix<T, 3, 1> lever(T(lever_offset_.x()) + lever_arm[0],
                                 T(lever_offset_.y()) + lever_arm[1],
                                 T(lever_offset_.z()) + lever_arm[2]);
    if (lever_frame_ == LeverArmFrame::BODY) {
      lever = RotationFromEigenQuaternion(mounting).transpose() * lever;
    }
    const Eigen::Matrix<T, 3, 1> lever_in_mapping =
        RotationFromEigenQuaternion(rotation) * lever;
    for (int i = 0; i < 3; ++i) {
      const T predicted = center[i] + lever_in_mapping[i] + gnss_shift[i] +
                          strip_shift[i] + T(dt_strip_) * strip_drift[i] -
                          T(velocity_[i]) * time_offset[0];
      residuals[i] = (predicted - T(observed_[i])) * T(inv_sigma_[i]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& observed_in_mapping,
                                     const Eigen::Vector3d& sigma_m,
                                     const Eigen::Vector3d& lever_offset_m,
                                     LeverArmFrame lever_frame,
                                     double time_since_strip_t0_s,
                                     const Eigen::Vector3d& velocity_m_per_s) {
    return new ceres::AutoDiffCostFunction<GnssPositionCostFunctor,
                                           3,
                                           3,
                                           4,
                                           4,
                                           3,
                                           3,
                                           3,
                                           3,
                                           1>(
        new GnssPositionCostFunctor(observed_in_mapping,
                                    sigma_m,
                                    lever_offset_m,
                                    lever_frame,
                                    time_since_strip_t0_s,
                                    velocity_m_per_s));
  }

 private:
  Eigen::Vector3d observed_;
  Eigen::Vector3d inv_sigma_;
  Eigen::Vector3d lever_offset_;
  LeverArmFrame lever_frame_;
  double dt_strip_;
  Eigen::Vector3d velocity_;
};

// ---------------------------------------------------------------------------
// IMU attitude (seed eqs. 4 and 5, core/sensor_orientation.h):
//
//   rpy_pred = T[ R_m^n R_c^m (R_c^b)^-1 ] + att_shift_s + (t - t0_s)
//   att_drift_s residual[3] = wrap(rpy_pred - rpy_obs) / sigma,  wrap to (-pi,
//   pi]
//
// T[] extracts (roll, pitch, yaw) of R_b^n = Rz(yaw) Ry(pitch) Rx(roll)
// (RollPitchYawFromRotation). R_n^m is the exposure's own mapping_from_nav
// (constant, never the identity in general).
//
//   blocks: rotation[4], mounting[4], attitude_shift[3], attitude_drift[3]
struct ImuAttitudeCostFunctor {
  ImuAttitudeCostFunctor(const Eigen::Vector3d& observed_rpy_rad,
                         const Eigen::Vector3d& sigma_rad,
                         const Eigen::Matrix3d& mapping_from_nav,
                         double time_since_strip_t0_s)
      : observed_(observed_rpy_rad),
        inv_sigma_(sigma_rad.cwiseInverse()),
        nav_from_mapping_(mapping_from_nav.transpose()),
        dt_strip_(time_since_strip_t0_s) {}

  template <typename T>
  bool operator()(const T* rotation,
                  const T* mounting,
                  const T* attitude_shift,
                  const T* attitude_drift,
                  T* residuals) const {
    const Eigen::Matrix<T, 3, 3> nav_from_body =
        nav_from_mapping_.cast<T>() * RotationFromEigenQuaternion(rotation) *
        RotationFromEigenQuaternion(mounting).transpose();
    const Eigen::Matrix<T, 3, 1> rpy = RollPitchYawFromRotation(nav_from_body);
    for (int i = 0; i < 3; ++i) {
      const T predicted =
          rpy[i] + attitude_shift[i] + T(dt_strip_) * attitude_drift[i];
      residuals[i] =
          WrapAngleT(T(predicted - T(observed_[i]))) * T(inv_sigma_[i]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& observed_rpy_rad,
                                     const Eigen::Vector3d& sigma_rad,
                                     const Eigen::Matrix3d& mapping_from_nav,
                                     double time_since_strip_t0_s) {
    return new ceres::
        AutoDiffCostFunction<ImuAttitudeCostFunctor, 3, 4, 4, 3, 3>(
            new ImuAttitudeCostFunctor(observed_rpy_rad,
                                       sigma_rad,
                                       mapping_from_nav,
                                       time_since_strip_t0_s));
  }

 private:
  Eigen::Vector3d observed_;
  Eigen::Vector3d inv_sigma_;
  Eigen::Matrix3d nav_from_mapping_;
  double dt_strip_;
};

// ---------------------------------------------------------------------------
// A-priori value of a parameter block of size N ("tied to its a-priori value
// with sigma": a camera certificate, a measured lever arm):
//
//   residual[N] = (x - x_prior) * weight,   weight_i = 1/sigma_i or 0
//   blocks: x[N]
//
// A zero weight leaves that component unconstrained (its residual is 0).
template <int N>
struct ParameterPriorCostFunctor {
  ParameterPriorCostFunctor(const Eigen::Matrix<double, N, 1>& prior,
                            const Eigen::Matrix<double, N, 1>& weight)
      : prior_(prior), weight_(weight) {}

  template <typename T>
  bool operator()(const T* x, T* residuals) const {
    for (int i = 0; i < N; ++i) {
      residuals[i] = (x[i] - T(prior_[i])) * T(weight_[i]);
    }
    return true;
  }

  static ceres::CostFunction* Create(
      const Eigen::Matrix<double, N, 1>& prior,
      const Eigen::Matrix<double, N, 1>& weight) {
    return new ceres::AutoDiffCostFunction<ParameterPriorCostFunctor, N, N>(
        new ParameterPriorCostFunctor(prior, weight));
  }

 private:
  Eigen::Matrix<double, N, 1> prior_;
  Eigen::Matrix<double, N, 1> weight_;
};

// A-priori boresight angles (droll, dpitch, dyaw) of the mounting:
//
//   boresight = T[R_c^b (R_c^b0)^T]          (BoresightFromMounting)
//   residual[3] = wrap(boresight - boresight_prior) / sigma
//   blocks: mounting[4]
struct BoresightPriorCostFunctor {
  BoresightPriorCostFunctor(const Eigen::Matrix3d& nominal_body_from_camera,
                            const Eigen::Vector3d& prior_rpy_rad,
                            const Eigen::Vector3d& sigma_rad)
      : nominal_(nominal_body_from_camera),
        prior_(prior_rpy_rad),
        inv_sigma_(sigma_rad.cwiseInverse()) {}

  template <typename T>
  bool operator()(const T* mounting, T* residuals) const {
    const Eigen::Matrix<T, 3, 3> delta =
        RotationFromEigenQuaternion(mounting) * nominal_.transpose().cast<T>();
    const Eigen::Matrix<T, 3, 1> rpy = RollPitchYawFromRotation(delta);
    for (int i = 0; i < 3; ++i) {
      residuals[i] = WrapAngleT(T(rpy[i] - T(prior_[i]))) * T(inv_sigma_[i]);
    }
    return true;
  }

  static ceres::CostFunction* Create(
      const Eigen::Matrix3d& nominal_body_from_camera,
      const Eigen::Vector3d& prior_rpy_rad,
      const Eigen::Vector3d& sigma_rad) {
    return new ceres::AutoDiffCostFunction<BoresightPriorCostFunctor, 3, 4>(
        new BoresightPriorCostFunctor(
            nominal_body_from_camera, prior_rpy_rad, sigma_rad));
  }

 private:
  Eigen::Matrix3d nominal_;
  Eigen::Vector3d prior_;
  Eigen::Vector3d inv_sigma_;
};

// A joint prior of several calibration parameters with a full covariance:
//
//   f_k = block_k[index_k]                       (plain components), or
//   f_k = T[R_c^b (R_c^b0)^T]_index_k            (boresight angles of the
//                                                  mounting quaternion)
//   residual = W (f - f0),  W = L^-1, Sigma = L L^T  (angles wrapped)
//   blocks: any number, in the order given (ceres::DynamicAutoDiffCostFunction)
struct CorrelatedPriorFunctor {
  struct Component {
    int block = 0;  // index into the parameter blocks
    int index = 0;  // component of the block (or boresight angle)
    bool boresight = false;
  };
  std::vector<Component> components;
  Eigen::VectorXd prior;                                  // f0
  Eigen::MatrixXd whitening;                              // W
  Eigen::Matrix3d nominal = Eigen::Matrix3d::Identity();  // R_c^b0

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const int n = static_cast<int>(components.size());
    std::vector<T> f(n);
    for (int k = 0; k < n; ++k) {
      const Component& c = components[k];
      if (c.boresight) {
        const Eigen::Matrix<T, 3, 3> delta =
            RotationFromEigenQuaternion(parameters[c.block]) *
            nominal.transpose().cast<T>();
        const Eigen::Matrix<T, 3, 1> rpy = RollPitchYawFromRotation(delta);
        f[k] = WrapAngleT(T(rpy[c.index] - T(prior[k])));
      } else {
        f[k] = parameters[c.block][c.index] - T(prior[k]);
      }
    }
    for (int i = 0; i < n; ++i) {
      T r = T(0.0);
      for (int k = 0; k < n; ++k) r += T(whitening(i, k)) * f[k];
      residuals[i] = r;
    }
    return true;
  }
};

}  // namespace aat

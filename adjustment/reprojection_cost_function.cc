// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/reprojection_cost_function.h"

#include <Eigen/Geometry>

namespace aat {

ReprojectionCostFunction::ReprojectionCostFunction(
    const Eigen::Vector2d& observed_xy_mm, double sigma_mm)
    : observed_xy_mm_(observed_xy_mm), inv_sigma_(1.0 / sigma_mm) {}

bool ReprojectionCostFunction::Evaluate(double const* const* parameters,
                                        double* residuals,
                                        double** jacobians) const {
  const double* k = parameters[0];
  const double* center = parameters[1];
  const double* q = parameters[2];
  const double* point = parameters[3];

  // R^T d of the normalised quaternion (see the header).
  const Eigen::Vector4d q_raw(q[0], q[1], q[2], q[3]);
  const double q_norm = q_raw.norm();
  if (!(q_norm > 0.0)) return false;
  const Eigen::Vector4d qn = q_raw / q_norm;
  const Eigen::Vector3d v = qn.head<3>();
  const double w = qn[3];
  const Eigen::Vector3d d(
      point[0] - center[0], point[1] - center[1], point[2] - center[2]);
  const double vd = v.dot(d);
  const Eigen::Vector3d v_x_d = v.cross(d);
  const double s0 = w * w - v.squaredNorm();
  const Eigen::Vector3d p = s0 * d + 2.0 * vd * v - 2.0 * w * v_x_d;
  if (!(p.z() < 0.0)) return false;

  const double iz = 1.0 / p.z();
  const double un = -p.x() * iz;
  const double vn = -p.y() * iz;
  const double c = k[kParamC];
  const double k1 = k[kParamK1], k2 = k[kParamK2], k3 = k[kParamK3];
  const double p1 = k[kParamP1], p2 = k[kParamP2];
  const double r2 = un * un + vn * vn;
  const double rad = r2 * (k1 + r2 * (k2 + r2 * k3));
  const double uv = un * vn;
  const double fx =
      un * (1.0 + rad) + p1 * (r2 + 2.0 * un * un) + 2.0 * p2 * uv;
  const double fy =
      vn * (1.0 + rad) + p2 * (r2 + 2.0 * vn * vn) + 2.0 * p1 * uv;
  const double s = inv_sigma_;
  residuals[0] = (k[kParamX0] + c * fx - observed_xy_mm_.x()) * s;
  residuals[1] = (k[kParamY0] + c * fy - observed_xy_mm_.y()) * s;
  if (jacobians == nullptr) return true;

  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, kNumCameraParams, Eigen::RowMajor>> j(
        jacobians[0]);
    j.setZero();
    const double cs = c * s;
    const double r4 = r2 * r2;
    j(0, kParamC) = fx * s;
    j(1, kParamC) = fy * s;
    j(0, kParamX0) = s;
    j(1, kParamY0) = s;
    j(0, kParamK1) = cs * un * r2;
    j(1, kParamK1) = cs * vn * r2;
    j(0, kParamK2) = cs * un * r4;
    j(1, kParamK2) = cs * vn * r4;
    j(0, kParamK3) = cs * un * r4 * r2;
    j(1, kParamK3) = cs * vn * r4 * r2;
    j(0, kParamP1) = cs * (r2 + 2.0 * un * un);
    j(1, kParamP1) = cs * 2.0 * uv;
    j(0, kParamP2) = cs * 2.0 * uv;
    j(1, kParamP2) = cs * (r2 + 2.0 * vn * vn);
  }
  if (jacobians[1] == nullptr && jacobians[2] == nullptr &&
      jacobians[3] == nullptr) {
    return true;
  }

  // d(x', y')/dP = c * s * A * B with A = d(fx, fy)/d(u_n, v_n) and
  // B = d(u_n, v_n)/dP.
  const double drad = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  Eigen::Matrix2d a;
  a(0, 0) = 1.0 + rad + 2.0 * un * un * drad + 6.0 * p1 * un + 2.0 * p2 * vn;
  a(0, 1) = 2.0 * uv * drad + 2.0 * p1 * vn + 2.0 * p2 * un;
  a(1, 0) = a(0, 1);
  a(1, 1) = 1.0 + rad + 2.0 * vn * vn * drad + 6.0 * p2 * vn + 2.0 * p1 * un;
  Eigen::Matrix<double, 2, 3> b;
  b << -iz, 0.0, p.x() * iz * iz, 0.0, -iz, p.y() * iz * iz;
  const Eigen::Matrix<double, 2, 3> j_p = (c * s) * a * b;

  if (jacobians[1] != nullptr || jacobians[3] != nullptr) {
    // dP/dX = R^T, dP/dX0 = -R^T.
    Eigen::Matrix3d rt =
        s0 * Eigen::Matrix3d::Identity() + 2.0 * v * v.transpose();
    const Eigen::Vector3d wv = 2.0 * w * v;
    rt(0, 1) += wv.z();
    rt(0, 2) -= wv.y();
    rt(1, 0) -= wv.z();
    rt(1, 2) += wv.x();
    rt(2, 0) += wv.y();
    rt(2, 1) -= wv.x();
    const Eigen::Matrix<double, 2, 3> j_x = j_p * rt;
    using Jacobian23 = Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>>;
    if (jacobians[1] != nullptr) {
      Jacobian23 j_center(jacobians[1]);
      j_center = -j_x;
    }
    if (jacobians[3] != nullptr) {
      Jacobian23 j_point(jacobians[3]);
      j_point = j_x;
    }
  }
  if (jacobians[2] != nullptr) {
    // dP/d(qn) in (x, y, z, w) order, then through the normalisation
    // dqn/dq = (I - qn qn^T) / |q|.
    Eigen::Matrix<double, 3, 4> dp_dqn;
    Eigen::Matrix3d d_cross;
    d_cross << 0.0, -d.z(), d.y(), d.z(), 0.0, -d.x(), -d.y(), d.x(), 0.0;
    dp_dqn.leftCols<3>() = 2.0 * vd * Eigen::Matrix3d::Identity() +
                           2.0 * v * d.transpose() - 2.0 * d * v.transpose() +
                           2.0 * w * d_cross;
    dp_dqn.col(3) = 2.0 * w * d - 2.0 * v_x_d;
    const Eigen::Matrix4d dqn_dq =
        (Eigen::Matrix4d::Identity() - qn * qn.transpose()) / q_norm;
    Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j_q(jacobians[2]);
    j_q = j_p * dp_dqn * dqn_dq;
  }
  return true;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Rotation conventions of DESIGN.md section 2 (fixed for the whole project).
//
// Elementary rotations are active (they rotate a vector counter-clockwise
// about the axis when looking from its positive end):
//   Rx(a) = [1 0 0; 0 c -s; 0 s c],  Ry(a) = [c 0 s; 0 1 0; -s 0 c],
//   Rz(a) = [c -s 0; s c 0; 0 0 1].
//
// Photogrammetric attitude: R(omega, phi, kappa) = Rx(omega) Ry(phi) Rz(kappa)
// maps image vectors to the mapping frame:  X - X0 = lambda R (x'-x0, y'-y0, -c).
//
// IMU attitude (ARINC 705, body x forward, y right wing, z down; navigation
// frame NED): R_b^n = Rz(yaw) Ry(pitch) Rx(roll).
//
// The functions are templated so that Ceres autodiff cost functors can use
// them unchanged.

#include <Eigen/Core>

#include <cmath>

namespace aat {

template <typename T>
Eigen::Matrix<T, 3, 3> RotationX(const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle);
  Eigen::Matrix<T, 3, 3> r;
  r << T(1), T(0), T(0), T(0), c, -s, T(0), s, c;
  return r;
}

template <typename T>
Eigen::Matrix<T, 3, 3> RotationY(const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle);
  Eigen::Matrix<T, 3, 3> r;
  r << c, T(0), s, T(0), T(1), T(0), -s, T(0), c;
  return r;
}

template <typename T>
Eigen::Matrix<T, 3, 3> RotationZ(const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle);
  Eigen::Matrix<T, 3, 3> r;
  r << c, -s, T(0), s, c, T(0), T(0), T(0), T(1);
  return r;
}

// R(omega, phi, kappa) = Rx(omega) Ry(phi) Rz(kappa): mapping_from_image.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromOpk(const T& omega,
                                       const T& phi,
                                       const T& kappa) {
  return RotationX(omega) * RotationY(phi) * RotationZ(kappa);
}

// Inverse of RotationFromOpk, phi in [-pi/2, pi/2], omega and kappa in
// (-pi, pi]. From r13 = sin(phi), r23 = -sin(omega)cos(phi),
// r33 = cos(omega)cos(phi), r12 = -cos(phi)sin(kappa), r11 = cos(phi)cos(kappa).
Eigen::Vector3d OpkFromRotation(const Eigen::Matrix3d& mapping_from_image);

// R_b^n = Rz(yaw) Ry(pitch) Rx(roll): navigation(NED)_from_body.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromRollPitchYaw(const T& roll,
                                                const T& pitch,
                                                const T& yaw) {
  return RotationZ(yaw) * RotationY(pitch) * RotationX(roll);
}

// Inverse of RotationFromRollPitchYaw: (roll, pitch, yaw), pitch in
// [-pi/2, pi/2]. From r31 = -sin(pitch), r32 = cos(pitch)sin(roll),
// r33 = cos(pitch)cos(roll), r21 = sin(yaw)cos(pitch), r11 = cos(yaw)cos(pitch).
template <typename T>
Eigen::Matrix<T, 3, 1> RollPitchYawFromRotation(
    const Eigen::Matrix<T, 3, 3>& nav_from_body) {
  using std::asin;
  using std::atan2;
  const Eigen::Matrix<T, 3, 3>& r = nav_from_body;
  T s = -r(2, 0);
  if (s > T(1)) s = T(1);
  if (s < T(-1)) s = T(-1);
  return Eigen::Matrix<T, 3, 1>(
      atan2(r(2, 1), r(2, 2)), asin(s), atan2(r(1, 0), r(0, 0)));
}

// Nominal camera mounting R_c^b0 (body_from_camera) of DESIGN.md: image y'
// along body x (forward), image x' along body y (right wing), image z' along
// body -z (up). Columns are the image axes expressed in the body frame.
Eigen::Matrix3d DefaultBodyFromCameraMounting();

// Boresight misalignment: a rotation of the body axes by (droll, dpitch,
// dyaw) about body x, y, z. With it the full mounting is
//   R_c^b = Rz(dyaw) Ry(dpitch) Rx(droll) R_c^b0
//         = R_c^b0 * dR,  dR = R_c^b0^T Rz Ry Rx R_c^b0   (DESIGN.md form).
// The angles can be of any size (the seed's 161.8 gon yaw offset included).
Eigen::Matrix3d BodyFromCamera(const Eigen::Matrix3d& nominal_body_from_camera,
                               const Eigen::Vector3d& boresight_rpy_rad);

// Boresight angles (droll, dpitch, dyaw) that turn the nominal mounting into
// `body_from_camera`; inverse of BodyFromCamera.
Eigen::Vector3d BoresightFromMounting(
    const Eigen::Matrix3d& nominal_body_from_camera,
    const Eigen::Matrix3d& body_from_camera);

// Angle between two rotations (radians, in [0, pi]).
double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace aat

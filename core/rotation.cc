// SPDX-License-Identifier: BSD-3-Clause
#include "core/rotation.h"

#include <Eigen/Geometry>

#include <algorithm>

namespace aat {

Eigen::Vector3d OpkFromRotation(const Eigen::Matrix3d& r) {
  const double phi = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  const double omega = std::atan2(-r(1, 2), r(2, 2));
  const double kappa = std::atan2(-r(0, 1), r(0, 0));
  return Eigen::Vector3d(omega, phi, kappa);
}

Eigen::Matrix3d DefaultBodyFromCameraMounting() {
  Eigen::Matrix3d r;
  r << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return r;
}

Eigen::Matrix3d BodyFromCamera(const Eigen::Matrix3d& nominal_body_from_camera,
                               const Eigen::Vector3d& boresight_rpy_rad) {
  return RotationFromRollPitchYaw(boresight_rpy_rad.x(),
                                  boresight_rpy_rad.y(),
                                  boresight_rpy_rad.z()) *
         nominal_body_from_camera;
}

Eigen::Vector3d BoresightFromMounting(
    const Eigen::Matrix3d& nominal_body_from_camera,
    const Eigen::Matrix3d& body_from_camera) {
  const Eigen::Matrix3d delta =
      body_from_camera * nominal_body_from_camera.transpose();
  return RollPitchYawFromRotation<double>(delta);
}

double RotationAngleBetween(const Eigen::Matrix3d& a,
                            const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace aat

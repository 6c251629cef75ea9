// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/y_parallax.h"

#include "core/logging.h"

#include <Eigen/Geometry>

#include <cmath>

namespace aat {

Eigen::Matrix3d NormalCaseRotation(const ExteriorOrientation& left,
                                   const ExteriorOrientation& right) {
  const Eigen::Vector3d base = right.center_in_mapping - left.center_in_mapping;
  THROW_CHECK_GT(base.norm(), 0.0);
  const Eigen::Vector3d x_axis = base.normalized();
  const Eigen::Vector3d mean_z =
      left.mapping_from_camera.col(2) + right.mapping_from_camera.col(2);
  Eigen::Vector3d z_axis = mean_z - mean_z.dot(x_axis) * x_axis;
  THROW_CHECK_GT(z_axis.norm(), 1e-9);  // base along the viewing direction
  z_axis.normalize();
  Eigen::Matrix3d rotation;
  rotation.col(0) = x_axis;
  rotation.col(1) = z_axis.cross(x_axis);
  rotation.col(2) = z_axis;
  return rotation;
}

namespace {
double NormalCaseY(const Camera& camera,
                   const ExteriorOrientation& eo,
                   const Eigen::Vector2d& xy_mm,
                   const Eigen::Matrix3d& mapping_from_normal,
                   double c_mm) {
  const Eigen::Vector3d ray_in_normal = mapping_from_normal.transpose() *
                                        eo.mapping_from_camera *
                                        camera.RayFromImage(xy_mm);
  return -c_mm * ray_in_normal.y() / ray_in_normal.z();
}
}  // namespace

double YParallax(const Camera& left_camera,
                 const ExteriorOrientation& left,
                 const Eigen::Vector2d& xy_left_mm,
                 const Camera& right_camera,
                 const ExteriorOrientation& right,
                 const Eigen::Vector2d& xy_right_mm,
                 const Eigen::Matrix3d& mapping_from_normal) {
  const double c = left_camera.camera_constant_mm;
  return NormalCaseY(left_camera, left, xy_left_mm, mapping_from_normal, c) -
         NormalCaseY(right_camera, right, xy_right_mm, mapping_from_normal, c);
}

double RmsYParallax(const Camera& left_camera,
                    const ExteriorOrientation& left,
                    const std::vector<Eigen::Vector2d>& xy_left_mm,
                    const Camera& right_camera,
                    const ExteriorOrientation& right,
                    const std::vector<Eigen::Vector2d>& xy_right_mm) {
  THROW_CHECK_EQ(xy_left_mm.size(), xy_right_mm.size());
  if (xy_left_mm.empty()) return 0.0;
  const Eigen::Matrix3d normal = NormalCaseRotation(left, right);
  double sum = 0.0;
  for (size_t i = 0; i < xy_left_mm.size(); ++i) {
    const double py = YParallax(left_camera,
                                left,
                                xy_left_mm[i],
                                right_camera,
                                right,
                                xy_right_mm[i],
                                normal);
    sum += py * py;
  }
  return std::sqrt(sum / xy_left_mm.size());
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "core/camera.h"

#include <algorithm>
#include <cmath>

namespace aat {

const char* CameraParamName(int index) {
  static const char* kNames[kNumCameraParams] = {
      "c", "x0", "y0", "k1", "k2", "k3", "p1", "p2"};
  return (index >= 0 && index < kNumCameraParams) ? kNames[index] : "?";
}

Eigen::Matrix<double, kNumCameraParams, 1> Camera::Params() const {
  Eigen::Matrix<double, kNumCameraParams, 1> params;
  params << camera_constant_mm, principal_point_mm.x(), principal_point_mm.y(),
      k1, k2, k3, p1, p2;
  return params;
}

void Camera::SetParams(const Eigen::Matrix<double, kNumCameraParams, 1>& p) {
  camera_constant_mm = p[kParamC];
  principal_point_mm = Eigen::Vector2d(p[kParamX0], p[kParamY0]);
  k1 = p[kParamK1];
  k2 = p[kParamK2];
  k3 = p[kParamK3];
  p1 = p[kParamP1];
  p2 = p[kParamP2];
}

Eigen::Vector2d Camera::ImageFromPixel(const Eigen::Vector2d& col_row) const {
  return Eigen::Vector2d(
      (col_row.x() - 0.5 * (width_px - 1)) * pixel_pitch_mm,
      (0.5 * (height_px - 1) - col_row.y()) * pixel_pitch_mm);
}

Eigen::Vector2d Camera::PixelFromImage(const Eigen::Vector2d& xy_mm) const {
  return Eigen::Vector2d(xy_mm.x() / pixel_pitch_mm + 0.5 * (width_px - 1),
                         0.5 * (height_px - 1) - xy_mm.y() / pixel_pitch_mm);
}

bool Camera::Project(const Eigen::Vector3d& point_in_camera,
                     Eigen::Vector2d* xy_mm) const {
  const Eigen::Matrix<double, kNumCameraParams, 1> params = Params();
  return ProjectWithParams(
      params.data(), point_in_camera.data(), xy_mm->data());
}

int Camera::RegionOf(const Eigen::Vector2d& xy_mm, int grid) const {
  const auto index = [grid](double fraction) {
    return std::clamp(
        static_cast<int>(std::floor(fraction * grid)), 0, grid - 1);
  };
  return index(0.5 - xy_mm.y() / HeightMm()) * grid +
         index(xy_mm.x() / WidthMm() + 0.5);
}

Eigen::Vector3d Camera::RayFromImage(const Eigen::Vector2d& xy_mm) const {
  const Eigen::Matrix<double, kNumCameraParams, 1> params = Params();
  const Eigen::Vector2d distorted = xy_mm - principal_point_mm;
  // Solve u + dx(u) = distorted for the ideal coordinates u.
  Eigen::Vector2d ideal = distorted;
  for (int iter = 0; iter < 100; ++iter) {
    double dx, dy;
    Distortion(params.data(), ideal.x(), ideal.y(), &dx, &dy);
    const Eigen::Vector2d next = distorted - Eigen::Vector2d(dx, dy);
    const double change = (next - ideal).norm();
    ideal = next;
    if (change < 1e-12) break;
  }
  return Eigen::Vector3d(ideal.x(), ideal.y(), -camera_constant_mm)
      .normalized();
}

bool Camera::IsInsideFormat(const Eigen::Vector2d& xy_mm) const {
  return std::abs(xy_mm.x()) <= 0.5 * WidthMm() &&
         std::abs(xy_mm.y()) <= 0.5 * HeightMm();
}

}  // namespace aat

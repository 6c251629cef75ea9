// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Photogrammetric frame camera (DESIGN.md section 2).
//
// Image coordinates (x', y') in millimetres: origin at the image centre, x' to
// the right, y' up, z' towards the projection centre (the camera looks along
// -z'). Pixel (col, row), centre of the top-left pixel at (0, 0):
//   x' = (col - (W-1)/2) p,   y' = ((H-1)/2 - row) p.
//
// Projection of a point given in the camera frame, P = R^T (X - X0):
//   u = -c Px/Pz,  v = -c Py/Pz                 (ideal, reduced to the PP)
//   x' = x0 + u + dx(u, v),  y' = y0 + v + dy(u, v)
// with the additional parameters (radial k1..k3, decentring p1, p2) acting on
// the normalised ideal coordinates un = u/c, vn = v/c, r^2 = un^2 + vn^2:
//   dx = c [un (k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 un^2) + 2 p2 un vn]
//   dy = c [vn (k1 r^2 + k2 r^4 + k3 r^6) + p2 (r^2 + 2 vn^2) + 2 p1 un vn]
// The coefficients are dimensionless; k1..k3 equal those of OpenCV's /
// COLMAP's OPENCV and FULL_OPENCV models with f = c/p, and the decentring
// terms map as p1_opencv = -p2, p2_opencv = p1 (OpenCV's y axis points down
// and its p1/p2 roles are swapped), so the export is exact (io/colmap_model).

#include "core/types.h"

#include <Eigen/Core>

#include <cmath>
#include <string>

namespace aat {

// Index of each intrinsic in Camera::Params() and in the adjustment's
// intrinsic parameter block.
enum CameraParam {
  kParamC = 0,   // camera constant c, mm
  kParamX0 = 1,  // principal point x0, mm
  kParamY0 = 2,  // principal point y0, mm
  kParamK1 = 3,  // radial distortion, dimensionless
  kParamK2 = 4,
  kParamK3 = 5,
  kParamP1 = 6,  // decentring distortion, dimensionless
  kParamP2 = 7,
  kNumCameraParams = 8,
};

// Names of the parameters in CameraParam order ("c", "x0", "y0", "k1", ...).
const char* CameraParamName(int index);

struct Camera {
  CameraId camera_id = kInvalidCameraId;
  std::string name;
  double camera_constant_mm = 0.0;                               // c > 0
  Eigen::Vector2d principal_point_mm = Eigen::Vector2d::Zero();  // (x0, y0)
  double pixel_pitch_mm = 0.0;          // p > 0, square pixels
  int width_px = 0;                     // W
  int height_px = 0;                    // H
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;  // radial
  double p1 = 0.0, p2 = 0.0;            // decentring
  // A-priori standard deviation of each parameter from the certificate, in
  // the parameter's unit (CameraParam order); 0 means "not given".
  Eigen::Matrix<double, kNumCameraParams, 1> sigma =
      Eigen::Matrix<double, kNumCameraParams, 1>::Zero();
  // True for a nominal camera made from image metadata (EXIF focal length and
  // sensor size, possibly seeded by a factory calibration from XMP) rather
  // than a calibration certificate: its interior orientation and distortion
  // need self-calibration.
  bool nominal = false;
  // Rolling shutter: the time from reading the first (top, row 0) row of the
  // stored image to the last, s; 0 for a global shutter. Row `row` is
  // exposed at t + (row - (H-1)/2) / H * readout, so the projection centre
  // and the attitude of an observation depend on its row (the adjustment
  // estimates each image's angular rate, cost_functors.h).
  double rolling_shutter_readout_s = 0.0;

  // Parameters in CameraParam order and back.
  Eigen::Matrix<double, kNumCameraParams, 1> Params() const;
  void SetParams(const Eigen::Matrix<double, kNumCameraParams, 1>& params);

  // Sensor size in mm.
  double WidthMm() const { return width_px * pixel_pitch_mm; }
  double HeightMm() const { return height_px * pixel_pitch_mm; }

  Eigen::Vector2d ImageFromPixel(const Eigen::Vector2d& col_row) const;
  Eigen::Vector2d PixelFromImage(const Eigen::Vector2d& xy_mm) const;

  // Image coordinates (mm) of a point in the camera frame; false if the point
  // is not in front of the camera (Pz >= 0).
  bool Project(const Eigen::Vector3d& point_in_camera,
               Eigen::Vector2d* xy_mm) const;
  // Direction in the camera frame (unit, pointing away from the camera) of
  // the ray through image point xy_mm, with the distortion removed by
  // fixed-point iteration (converges for any physically sensible lens).
  Eigen::Vector3d RayFromImage(const Eigen::Vector2d& xy_mm) const;

  // True if the image coordinates lie inside the sensor format.
  bool IsInsideFormat(const Eigen::Vector2d& xy_mm) const;

  // The region of image point `xy_mm` on a grid x grid partition of the
  // format (origin at the format centre, y up), row-major with rows from the
  // top; points beyond the format fall into the border regions.
  int RegionOf(const Eigen::Vector2d& xy_mm, int grid) const;
};

// Additional parameters dx, dy (mm) of DESIGN.md/above for ideal reduced
// coordinates (u, v) in mm. `params` in CameraParam order.
template <typename T>
void Distortion(const T* params, const T& u, const T& v, T* dx, T* dy) {
  const T& c = params[kParamC];
  const T un = u / c, vn = v / c;
  const T r2 = un * un + vn * vn;
  const T radial =
      r2 * (params[kParamK1] + r2 * (params[kParamK2] + r2 * params[kParamK3]));
  const T& p1 = params[kParamP1];
  const T& p2 = params[kParamP2];
  *dx = c * (un * radial + p1 * (r2 + T(2) * un * un) + T(2) * p2 * un * vn);
  *dy = c * (vn * radial + p2 * (r2 + T(2) * vn * vn) + T(2) * p1 * un * vn);
}

// Collinearity projection of a camera-frame point with the intrinsic
// parameters `params` (CameraParam order). Returns false behind the camera.
template <typename T>
bool ProjectWithParams(const T* params, const T* point_in_camera, T* xy_mm) {
  if (!(point_in_camera[2] < T(0))) return false;
  const T u = -params[kParamC] * point_in_camera[0] / point_in_camera[2];
  const T v = -params[kParamC] * point_in_camera[1] / point_in_camera[2];
  T dx, dy;
  Distortion(params, u, v, &dx, &dy);
  xy_mm[0] = params[kParamX0] + u + dx;
  xy_mm[1] = params[kParamY0] + v + dy;
  return true;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Multi-ray forward intersection: the object point seen in several oriented
// images (initial tie points of the bundle adjustment, DSO at check points,
// two-ray stereo models; DESIGN.md section 4).
//
// 1. Linear: the point closest to all rays in the least-squares sense,
//    sum_i (I - d_i d_i^T)(X - C_i) = 0, d_i the unit ray direction in the
//    mapping frame (distortion removed, Camera::RayFromImage).
// 2. Refined: Gauss-Newton on the whitened image residuals (collinearity
//    with the full camera model), starting from the linear solution. The
//    covariance of X is sigma0^2 (A^T A)^-1 with the a-posteriori sigma0 of
//    the intersection, or (A^T A)^-1 with sigma0 = 1 when there is no
//    redundancy (two rays give redundancy 1, so sigma0 exists for >= 2 rays).

#include "core/camera.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <vector>

namespace aat {

// One image ray: an oriented camera and the measured image coordinates.
struct IntersectionRay {
  const Camera* camera = nullptr;  // intrinsics (incl. corrections), not owned
  ExteriorOrientation eo;
  Eigen::Vector2d xy_mm = Eigen::Vector2d::Zero();
  double sigma_mm = 0.006;  // image coordinate sigma, > 0
};

struct IntersectionOptions {
  // Gauss-Newton iterations of the refinement (0: linear solution only).
  int max_iterations = 10;
  // Stop when the update is below this, m.
  double tolerance_m = 1e-6;
  // Minimum intersection angle between any two rays, rad; a smaller maximum
  // angle is reported as failure (rays nearly parallel).
  double min_angle_rad = 1e-3;

  bool Check() const;
};

struct IntersectionResult {
  bool success = false;
  Eigen::Vector3d point_in_mapping = Eigen::Vector3d::Zero();
  // Covariance of the point, m^2 (scaled by sigma0^2 when redundancy > 0).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // A-posteriori sigma0 of the intersection, dimensionless (1 = as expected
  // from the rays' sigma_mm); 0 without redundancy.
  double sigma0 = 0.0;
  int redundancy = 0;                         // 2 * rays - 3
  double max_angle_rad = 0.0;                 // largest angle between rays
  std::vector<Eigen::Vector2d> residuals_mm;  // predicted - observed, per ray
};

// Linear least-squares intersection of the rays (no refinement). Returns
// false when fewer than two rays or the rays are (nearly) parallel.
bool IntersectRaysLinear(const std::vector<IntersectionRay>& rays,
                         Eigen::Vector3d* point_in_mapping);

// Linear + refined intersection. success is false for fewer than two rays,
// parallel rays, a point behind a camera, or non-convergence.
IntersectionResult IntersectRays(const std::vector<IntersectionRay>& rays,
                                 const IntersectionOptions& options = {});

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/intersection.h"

#include "core/logging.h"

#include <Eigen/Dense>
#include <ceres/jet.h>

#include <algorithm>
#include <cmath>

namespace aat {
namespace {

using Jet3 = ceres::Jet<double, 3>;

// Whitened residuals of one ray and their derivative with respect to X, by
// forward-mode autodiff through the templated camera model.
bool RayResidual(const IntersectionRay& ray,
                 const Eigen::Vector3d& point,
                 Eigen::Vector2d* residual,
                 Eigen::Matrix<double, 2, 3>* jacobian) {
  Eigen::Matrix<Jet3, 3, 1> x;
  for (int i = 0; i < 3; ++i) x[i] = Jet3(point[i], i);
  const Eigen::Matrix<Jet3, 3, 1> p =
      ray.eo.mapping_from_camera.transpose().cast<Jet3>() *
      (x - ray.eo.center_in_mapping.cast<Jet3>());
  const Eigen::Matrix<double, kNumCameraParams, 1> params_d =
      ray.camera->Params();
  Jet3 params[kNumCameraParams];
  for (int i = 0; i < kNumCameraParams; ++i) params[i] = Jet3(params_d[i]);
  Jet3 xy[2];
  if (!ProjectWithParams(params, p.data(), xy)) return false;
  for (int k = 0; k < 2; ++k) {
    (*residual)[k] = (xy[k].a - ray.xy_mm[k]) / ray.sigma_mm;
    jacobian->row(k) = xy[k].v.transpose() / ray.sigma_mm;
  }
  return true;
}

}  // namespace

bool IntersectionOptions::Check() const {
  CHECK_OPTION_GE(max_iterations, 0);
  CHECK_OPTION_GT(tolerance_m, 0.0);
  CHECK_OPTION_GE(min_angle_rad, 0.0);
  return true;
}

bool IntersectRaysLinear(const std::vector<IntersectionRay>& rays,
                         Eigen::Vector3d* point_in_mapping) {
  if (rays.size() < 2) return false;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const IntersectionRay& ray : rays) {
    THROW_CHECK(ray.camera != nullptr);
    const Eigen::Vector3d d =
        ray.eo.mapping_from_camera * ray.camera->RayFromImage(ray.xy_mm);
    const Eigen::Matrix3d projector =
        Eigen::Matrix3d::Identity() - d * d.transpose();
    a += projector;
    b += projector * ray.eo.center_in_mapping;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s[2] > 1e-12 * s[0])) return false;
  *point_in_mapping = svd.solve(b);
  return point_in_mapping->allFinite();
}

IntersectionResult IntersectRays(const std::vector<IntersectionRay>& rays,
                                 const IntersectionOptions& options) {
  THROW_CHECK(options.Check());
  IntersectionResult result;
  if (rays.size() < 2) return result;
  // Largest angle between any two rays.
  std::vector<Eigen::Vector3d> directions;
  for (const IntersectionRay& ray : rays) {
    THROW_CHECK(ray.camera != nullptr);
    THROW_CHECK_GT(ray.sigma_mm, 0.0);
    directions.push_back(ray.eo.mapping_from_camera *
                         ray.camera->RayFromImage(ray.xy_mm));
  }
  for (size_t i = 0; i < directions.size(); ++i) {
    for (size_t j = i + 1; j < directions.size(); ++j) {
      const double angle =
          std::acos(std::clamp(directions[i].dot(directions[j]), -1.0, 1.0));
      result.max_angle_rad = std::max(result.max_angle_rad, angle);
    }
  }
  if (result.max_angle_rad < options.min_angle_rad) return result;
  Eigen::Vector3d x;
  if (!IntersectRaysLinear(rays, &x)) return result;

  const int num_residuals = 2 * static_cast<int>(rays.size());
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  double sum_squares = 0.0;
  bool converged = options.max_iterations == 0;
  for (int iter = 0; iter <= options.max_iterations; ++iter) {
    normal.setZero();
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    sum_squares = 0.0;
    for (const IntersectionRay& ray : rays) {
      Eigen::Vector2d e;
      Eigen::Matrix<double, 2, 3> j;
      if (!RayResidual(ray, x, &e, &j)) return result;  // behind a camera
      normal += j.transpose() * j;
      gradient += j.transpose() * e;
      sum_squares += e.squaredNorm();
    }
    if (iter == options.max_iterations || converged) break;
    const Eigen::Vector3d step = normal.ldlt().solve(-gradient);
    if (!step.allFinite()) return result;
    x += step;
    if (step.norm() < options.tolerance_m) converged = true;
  }
  if (!converged) return result;

  result.point_in_mapping = x;
  result.redundancy = num_residuals - 3;
  result.sigma0 =
      result.redundancy > 0 ? std::sqrt(sum_squares / result.redundancy) : 0.0;
  const double variance_factor =
      result.redundancy > 0 ? result.sigma0 * result.sigma0 : 1.0;
  result.covariance = variance_factor * normal.inverse();
  for (const IntersectionRay& ray : rays) {
    Eigen::Vector2d e;
    Eigen::Matrix<double, 2, 3> j;
    RayResidual(ray, x, &e, &j);
    result.residuals_mm.push_back(e * ray.sigma_mm);
  }
  result.success = result.covariance.allFinite();
  return result;
}

}  // namespace aat

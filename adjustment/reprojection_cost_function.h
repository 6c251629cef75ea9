// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The image-coordinate observation of cost_functors.h's
// ReprojectionCostFunctor with analytic derivatives: the same residual
// (x'(params) - x'_obs) / sigma of seed eq. 1 with the additional parameters
// of core/camera.h, derived by hand below. It is the adjustment's most
// frequent residual (millions in a large block); automatic differentiation
// over its 18 parameters was the largest share of an iteration.
//
// Derivation (u_n, v_n the normalised image coordinates):
//   P = R^T (X - X0),  u_n = -Px / Pz,  v_n = -Py / Pz
//   r2 = u_n^2 + v_n^2,  rad = k1 r2 + k2 r2^2 + k3 r2^3
//   fx = u_n (1 + rad) + p1 (r2 + 2 u_n^2) + 2 p2 u_n v_n
//   fy = v_n (1 + rad) + p2 (r2 + 2 v_n^2) + 2 p1 u_n v_n
//   x' = x0 + c fx,  y' = y0 + c fy        (= core/camera.h's projection)
// so d/dc = (fx, fy), d/dk1 = c r2 (u_n, v_n), d/dp1 = c (r2 + 2 u_n^2,
// 2 u_n v_n), ..., and through (u_n, v_n) the chain to P.
// The rotation block is the unit quaternion (x, y, z, w) of R = R_c^m with
//   R^T d = (w^2 - v.v) d + 2 v (v.d) - 2 w (v x d),
//   d(R^T d)/dw = 2 w d - 2 v x d,
//   d(R^T d)/dv = 2 (v.d) I + 2 v d^T - 2 d v^T + 2 w [d]x,
// exact along the tangent of the unit sphere (EigenQuaternionManifold
// applies its Plus Jacobian); the derivative across it is not used.
//
// The weight 1/sigma can be changed after the residual block was added to a
// problem (set_sigma_mm): the adjuster re-weights tie points by variance
// component estimation and down-weights rejected ones without rebuilding the
// problem.

#include "core/camera.h"

#include <Eigen/Core>
#include <ceres/sized_cost_function.h>

namespace aat {

class ReprojectionCostFunction
    : public ceres::SizedCostFunction<2, kNumCameraParams, 3, 4, 3> {
 public:
  ReprojectionCostFunction(const Eigen::Vector2d& observed_xy_mm,
                           double sigma_mm);

  // Blocks: intrinsics[8], center[3], rotation[4] (x, y, z, w), point[3].
  // Returns false for a point behind the camera.
  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

  // 1 / sigma; 0 makes the residual and its derivatives zero.
  void set_inverse_sigma(double inverse_sigma) { inv_sigma_ = inverse_sigma; }
  double inverse_sigma() const { return inv_sigma_; }

 private:
  Eigen::Vector2d observed_xy_mm_;
  double inv_sigma_;
};

}  // namespace aat

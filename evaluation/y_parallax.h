// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Y-parallax of a stereo model in the normal case (DESIGN.md section 4, seed
// table 7).
//
// Both images of a model are rotated into the normal case: a common rotation
// R_n whose x axis lies along the base b = X0_2 - X0_1 and whose z axis is
// the mean of the two cameras' z' axes made orthogonal to the base. An image
// ray d_i = R_i (x' - x0, y' - y0, -c) (distortion removed) is expressed in
// that frame, d_i^n = R_n^T d_i, and projected onto the normal-case image
// plane at the distance c: (x^n, y^n) = -c (d^n_x, d^n_y) / d^n_z. With a
// perfect relative orientation the rays of a tie point intersect and
// y^n_1 = y^n_2; the y-parallax is p_y = y^n_1 - y^n_2, in image millimetres
// at the scale of c.

#include "core/camera.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <vector>

namespace aat {

// The normal-case rotation (mapping_from_normal) of a model; THROW_CHECK
// when the two projection centres coincide.
Eigen::Matrix3d NormalCaseRotation(const ExteriorOrientation& left,
                                   const ExteriorOrientation& right);

// Y-parallax (mm at the scale of `left_camera`'s c) of one tie point measured
// at xy_left_mm in the left image and xy_right_mm in the right image.
double YParallax(const Camera& left_camera,
                 const ExteriorOrientation& left,
                 const Eigen::Vector2d& xy_left_mm,
                 const Camera& right_camera,
                 const ExteriorOrientation& right,
                 const Eigen::Vector2d& xy_right_mm,
                 const Eigen::Matrix3d& mapping_from_normal);

// RMS of the y-parallaxes of many tie points of one model (mm); 0 for none.
double RmsYParallax(const Camera& left_camera,
                    const ExteriorOrientation& left,
                    const std::vector<Eigen::Vector2d>& xy_left_mm,
                    const Camera& right_camera,
                    const ExteriorOrientation& right,
                    const std::vector<Eigen::Vector2d>& xy_right_mm);

}  // namespace aat

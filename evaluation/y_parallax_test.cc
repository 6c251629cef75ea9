// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/y_parallax.h"

#include "core/rotation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aat {
namespace {

// Two vertical photographs (R = I: image x' east, y' north, looking down) at
// height H above flat ground, base B along east. The right camera is in truth
// rotated by delta about the base (x axis), but the orientation used is the
// unrotated one. Hand derivation for a ground point at (X, Y, 0), camera 1
// at the origin, camera 2 at (B, 0): with tan(theta) = Y / H,
//   y1 = c tan(theta)
//   true camera frame of image 2: P = Rx(delta)^T (X - B, Y, -H), so
//   y2 = -c P_y / P_z = c (Y cos d - H sin d) / (Y sin d + H cos d)
//      = c tan(theta - delta)
//   p_y = y1 - y2 = c (tan(theta) - tan(theta - delta)),
// which is c tan(delta) directly below the cameras (theta = 0:
// p_y = c tan(delta) for Y = 0).
TEST(YParallax, RotationErrorAboutTheBase) {
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = 153.0;
  camera.pixel_pitch_mm = 0.012;
  camera.width_px = camera.height_px = 19166;
  const double height = 800.0, base = 368.0, delta = 1e-4;  // 6.4 mgon
  ExteriorOrientation left, right_used, right_true;
  left.center_in_mapping = Eigen::Vector3d(0, 0, height);
  right_used.center_in_mapping = Eigen::Vector3d(base, 0, height);
  right_true = right_used;
  right_true.mapping_from_camera = RotationX(delta);

  const Eigen::Matrix3d normal = NormalCaseRotation(left, right_used);
  EXPECT_TRUE(normal.isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  for (const double ground_y : {0.0, 250.0, -300.0}) {
    SCOPED_TRACE(ground_y);
    const Eigen::Vector3d ground(180.0, ground_y, 0.0);
    Eigen::Vector2d xy_left, xy_right;
    ASSERT_TRUE(camera.Project(left.CameraFromMapping(ground), &xy_left));
    ASSERT_TRUE(
        camera.Project(right_true.CameraFromMapping(ground), &xy_right));
    const double theta = std::atan2(ground_y, height);
    const double expected =
        camera.camera_constant_mm * (std::tan(theta) - std::tan(theta - delta));
    const double py =
        YParallax(camera, left, xy_left, camera, right_used, xy_right, normal);
    EXPECT_NEAR(py, expected, 1e-12);
    // Directly below (Y = 0): c tan(delta) = 15.3 um.
    if (ground_y == 0.0) {
      EXPECT_NEAR(py * 1e3, 15.3, 1e-3);
    }
    // The correct orientation has no y-parallax.
    EXPECT_NEAR(YParallax(camera,
                          left,
                          xy_left,
                          camera,
                          right_true,
                          xy_right,
                          NormalCaseRotation(left, right_true)),
                0.0,
                1e-12);
  }
}

TEST(YParallax, RmsOfNoPointsIsZero) {
  Camera camera;
  camera.camera_constant_mm = 100.0;
  ExteriorOrientation a, b;
  b.center_in_mapping.x() = 1.0;
  EXPECT_EQ(RmsYParallax(camera, a, {}, camera, b, {}), 0.0);
}

TEST(YParallax, CoincidentCentresAreRejected) {
  ExteriorOrientation a, b;
  EXPECT_THROW(NormalCaseRotation(a, b), std::invalid_argument);
}

}  // namespace
}  // namespace aat

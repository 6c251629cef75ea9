// SPDX-License-Identifier: BSD-3-Clause
#include "core/camera.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

Camera SmallCamera() {
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = 100.0;
  camera.pixel_pitch_mm = 0.01;
  camera.width_px = 3;
  camera.height_px = 5;
  return camera;
}

TEST(Camera, PixelToImageByHand) {
  const Camera camera = SmallCamera();
  // Centre of the top-left pixel: x' = (0 - 1) * 0.01, y' = (2 - 0) * 0.01.
  EXPECT_TRUE(
      camera.ImageFromPixel({0, 0}).isApprox(Eigen::Vector2d(-0.01, 0.02)));
  // The image centre (col 1, row 2) is the origin.
  EXPECT_TRUE(camera.ImageFromPixel({1, 2}).isZero(1e-15));
  // Bottom-right pixel centre (2, 4): (+0.01, -0.02).
  EXPECT_TRUE(
      camera.ImageFromPixel({2, 4}).isApprox(Eigen::Vector2d(0.01, -0.02)));
  EXPECT_TRUE(
      camera.PixelFromImage({0.01, -0.02}).isApprox(Eigen::Vector2d(2, 4)));
}

TEST(Camera, CollinearityByHand) {
  Camera camera = SmallCamera();
  camera.principal_point_mm = Eigen::Vector2d(0.02, -0.01);
  // A point 10 m below the camera (the camera looks along -z'), 1 m along x'
  // and 2 m along y': x' = x0 + c * 1 / 10, y' = y0 + c * 2 / 10.
  Eigen::Vector2d xy;
  ASSERT_TRUE(camera.Project({1.0, 2.0, -10.0}, &xy));
  EXPECT_NEAR(xy.x(), 0.02 + 10.0, 1e-12);
  EXPECT_NEAR(xy.y(), -0.01 + 20.0, 1e-12);
  // Behind the camera: no projection.
  EXPECT_FALSE(camera.Project({1.0, 2.0, 10.0}, &xy));
  EXPECT_FALSE(camera.Project({1.0, 2.0, 0.0}, &xy));
}

TEST(Camera, DistortionByHand) {
  Camera camera = SmallCamera();
  camera.k1 = 0.1;
  camera.p1 = 0.01;
  camera.p2 = -0.02;
  // Ideal reduced coordinates u = 10, v = 20 (mm), c = 100: un = 0.1,
  // vn = 0.2, r^2 = 0.05. dx = c [un k1 r^2 + p1 (r^2 + 2 un^2) + 2 p2 un vn]
  //   = 100 [0.1*0.1*0.05 + 0.01*(0.05+0.02) + 2*(-0.02)*0.02] = 0.04 mm;
  // dy = c [vn k1 r^2 + p2 (r^2 + 2 vn^2) + 2 p1 un vn]
  //   = 100 [0.2*0.1*0.05 + (-0.02)*(0.05+0.08) + 2*0.01*0.02] = -0.12 mm.
  Eigen::Vector2d xy;
  ASSERT_TRUE(camera.Project({1.0, 2.0, -10.0}, &xy));
  EXPECT_NEAR(xy.x(), 10.0 + 0.04, 1e-12);
  EXPECT_NEAR(xy.y(), 20.0 - 0.12, 1e-12);
  // The ray back through the distorted point is the original direction.
  const Eigen::Vector3d ray = camera.RayFromImage(xy);
  EXPECT_TRUE(
      ray.isApprox(Eigen::Vector3d(1.0, 2.0, -10.0).normalized(), 1e-12));
}

TEST(Camera, ParamsRoundTrip) {
  Camera camera = SmallCamera();
  Eigen::Matrix<double, kNumCameraParams, 1> params;
  params << 153.0, 0.01, -0.02, 1e-3, 2e-4, 3e-5, 4e-6, 5e-7;
  camera.SetParams(params);
  EXPECT_EQ(camera.camera_constant_mm, 153.0);
  EXPECT_EQ(camera.principal_point_mm.y(), -0.02);
  EXPECT_EQ(camera.p2, 5e-7);
  EXPECT_EQ(camera.Params(), params);
  EXPECT_STREQ(CameraParamName(kParamK3), "k3");
}

}  // namespace
}  // namespace aat

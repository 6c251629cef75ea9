// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/intersection.h"

#include "core/rotation.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace aat {
namespace {

Camera TestCamera() {
  Camera camera;
  camera.camera_constant_mm = 153.0;
  camera.principal_point_mm = Eigen::Vector2d(-0.007, 0.065);
  camera.pixel_pitch_mm = 0.012;
  camera.width_px = camera.height_px = 19000;
  camera.k1 = 2e-5;
  camera.p1 = 1e-6;
  return camera;
}

// Rays of `point` from `n` cameras along a line at 765 m, with noise.
std::vector<IntersectionRay> MakeRays(const Camera& camera,
                                      const Eigen::Vector3d& point,
                                      int n,
                                      double sigma_mm,
                                      std::mt19937* rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<IntersectionRay> rays;
  for (int i = 0; i < n; ++i) {
    IntersectionRay ray;
    ray.camera = &camera;
    ray.eo.center_in_mapping = Eigen::Vector3d(-460.0 + 460.0 * i, 30.0, 765.0);
    ray.eo.mapping_from_camera = RotationFromOpk(0.01 * i, -0.01, 0.02);
    Eigen::Vector2d xy;
    EXPECT_TRUE(camera.Project(ray.eo.CameraFromMapping(point), &xy));
    ray.xy_mm = xy + sigma_mm * Eigen::Vector2d(normal(*rng), normal(*rng));
    ray.sigma_mm = sigma_mm > 0 ? sigma_mm : 0.006;
    rays.push_back(ray);
  }
  return rays;
}

TEST(IntersectRays, Nominal) {
  std::mt19937 rng(1);
  const Camera camera = TestCamera();
  const Eigen::Vector3d point(100.0, -50.0, 12.0);
  const auto rays = MakeRays(camera, point, 3, 0.0, &rng);
  Eigen::Vector3d linear;
  ASSERT_TRUE(IntersectRaysLinear(rays, &linear));
  EXPECT_LT((linear - point).norm(), 1e-6);
  const IntersectionResult result = IntersectRays(rays);
  ASSERT_TRUE(result.success);
  EXPECT_LT((result.point_in_mapping - point).norm(), 1e-6);
  EXPECT_EQ(result.redundancy, 3);  // 2 * 3 rays - 3 unknowns
  EXPECT_EQ(result.residuals_mm.size(), 3u);
  EXPECT_GT(result.max_angle_rad, 0.5);
}

TEST(IntersectRays, NoisySigma0AndCovariance) {
  // Over many points, sigma0 averages ~1 and the errors follow the covariance.
  std::mt19937 rng(2);
  const Camera camera = TestCamera();
  double sum_sigma0_sq = 0.0, sum_chi2 = 0.0;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d point(
        std::uniform_real_distribution<double>(-300, 300)(rng),
        std::uniform_real_distribution<double>(-300, 300)(rng),
        10.0);
    const auto rays = MakeRays(camera, point, 3, 0.006, &rng);
    const IntersectionResult result = IntersectRays(rays);
    ASSERT_TRUE(result.success);
    sum_sigma0_sq += result.sigma0 * result.sigma0;
    // With sigma0 = 1 the covariance is (A^T A)^-1.
    const Eigen::Matrix3d unscaled =
        result.covariance / (result.sigma0 * result.sigma0);
    const Eigen::Vector3d e = result.point_in_mapping - point;
    sum_chi2 += e.dot(unscaled.inverse() * e);
  }
  EXPECT_NEAR(sum_sigma0_sq / n, 1.0, 0.15);
  EXPECT_NEAR(sum_chi2 / n, 3.0, 0.5);  // chi-square with 3 dof
}

TEST(IntersectRays, TooFewOrParallelRays) {
  std::mt19937 rng(3);
  const Camera camera = TestCamera();
  auto rays = MakeRays(camera, Eigen::Vector3d(0, 0, 0), 1, 0.0, &rng);
  EXPECT_FALSE(IntersectRays(rays).success);
  // Two rays from the same centre are parallel.
  rays.push_back(rays[0]);
  EXPECT_FALSE(IntersectRays(rays).success);
}

TEST(IntersectionOptions, Check) {
  EXPECT_TRUE(IntersectionOptions().Check());
  IntersectionOptions options;
  options.tolerance_m = 0.0;
  EXPECT_FALSE(options.Check());
  options = IntersectionOptions();
  options.max_iterations = -1;
  EXPECT_FALSE(options.Check());
}

}  // namespace
}  // namespace aat

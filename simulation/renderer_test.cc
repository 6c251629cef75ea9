// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/renderer.h"

#include "core/rotation.h"
#include "simulation/terrain.h"
#include "simulation/texture.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace aat {
namespace {

// A small digital frame camera with all distortion terms: f = c/p = 1666.7 px,
// k1 = -0.05 moves the format corners by about 6 px.
Camera TestCamera(int width_px = 1200, int height_px = 900) {
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = 10.0;
  camera.pixel_pitch_mm = 0.006;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.principal_point_mm = Eigen::Vector2d(0.012, -0.018);
  camera.k1 = -0.05;
  camera.k2 = 0.01;
  camera.k3 = 0.0;
  camera.p1 = 1e-4;
  camera.p2 = -5e-5;
  return camera;
}

// 300 m above ground, slightly tilted, kappa 0.4 rad: GSD ~0.18 m.
ExteriorOrientation TestEo(double height_m = 300.0) {
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Vector3d(3.0, -2.0, height_m);
  eo.mapping_from_camera = RotationFromOpk(0.02, -0.03, 0.4);
  return eo;
}

Eigen::Vector2d ProjectToPixel(const Camera& camera,
                               const ExteriorOrientation& eo,
                               const Eigen::Vector3d& x) {
  Eigen::Vector2d xy;
  EXPECT_TRUE(camera.Project(eo.CameraFromMapping(x), &xy));
  return camera.PixelFromImage(xy);
}

struct CornerErrors {
  int count = 0;
  double max_px = 0.0;
  double rms_px = 0.0;
};

// Saddle point of a checkerboard corner: the image smoothed with a Gaussian
// (sigma 1.5 px) is point-symmetric about the corner of an X-junction (also
// under an affine warp), so its stationary point is the corner. A quadratic
// a x^2 + b xy + c y^2 + d x + e y + f is fitted by Gaussian-weighted least
// squares (weight sigma 2 px, window 15 x 15 px: the weights are cut at 3.5
// sigma, so the window's position on the pixel grid does not bias the fit)
// and the estimate re-centred until it moves less than 1e-5 px.
bool SaddlePoint(const cv::Mat& smooth, Eigen::Vector2d* q) {
  const int radius = 7;
  for (int iter = 0; iter < 20; ++iter) {
    const int cx = static_cast<int>(std::lround(q->x()));
    const int cy = static_cast<int>(std::lround(q->y()));
    if (cx - radius < 0 || cy - radius < 0 || cx + radius >= smooth.cols ||
        cy + radius >= smooth.rows) {
      return false;
    }
    Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
    for (int y = cy - radius; y <= cy + radius; ++y) {
      for (int x = cx - radius; x <= cx + radius; ++x) {
        const double dx = x - q->x(), dy = y - q->y();
        const double w = std::exp(-(dx * dx + dy * dy) / (2.0 * 2.0 * 2.0));
        Eigen::Matrix<double, 6, 1> a;
        a << dx * dx, dx * dy, dy * dy, dx, dy, 1.0;
        normal += w * a * a.transpose();
        rhs += w * a * smooth.at<float>(y, x);
      }
    }
    const Eigen::Matrix<double, 6, 1> p = normal.ldlt().solve(rhs);
    Eigen::Matrix2d hessian;
    hessian << 2.0 * p[0], p[1], p[1], 2.0 * p[2];
    if (hessian.determinant() >= 0.0) return false;  // not a saddle
    const Eigen::Vector2d step =
        -hessian.inverse() * Eigen::Vector2d(p[3], p[4]);
    if (step.norm() > 3.0) return false;
    *q += step;
    if (step.norm() < 1e-5) return true;
  }
  return true;
}

// Detects every checkerboard corner (a * square, b * square, H) that
// projects at least 12 px inside the image, starting 0.5 px off the truth,
// and compares with the true projection (Camera::Project of the ground
// point). `use_opencv`: cv::cornerSubPix instead of the saddle fit.
CornerErrors MeasureCorners(const cv::Mat& image,
                            const Camera& camera,
                            const ExteriorOrientation& eo,
                            const Terrain& terrain,
                            double square_m,
                            bool use_opencv = false) {
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  cv::Mat smooth;
  gray.convertTo(smooth, CV_32F);
  cv::GaussianBlur(smooth, smooth, cv::Size(0, 0), 1.5);
  std::vector<Eigen::Vector2d> truth, detected;
  const double margin = 12.0;
  for (int a = -60; a <= 60; ++a) {
    for (int b = -60; b <= 60; ++b) {
      const double x = a * square_m, y = b * square_m;
      const Eigen::Vector3d ground(x, y, terrain.HeightAt(x, y));
      const Eigen::Vector2d pixel = ProjectToPixel(camera, eo, ground);
      if (pixel.x() < margin || pixel.y() < margin ||
          pixel.x() > camera.width_px - 1 - margin ||
          pixel.y() > camera.height_px - 1 - margin) {
        continue;
      }
      truth.push_back(pixel);
      detected.push_back(pixel + Eigen::Vector2d(0.4, -0.3));
    }
  }
  if (use_opencv) {
    std::vector<cv::Point2f> points;
    for (const Eigen::Vector2d& p : detected) points.emplace_back(p.x(), p.y());
    cv::cornerSubPix(
        gray,
        points,
        cv::Size(5, 5),
        cv::Size(-1, -1),
        cv::TermCriteria(
            cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-5));
    for (size_t k = 0; k < points.size(); ++k) {
      detected[k] = Eigen::Vector2d(points[k].x, points[k].y);
    }
  } else {
    for (Eigen::Vector2d& p : detected) EXPECT_TRUE(SaddlePoint(smooth, &p));
  }
  CornerErrors errors;
  errors.count = static_cast<int>(truth.size());
  double sum2 = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    const double e = (detected[k] - truth[k]).norm();
    errors.max_px = std::max(errors.max_px, e);
    sum2 += e * e;
  }
  errors.rms_px = truth.empty() ? 0.0 : std::sqrt(sum2 / truth.size());
  return errors;
}

void ReportCorners(const char* name, const CornerErrors& errors) {
  std::printf("[ corners  ] %s: %d corners, max %.4f px, RMS %.4f px\n",
              name,
              errors.count,
              errors.max_px,
              errors.rms_px);
  ::testing::Test::RecordProperty(std::string(name) + "_max_px",
                                  std::to_string(errors.max_px));
  ::testing::Test::RecordProperty(std::string(name) + "_rms_px",
                                  std::to_string(errors.rms_px));
}

// Checkerboard of 3 m squares, corners at multiples of 3 m.
Texture TestBoard(int texels_per_square) {
  return MakeCheckerboardTexture(
      3.0, texels_per_square, 8, 8, Eigen::Vector2d(0.0, 0.0));
}

TEST(Terrain, FlatPlaneIntersection) {
  const Terrain terrain = MakePlaneTerrain(Eigen::Vector2d(-500, -500),
                                           Eigen::Vector2d(1000, 1000),
                                           10.0,
                                           42.0,
                                           Eigen::Vector2d::Zero());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  const Eigen::Vector3d origin(1.0, 2.0, 800.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d direction =
        Eigen::Vector3d(uniform(rng), uniform(rng), -1.0).normalized();
    const std::optional<double> t = terrain.IntersectRay(origin, direction);
    ASSERT_TRUE(t);
    const double expected = (origin.z() - 42.0) / -direction.z();
    EXPECT_NEAR(*t, expected, 1e-4);  // sub-millimetre
  }
}

TEST(Terrain, TiltedPlaneIntersection) {
  // H = a + b x + c y, reproduced exactly by the bilinear grid; closed form
  // t = (Oz - a - b Ox - c Oy) / (b dx + c dy - dz).
  const double a = 12.0, b = 0.08, c = -0.05;
  const Terrain terrain = MakePlaneTerrain(Eigen::Vector2d(-600, -600),
                                           Eigen::Vector2d(1200, 1200),
                                           7.0,
                                           a,
                                           Eigen::Vector2d(b, c));
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> uniform(-0.6, 0.6);
  const Eigen::Vector3d origin(-20.0, 35.0, 500.0);
  double max_error = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d d =
        Eigen::Vector3d(uniform(rng), uniform(rng), -1.0).normalized();
    const std::optional<double> t = terrain.IntersectRay(origin, d);
    ASSERT_TRUE(t);
    const double expected = (origin.z() - a - b * origin.x() - c * origin.y()) /
                            (b * d.x() + c * d.y() - d.z());
    max_error = std::max(max_error, std::abs(*t - expected));
    // Newton from a start 2 m off converges to the same point.
    double t_newton = expected + 2.0;
    ASSERT_TRUE(terrain.RefineRayIntersection(origin, d, &t_newton));
    EXPECT_NEAR(t_newton, expected, 1e-4);
  }
  std::printf("[ terrain  ] tilted plane: max |t - t_exact| = %.2e m\n",
              max_error);
  EXPECT_LT(max_error, 1e-4);
}

TEST(Terrain, GeneratedReliefHasRequestedRange) {
  TerrainOptions options;
  options.relief_m = 18.0;
  options.mean_height_m = 100.0;
  const Terrain terrain = MakeTerrain(options);
  EXPECT_NEAR(terrain.max_height_m() - terrain.min_height_m(), 18.0, 1e-9);
  EXPECT_NEAR(terrain.MeanHeight(), 100.0, 1e-9);
  // Deterministic for a seed, different for another.
  const Terrain again = MakeTerrain(options);
  EXPECT_EQ(terrain.HeightAt(123.4, -56.7), again.HeightAt(123.4, -56.7));
  options.seed = 2;
  EXPECT_NE(MakeTerrain(options).HeightAt(123.4, -56.7),
            terrain.HeightAt(123.4, -56.7));
}

TEST(Terrain, ReliefIntersectionLiesOnSurface) {
  TerrainOptions options;
  options.relief_m = 30.0;
  const Terrain terrain = MakeTerrain(options);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-0.7, 0.7);
  const Eigen::Vector3d origin(10.0, -30.0, 400.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d d =
        Eigen::Vector3d(uniform(rng), uniform(rng), -1.0).normalized();
    const std::optional<Eigen::Vector3d> x =
        terrain.IntersectRayPoint(origin, d);
    ASSERT_TRUE(x);
    EXPECT_NEAR(x->z(), terrain.HeightAt(x->x(), x->y()), 1e-4);
  }
}

TEST(RenderOptions, Check) {
  EXPECT_TRUE(RenderOptions().Check());
  RenderOptions options;
  options.noise_sigma = -1.0;
  EXPECT_FALSE(options.Check());
  options = RenderOptions();
  options.jpeg_quality = 101;
  EXPECT_FALSE(options.Check());
  options = RenderOptions();
  options.supersampling = 0;
  EXPECT_FALSE(options.Check());
  options = RenderOptions();
  options.coarse_grid_step_px = 0;
  EXPECT_FALSE(options.Check());
  options = RenderOptions();
  options.lod_bias = 3.0;
  EXPECT_FALSE(options.Check());
  options = RenderOptions();
  options.num_threads = -1;
  EXPECT_FALSE(options.Check());
  EXPECT_TRUE(TerrainOptions().Check());
  TerrainOptions terrain_options;
  terrain_options.spacing_m = 0.0;
  EXPECT_FALSE(terrain_options.Check());
}

// Ground texels smaller than the ground pixel (texel 0.094 m, GSD ~0.18 m):
// the pyramid filters.
TEST(RenderImage, Nominal) {
  const Camera camera = TestCamera();
  const ExteriorOrientation eo = TestEo();
  const Terrain terrain = MakePlaneTerrain(Eigen::Vector2d(-400, -400),
                                           Eigen::Vector2d(800, 800),
                                           10.0,
                                           0.0,
                                           Eigen::Vector2d::Zero());
  const Texture texture = TestBoard(32);
  RenderSummary summary;
  const cv::Mat image =
      RenderImage(camera, eo, terrain, texture, RenderOptions(), &summary);
  ASSERT_EQ(image.cols, 1200);
  ASSERT_EQ(image.rows, 900);
  ASSERT_EQ(image.type(), CV_8UC1);
  EXPECT_EQ(summary.num_missed_samples, 0);
  const CornerErrors errors = MeasureCorners(image, camera, eo, terrain, 3.0);
  ReportCorners("flat", errors);
  EXPECT_GT(errors.count, 1500);
  EXPECT_LT(errors.max_px, 0.05);
}

TEST(RenderImage, CornersOverRelief) {
  const Camera camera = TestCamera();
  const ExteriorOrientation eo = TestEo();
  TerrainOptions options;
  options.relief_m = 15.0;  // 5 % of the flying height
  options.min_corner_in_mapping = Eigen::Vector2d(-400, -400);
  options.size_m = Eigen::Vector2d(800, 800);
  const Terrain terrain = MakeTerrain(options);
  RenderSummary summary;
  const cv::Mat image = RenderImage(
      camera, eo, terrain, TestBoard(32), RenderOptions(), &summary);
  std::printf("[ render   ] relief: %lld of %lld rays needed the full march\n",
              static_cast<long long>(summary.num_fallback_samples),
              static_cast<long long>(summary.num_samples));
  const CornerErrors errors = MeasureCorners(image, camera, eo, terrain, 3.0);
  ReportCorners("relief", errors);
  EXPECT_GT(errors.count, 1500);
  EXPECT_LT(errors.max_px, 0.05);
}

// Nadir view with the board's edges along the pixel rows and columns: the
// case most prone to aliasing (all corners share a sub-pixel phase).
TEST(RenderImage, CornersNadirAxisAligned) {
  Camera camera = TestCamera();
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Vector3d(0.1, 0.1, 300.0);
  const Terrain terrain;  // flat at 0
  const cv::Mat image = RenderImage(camera, eo, terrain, TestBoard(32));
  const CornerErrors errors = MeasureCorners(image, camera, eo, terrain, 3.0);
  ReportCorners("nadir_axis_aligned", errors);
  EXPECT_LT(errors.max_px, 0.05);
}

// Ground texels larger than the ground pixel (texel 0.375 m): bilinear.
TEST(RenderImage, CornersWhenMagnified) {
  const Camera camera = TestCamera();
  const ExteriorOrientation eo = TestEo();
  TerrainOptions options;
  options.relief_m = 15.0;
  const Terrain terrain = MakeTerrain(options);
  RenderOptions render_options;
  render_options.supersampling = 2;
  const cv::Mat image =
      RenderImage(camera, eo, terrain, TestBoard(8), render_options);
  const CornerErrors errors = MeasureCorners(image, camera, eo, terrain, 3.0);
  ReportCorners("relief_magnified_ss2", errors);
  EXPECT_LT(errors.max_px, 0.05);
}

// Pixels see the ground point that the exact ray-terrain intersection gives,
// i.e. the renderer's interpolated start plus refinement is exact.
TEST(RenderImage, GroundPointOfPixelRoundTrip) {
  const Camera camera = TestCamera();
  const ExteriorOrientation eo = TestEo();
  TerrainOptions options;
  options.relief_m = 15.0;
  const Terrain terrain = MakeTerrain(options);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0, 0),
                                       Eigen::Vector2d(1199, 899),
                                       Eigen::Vector2d(600.3, 17.8),
                                       Eigen::Vector2d(5.5, 880.25)}) {
    const std::optional<Eigen::Vector3d> x =
        GroundPointOfPixel(camera, eo, terrain, pixel);
    ASSERT_TRUE(x);
    EXPECT_LT((ProjectToPixel(camera, eo, *x) - pixel).norm(), 1e-6);
  }
}

// A checkerboard of 8 cm squares seen with 18 cm pixels: far above the
// Nyquist frequency. Point sampling (what a renderer without filtering
// does) gives a moire of full contrast; the rendered image must be flat at
// the texture's mean.
TEST(RenderImage, NoAliasingOfFineTexture) {
  const Camera camera = TestCamera(400, 300);
  const ExteriorOrientation eo = TestEo();
  const Terrain terrain;  // flat at 0
  const Texture texture = MakeCheckerboardTexture(
      0.08, 4, 16, 16, Eigen::Vector2d(0.0, 0.0), 40, 215);
  const double mean = texture.MeanValue()[0];
  EXPECT_NEAR(mean, 127.5, 1e-9);
  const cv::Mat image = RenderImage(camera, eo, terrain, texture);
  cv::Scalar rendered_mean, rendered_std;
  cv::meanStdDev(image, rendered_mean, rendered_std);
  // The unfiltered reference: level 0 at the exact ground point of each
  // pixel centre.
  cv::Mat point_sampled(image.size(), CV_32F);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const std::optional<Eigen::Vector3d> x =
          GroundPointOfPixel(camera, eo, terrain, Eigen::Vector2d(c, r));
      float value;
      texture.Sample(x->x(), x->y(), 0.0, &value);
      point_sampled.at<float>(r, c) = value;
    }
  }
  cv::Scalar point_mean, point_std;
  cv::meanStdDev(point_sampled, point_mean, point_std);
  std::printf(
      "[ aliasing ] texture mean %.1f; rendered mean %.2f std %.2f; "
      "point-sampled mean %.2f std %.2f\n",
      mean,
      rendered_mean[0],
      rendered_std[0],
      point_mean[0],
      point_std[0]);
  EXPECT_NEAR(rendered_mean[0], mean, 2.0);
  EXPECT_LT(rendered_std[0], 3.0);
  EXPECT_GT(point_std[0], 30.0);  // what the filtering removes
}

TEST(RenderImage, DeterministicAndThreadIndependent) {
  const Camera camera = TestCamera(320, 240);
  const ExteriorOrientation eo = TestEo();
  const Terrain terrain = MakeTerrain(TerrainOptions());
  const Texture texture = TestBoard(16);
  RenderOptions options;
  options.noise_sigma = 3.0;
  options.num_threads = 1;
  const cv::Mat one = RenderImage(camera, eo, terrain, texture, options);
  options.num_threads = 2;
  const cv::Mat two = RenderImage(camera, eo, terrain, texture, options);
  EXPECT_EQ(cv::norm(one, two, cv::NORM_INF), 0.0);
  options.seed = 2;
  const cv::Mat other = RenderImage(camera, eo, terrain, texture, options);
  EXPECT_GT(cv::norm(one, other, cv::NORM_INF), 0.0);
}

TEST(RenderImage, NoiseHasConfiguredSigma) {
  const Camera camera = TestCamera(400, 300);
  const ExteriorOrientation eo = TestEo();
  const Texture grey(cv::Mat(8, 8, CV_8UC1, cv::Scalar(128)),
                     Eigen::Vector2d(0, 0),
                     1.0,
                     TextureWrap::REPEAT);
  RenderOptions options;
  options.noise_sigma = 5.0;
  const cv::Mat image = RenderImage(camera, eo, Terrain(), grey, options);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  // 120000 samples: the std of the estimated sigma is 5/sqrt(2n) ~ 0.01;
  // rounding to integers adds 1/12 to the variance.
  EXPECT_NEAR(mean[0], 128.0, 0.1);
  EXPECT_NEAR(stddev[0], std::sqrt(25.0 + 1.0 / 12.0), 0.05);
}

TEST(RenderImage, JpegRoundTripAndColour) {
  const Camera camera = TestCamera(320, 240);
  const ExteriorOrientation eo = TestEo();
  cv::Mat bgr(64, 64, CV_8UC3);
  cv::randu(bgr, 0, 255);
  const Texture texture(bgr, Eigen::Vector2d(-20, 20), 0.5);
  const cv::Mat colour = RenderImage(camera, eo, Terrain(), texture);
  EXPECT_EQ(colour.type(), CV_8UC3);
  RenderOptions options;
  options.grayscale = true;
  const cv::Mat grey = RenderImage(camera, eo, Terrain(), texture, options);
  EXPECT_EQ(grey.type(), CV_8UC1);
  options.jpeg_quality = 90;
  const cv::Mat jpeg = RenderImage(camera, eo, Terrain(), texture, options);
  ASSERT_EQ(jpeg.type(), CV_8UC1);
  EXPECT_GT(cv::PSNR(grey, jpeg), 30.0);
  EXPECT_GT(cv::norm(grey, jpeg, cv::NORM_INF), 0.0);
}

TEST(Texture, DefaultTextureLoads) {
  DefaultTextureOptions options;
  options.grayscale = true;
  const Texture texture = MakeDefaultTexture(options);
  EXPECT_EQ(texture.channels(), 1);
  EXPECT_GT(texture.width(), 1000);
  EXPECT_GT(texture.num_levels(), 8);
  // Centred on the mapping origin.
  const Eigen::Vector2d extent = texture.ExtentM();
  EXPECT_NEAR(texture.top_left_in_mapping().x(),
              -0.5 * (extent.x() - texture.texel_size_m()),
              1e-9);
}

}  // namespace
}  // namespace aat

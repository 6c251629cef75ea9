// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/cost_functors.h"

#include "adjustment/reprojection_cost_function.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <ceres/numeric_diff_cost_function.h>
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>
#include <vector>

namespace aat {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A camera pose and a point that it sees, with distortion.
struct Scene {
  double intrinsics[kNumCameraParams] = {
      153.0, -0.007, 0.065, 1e-5, -2e-7, 1e-9, 3e-6, -2e-6};
  double center[3] = {120.0, -40.0, 800.0};
  double rotation[4];
  double point[3] = {230.0, 30.0, 12.0};
  Eigen::Matrix3d mapping_from_camera;
  Scene() {
    mapping_from_camera = RotationFromOpk(0.02, -0.015, 1.3);
    EigenQuaternionFromRotation(mapping_from_camera, rotation);
  }
  Eigen::Vector2d Observed() const {
    const Eigen::Vector3d p = mapping_from_camera.transpose() *
                              (Eigen::Map<const Eigen::Vector3d>(point) -
                               Eigen::Map<const Eigen::Vector3d>(center));
    Eigen::Vector2d xy;
    EXPECT_TRUE(ProjectWithParams(intrinsics, p.data(), xy.data()));
    return xy;
  }
};

// Evaluates `cost` at `blocks`; residuals are filled with NaN first so that a
// functor that forgets one shows up.
std::vector<double> Evaluate(const ceres::CostFunction& cost,
                             const std::vector<double*>& blocks) {
  std::vector<double> residuals(cost.num_residuals(), kNaN);
  EXPECT_TRUE(cost.Evaluate(blocks.data(), residuals.data(), nullptr));
  return residuals;
}

// Compares the autodiff Jacobian of `autodiff` with central numeric
// differences of `numeric` (same functor) in the ambient parameters.
void ExpectJacobiansAgree(const ceres::CostFunction& autodiff,
                          const ceres::CostFunction& numeric,
                          const std::vector<double*>& blocks,
                          double tolerance) {
  const int m = autodiff.num_residuals();
  const std::vector<int32_t>& sizes = autodiff.parameter_block_sizes();
  std::vector<std::vector<double>> ja(sizes.size()), jn(sizes.size());
  std::vector<double*> pa, pn;
  for (size_t b = 0; b < sizes.size(); ++b) {
    ja[b].assign(m * sizes[b], kNaN);
    jn[b].assign(m * sizes[b], kNaN);
    pa.push_back(ja[b].data());
    pn.push_back(jn[b].data());
  }
  std::vector<double> ra(m), rn(m);
  ASSERT_TRUE(autodiff.Evaluate(blocks.data(), ra.data(), pa.data()));
  ASSERT_TRUE(numeric.Evaluate(blocks.data(), rn.data(), pn.data()));
  for (size_t b = 0; b < sizes.size(); ++b) {
    for (int i = 0; i < m * sizes[b]; ++i) {
      const double scale = std::max(1.0, std::abs(jn[b][i]));
      EXPECT_NEAR(ja[b][i], jn[b][i], tolerance * scale)
          << "block " << b << " entry " << i;
    }
  }
}

TEST(ReprojectionCostFunctor, ZeroAtTruth) {
  Scene s;
  std::unique_ptr<ceres::CostFunction> cost(
      ReprojectionCostFunctor::Create(s.Observed(), 0.006));
  const auto r = Evaluate(*cost, {s.intrinsics, s.center, s.rotation, s.point});
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  EXPECT_NEAR(r[1], 0.0, 1e-9);
}

TEST(ReprojectionCostFunctor, WhitenedBySigma) {
  Scene s;
  const Eigen::Vector2d observed =
      s.Observed() + Eigen::Vector2d(0.012, -0.006);
  std::unique_ptr<ceres::CostFunction> cost(
      ReprojectionCostFunctor::Create(observed, 0.006));
  const auto r = Evaluate(*cost, {s.intrinsics, s.center, s.rotation, s.point});
  EXPECT_NEAR(r[0], -2.0, 1e-6);
  EXPECT_NEAR(r[1], 1.0, 1e-6);
}

TEST(ReprojectionCostFunctor, BehindCameraFails) {
  Scene s;
  s.point[2] = 1200.0;  // above the camera that looks down
  std::unique_ptr<ceres::CostFunction> cost(
      ReprojectionCostFunctor::Create(Eigen::Vector2d::Zero(), 0.006));
  double r[2];
  std::vector<double*> blocks = {s.intrinsics, s.center, s.rotation, s.point};
  EXPECT_FALSE(cost->Evaluate(blocks.data(), r, nullptr));
}

TEST(ReprojectionCostFunctor, JacobianMatchesNumeric) {
  Scene s;
  const Eigen::Vector2d observed = s.Observed() + Eigen::Vector2d(0.01, 0.02);
  std::unique_ptr<ceres::CostFunction> autodiff(
      ReprojectionCostFunctor::Create(observed, 0.006));
  ceres::NumericDiffCostFunction<ReprojectionCostFunctor,
                                 ceres::RIDDERS,
                                 2,
                                 kNumCameraParams,
                                 3,
                                 4,
                                 3>
      numeric(new ReprojectionCostFunctor(observed, 0.006));
  ExpectJacobiansAgree(
      *autodiff, numeric, {s.intrinsics, s.center, s.rotation, s.point}, 1e-5);
}

// The analytic ReprojectionCostFunction against the autodiff functor (the
// same model, derivatives by ceres::Jet): residuals and every Jacobian entry
// at random poses, points, distortion and non-unit quaternions, and against
// Ridders' numeric differences.
TEST(ReprojectionCostFunction, EqualsAutodiffAndNumeric) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    Scene s;
    const double scale = 0.5 + 0.5 * (uniform(rng) + 1.0);  // |q| in [0.5, 1.5]
    s.mapping_from_camera = RotationFromOpk(
        0.3 * uniform(rng), 0.3 * uniform(rng), 3.0 * uniform(rng));
    EigenQuaternionFromRotation(s.mapping_from_camera, s.rotation);
    for (double& q : s.rotation) q *= scale;
    for (int i = 0; i < 3; ++i) s.center[i] += 50.0 * uniform(rng);
    for (int i = 0; i < 2; ++i) s.point[i] = s.center[i] + 300.0 * uniform(rng);
    s.point[2] = 20.0 * uniform(rng);
    s.intrinsics[kParamC] = 100.0 + 50.0 * (uniform(rng) + 1.0);
    s.intrinsics[kParamX0] = 0.1 * uniform(rng);
    s.intrinsics[kParamY0] = 0.1 * uniform(rng);
    s.intrinsics[kParamK1] = 1e-5 * uniform(rng) / 1e-4;  // dimensionless
    s.intrinsics[kParamK2] = 1e-3 * uniform(rng);
    s.intrinsics[kParamK3] = 1e-4 * uniform(rng);
    s.intrinsics[kParamP1] = 1e-4 * uniform(rng);
    s.intrinsics[kParamP2] = 1e-4 * uniform(rng);
    const Eigen::Vector2d observed(10.0 * uniform(rng), 10.0 * uniform(rng));
    const double sigma = 0.003 + 0.003 * (uniform(rng) + 1.0);
    std::unique_ptr<ceres::CostFunction> autodiff(
        ReprojectionCostFunctor::Create(observed, sigma));
    const ReprojectionCostFunction analytic(observed, sigma);
    std::vector<double*> blocks = {s.intrinsics, s.center, s.rotation, s.point};
    const std::vector<int> sizes = {kNumCameraParams, 3, 4, 3};
    double ra[2], rb[2];
    std::vector<std::vector<double>> ja(4), jb(4);
    std::vector<double*> pa, pb;
    for (int b = 0; b < 4; ++b) {
      ja[b].assign(2 * sizes[b], kNaN);
      jb[b].assign(2 * sizes[b], kNaN);
      pa.push_back(ja[b].data());
      pb.push_back(jb[b].data());
    }
    const bool ok_a = autodiff->Evaluate(blocks.data(), ra, pa.data());
    const bool ok_b = analytic.Evaluate(blocks.data(), rb, pb.data());
    ASSERT_EQ(ok_a, ok_b) << trial;
    if (!ok_a) continue;
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(rb[i], ra[i], 1e-9 * std::max(1.0, std::abs(ra[i]))) << trial;
    }
    for (int b = 0; b < 4; ++b) {
      double largest = 0.0;
      for (double v : ja[b]) largest = std::max(largest, std::abs(v));
      for (int i = 0; i < 2 * sizes[b]; ++i) {
        EXPECT_NEAR(jb[b][i], ja[b][i], 1e-9 * std::max(1e-12, largest))
            << "trial " << trial << " block " << b << " entry " << i;
      }
    }
    // Residuals only, and some blocks without Jacobian.
    double rc[2];
    std::vector<double*> partial = {nullptr, pb[1], nullptr, nullptr};
    ASSERT_TRUE(analytic.Evaluate(blocks.data(), rc, partial.data()));
    EXPECT_EQ(rc[0], rb[0]);
    ASSERT_TRUE(analytic.Evaluate(blocks.data(), rc, nullptr));
    EXPECT_EQ(rc[1], rb[1]);
  }
  Scene s;
  const Eigen::Vector2d observed = s.Observed() + Eigen::Vector2d(0.01, 0.02);
  ceres::NumericDiffCostFunction<ReprojectionCostFunctor,
                                 ceres::RIDDERS,
                                 2,
                                 kNumCameraParams,
                                 3,
                                 4,
                                 3>
      numeric(new ReprojectionCostFunctor(observed, 0.006));
  const ReprojectionCostFunction analytic(observed, 0.006);
  ExpectJacobiansAgree(
      analytic, numeric, {s.intrinsics, s.center, s.rotation, s.point}, 1e-5);
}

TEST(ReprojectionCostFunction, BehindCameraFailsAndWeightChanges) {
  Scene s;
  const Eigen::Vector2d observed =
      s.Observed() + Eigen::Vector2d(0.012, -0.006);
  ReprojectionCostFunction cost(observed, 0.006);
  std::vector<double*> blocks = {s.intrinsics, s.center, s.rotation, s.point};
  double r[2];
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r, nullptr));
  EXPECT_NEAR(r[0], -2.0, 1e-6);
  EXPECT_NEAR(r[1], 1.0, 1e-6);
  cost.set_inverse_sigma(1.0 / 0.003);
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r, nullptr));
  EXPECT_NEAR(r[0], -4.0, 1e-6);
  cost.set_inverse_sigma(0.0);
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r, nullptr));
  EXPECT_EQ(r[0], 0.0);
  s.point[2] = 1200.0;  // above the camera that looks down
  EXPECT_FALSE(cost.Evaluate(blocks.data(), r, nullptr));
}

// The rolling-shutter observation: without motion it is the frame camera's;
// with motion it is the frame camera's projection from the pose of the row,
// built here with Eigen's angle-axis rotation: a pure rate about the camera's
// x' axis over tau turns the ray by rate * tau, and a velocity moves the
// centre by v * tau.
TEST(RollingShutterReprojectionCostFunctor, FrameCameraAtTheRowsPose) {
  Scene s;
  const Eigen::Vector2d observed = s.Observed() + Eigen::Vector2d(0.01, -0.02);
  double rate[3] = {0.0, 0.0, 0.0};
  std::unique_ptr<ceres::CostFunction> frame(
      ReprojectionCostFunctor::Create(observed, 0.006));
  const double tau =
      RollingShutterReprojectionCostFunctor::RowTime(observed, 100.0, 0.05);
  EXPECT_NEAR(tau, -observed.y() / 100.0 * 0.05, 1e-15);
  std::unique_ptr<ceres::CostFunction> still(
      RollingShutterReprojectionCostFunctor::Create(
          observed, 0.006, tau, Eigen::Vector3d::Zero()));
  const auto rf =
      Evaluate(*frame, {s.intrinsics, s.center, s.rotation, s.point});
  const auto rs =
      Evaluate(*still, {s.intrinsics, s.center, s.rotation, s.point, rate});
  EXPECT_NEAR(rs[0], rf[0], 1e-12);
  EXPECT_NEAR(rs[1], rf[1], 1e-12);

  // Moving: the pose at the row, then the frame functor.
  const Eigen::Vector3d velocity(60.0, -10.0, 1.0);
  rate[0] = 0.3;
  rate[1] = -0.1;
  rate[2] = 0.05;
  const Eigen::Vector3d angle = Eigen::Map<Eigen::Vector3d>(rate) * tau;
  const Eigen::Matrix3d at_row =
      s.mapping_from_camera *
      Eigen::AngleAxisd(angle.norm(), angle.normalized()).toRotationMatrix();
  double q[4];
  EigenQuaternionFromRotation(at_row, q);
  Eigen::Vector3d center =
      Eigen::Map<Eigen::Vector3d>(s.center) + velocity * tau;
  std::unique_ptr<ceres::CostFunction> moving(
      RollingShutterReprojectionCostFunctor::Create(
          observed, 0.006, tau, velocity));
  const auto rm =
      Evaluate(*moving, {s.intrinsics, s.center, s.rotation, s.point, rate});
  const auto rr = Evaluate(*frame, {s.intrinsics, center.data(), q, s.point});
  EXPECT_NEAR(rm[0], rr[0], 1e-9);
  EXPECT_NEAR(rm[1], rr[1], 1e-9);
  EXPECT_GT(std::abs(rm[0] - rf[0]) + std::abs(rm[1] - rf[1]), 1.0);
  // Its Jacobian, rate block included, agrees with numeric differences.
  auto* numeric =
      new RollingShutterReprojectionCostFunctor(observed, 0.006, tau, velocity);
  ceres::NumericDiffCostFunction<RollingShutterReprojectionCostFunctor,
                                 ceres::CENTRAL,
                                 2,
                                 kNumCameraParams,
                                 3,
                                 4,
                                 3,
                                 3>
      numeric_cost(numeric);
  ExpectJacobiansAgree(*moving,
                       numeric_cost,
                       {s.intrinsics, s.center, s.rotation, s.point, rate},
                       1e-5);
}

TEST(GcpCostFunctor, ZeroAtTruthAndJacobian) {
  double point[3] = {1.0, 2.0, 3.0};
  std::unique_ptr<ceres::CostFunction> cost(GcpCostFunctor::Create(
      Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Vector3d(0.01, 0.01, 0.02)));
  const auto r = Evaluate(*cost, {point});
  for (double v : r) EXPECT_EQ(v, 0.0);
  point[2] = 3.04;
  EXPECT_NEAR(Evaluate(*cost, {point})[2], 2.0, 1e-9);
  ceres::NumericDiffCostFunction<GcpCostFunctor, ceres::RIDDERS, 3, 3> numeric(
      new GcpCostFunctor(Eigen::Vector3d(1.0, 2.0, 3.0),
                         Eigen::Vector3d(0.01, 0.01, 0.02)));
  ExpectJacobiansAgree(*cost, numeric, {point}, 1e-6);
}

// The sensor chain of one exposure with every systematic term non-zero.
struct GnssImuScene {
  Eigen::Matrix3d nominal = DefaultBodyFromCameraMounting();
  Eigen::Vector3d boresight = Eigen::Vector3d(0.0016, 0.0008, GonToRad(161.8));
  Eigen::Matrix3d body_from_camera = BodyFromCamera(nominal, boresight);
  Eigen::Matrix3d mapping_from_nav =
      RotationZ(3e-4) * RotationX(-1e-4) *
      (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  Eigen::Vector3d rpy = Eigen::Vector3d(0.01, -0.02, 3.1414);  // yaw near pi
  double center[3] = {500.0, -200.0, 780.0};
  double rotation[4];
  double mounting[4];
  double lever_arm[3] = {0.01, -0.02, 0.03};
  double gnss_shift[3] = {0.1, -0.05, 0.3};
  double strip_shift[3] = {0.02, 0.01, -0.03};
  double strip_drift[3] = {1e-4, -2e-4, 3e-4};
  double time_offset[1] = {0.002};
  double attitude_shift[3] = {1e-4, -2e-4, 3e-4};
  double attitude_drift[3] = {1e-6, 2e-6, -3e-6};
  Eigen::Vector3d lever_offset = Eigen::Vector3d(0.2, 0.1, -1.6);
  Eigen::Vector3d velocity = Eigen::Vector3d(-70.0, 2.0, 0.5);
  double dt_strip = 12.5;
  Eigen::Matrix3d mapping_from_camera;

  GnssImuScene() {
    mapping_from_camera =
        MappingFromCamera(mapping_from_nav, rpy, body_from_camera);
    EigenQuaternionFromRotation(mapping_from_camera, rotation);
    EigenQuaternionFromRotation(body_from_camera, mounting);
  }
  // The observation that core/sensor_orientation.h's model predicts.
  Eigen::Vector3d ObservedPosition() const {
    const Eigen::Vector3d lever =
        body_from_camera.transpose() *
        (lever_offset + Eigen::Map<const Eigen::Vector3d>(lever_arm));
    Eigen::Vector3d x =
        Eigen::Map<const Eigen::Vector3d>(center) + mapping_from_camera * lever;
    for (int i = 0; i < 3; ++i) {
      // The exposure at GNSS time t + dt: the GNSS position lags by v dt.
      x[i] += gnss_shift[i] + strip_shift[i] + dt_strip * strip_drift[i] -
              velocity[i] * time_offset[0];
    }
    return x;
  }
  Eigen::Vector3d ObservedAttitude() const {
    Eigen::Vector3d obs = rpy;
    for (int i = 0; i < 3; ++i) {
      obs[i] =
          WrapAngle(obs[i] + attitude_shift[i] + dt_strip * attitude_drift[i]);
    }
    return obs;
  }
  std::vector<double*> GnssBlocks() {
    return {center,
            rotation,
            mounting,
            lever_arm,
            gnss_shift,
            strip_shift,
            strip_drift,
            time_offset};
  }
  std::vector<double*> ImuBlocks() {
    return {rotation, mounting, attitude_shift, attitude_drift};
  }
};

TEST(GnssPositionCostFunctor, ZeroAtTruth) {
  GnssImuScene s;
  std::unique_ptr<ceres::CostFunction> cost(
      GnssPositionCostFunctor::Create(s.ObservedPosition(),
                                      Eigen::Vector3d::Constant(0.1),
                                      s.lever_offset,
                                      LeverArmFrame::BODY,
                                      s.dt_strip,
                                      s.velocity));
  for (double v : Evaluate(*cost, s.GnssBlocks())) EXPECT_NEAR(v, 0.0, 1e-8);
}

TEST(GnssPositionCostFunctor, MatchesDirectGeoreferencing) {
  // The functor is the exact inverse of core's DirectGeoreference.
  GnssImuScene s;
  Project project;
  project.nominal_body_from_camera = s.nominal;
  project.lever_arm.offset_m = s.lever_offset;
  project.lever_arm.frame = LeverArmFrame::BODY;
  SystemCalibration calibration;
  calibration.boresight_rpy_rad = s.boresight;
  calibration.gnss_shift_m = Eigen::Vector3d(0.1, -0.05, 0.3);
  calibration.time_offset_s = 0.002;
  calibration.lever_arm_correction_m = Eigen::Vector3d(0.01, -0.02, 0.03);
  StripSystematics strip;
  strip.t0_s = 100.0;
  strip.gnss_shift_m = Eigen::Vector3d(0.02, 0.01, -0.03);
  strip.gnss_drift_m_per_s = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  strip.attitude_shift_rad = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  strip.attitude_drift_rad_per_s = Eigen::Vector3d(1e-6, 2e-6, -3e-6);
  calibration.strips[4] = strip;
  Image image;
  image.strip_id = 4;
  image.time_s = 100.0 + s.dt_strip;
  image.gnss_imu.has_position = image.gnss_imu.has_attitude = true;
  image.gnss_imu.mapping_from_nav = s.mapping_from_nav;
  image.gnss_imu.position_in_mapping = s.ObservedPosition();
  image.gnss_imu.roll_pitch_yaw_rad = s.ObservedAttitude();
  const ExteriorOrientation eo =
      DirectGeoreference(project, calibration, image, s.velocity);
  EXPECT_NEAR(
      (eo.center_in_mapping - Eigen::Map<Eigen::Vector3d>(s.center)).norm(),
      0.0,
      1e-8);
  EXPECT_NEAR(
      RotationAngleBetween(eo.mapping_from_camera, s.mapping_from_camera),
      0.0,
      1e-9);
}

TEST(GnssPositionCostFunctor, CameraFrameLeverArm) {
  GnssImuScene s;
  const Eigen::Vector3d lever_in_camera(0.3, -0.1, 0.5);
  Eigen::Vector3d observed =
      Eigen::Map<Eigen::Vector3d>(s.center) +
      s.mapping_from_camera *
          (lever_in_camera + Eigen::Map<Eigen::Vector3d>(s.lever_arm));
  for (int i = 0; i < 3; ++i) {
    observed[i] += s.gnss_shift[i] + s.strip_shift[i] +
                   s.dt_strip * s.strip_drift[i] -
                   s.velocity[i] * s.time_offset[0];
  }
  std::unique_ptr<ceres::CostFunction> cost(
      GnssPositionCostFunctor::Create(observed,
                                      Eigen::Vector3d::Constant(0.1),
                                      lever_in_camera,
                                      LeverArmFrame::CAMERA,
                                      s.dt_strip,
                                      s.velocity));
  for (double v : Evaluate(*cost, s.GnssBlocks())) EXPECT_NEAR(v, 0.0, 1e-8);
}

TEST(GnssPositionCostFunctor, JacobianMatchesNumeric) {
  GnssImuScene s;
  const Eigen::Vector3d observed =
      s.ObservedPosition() + Eigen::Vector3d(0.1, -0.2, 0.3);
  std::unique_ptr<ceres::CostFunction> autodiff(
      GnssPositionCostFunctor::Create(observed,
                                      Eigen::Vector3d(0.1, 0.1, 0.15),
                                      s.lever_offset,
                                      LeverArmFrame::BODY,
                                      s.dt_strip,
                                      s.velocity));
  ceres::NumericDiffCostFunction<GnssPositionCostFunctor,
                                 ceres::RIDDERS,
                                 3,
                                 3,
                                 4,
                                 4,
                                 3,
                                 3,
                                 3,
                                 3,
                                 1>
      numeric(new GnssPositionCostFunctor(observed,
                                          Eigen::Vector3d(0.1, 0.1, 0.15),
                                          s.lever_offset,
                                          LeverArmFrame::BODY,
                                          s.dt_strip,
                                          s.velocity));
  ExpectJacobiansAgree(*autodiff, numeric, s.GnssBlocks(), 1e-5);
}

TEST(ImuAttitudeCostFunctor, ZeroAtTruthWithYawNearPi) {
  GnssImuScene s;
  std::unique_ptr<ceres::CostFunction> cost(
      ImuAttitudeCostFunctor::Create(s.ObservedAttitude(),
                                     Eigen::Vector3d(1e-4, 1e-4, 1.4e-4),
                                     s.mapping_from_nav,
                                     s.dt_strip));
  // The observed yaw wraps past pi; the residual must not see 2 pi.
  EXPECT_LT(s.ObservedAttitude().z(), 0.0);
  for (double v : Evaluate(*cost, s.ImuBlocks())) EXPECT_NEAR(v, 0.0, 1e-6);
}

TEST(ImuAttitudeCostFunctor, WrappedResidual) {
  GnssImuScene s;
  Eigen::Vector3d observed = s.ObservedAttitude();
  observed.z() = WrapAngle(observed.z() - 2e-4);  // predicted - obs = +2e-4
  std::unique_ptr<ceres::CostFunction> cost(
      ImuAttitudeCostFunctor::Create(observed,
                                     Eigen::Vector3d(1e-4, 1e-4, 1e-4),
                                     s.mapping_from_nav,
                                     s.dt_strip));
  const auto r = Evaluate(*cost, s.ImuBlocks());
  EXPECT_NEAR(r[2], 2.0, 1e-6);
}

TEST(ImuAttitudeCostFunctor, JacobianMatchesNumeric) {
  GnssImuScene s;
  const Eigen::Vector3d observed =
      s.ObservedAttitude() + Eigen::Vector3d(1e-4, -1e-4, 2e-4);
  const Eigen::Vector3d sigma(MgonToRad(5.5), MgonToRad(5.5), MgonToRad(8.9));
  std::unique_ptr<ceres::CostFunction> autodiff(ImuAttitudeCostFunctor::Create(
      observed, sigma, s.mapping_from_nav, s.dt_strip));
  ceres::NumericDiffCostFunction<ImuAttitudeCostFunctor,
                                 ceres::RIDDERS,
                                 3,
                                 4,
                                 4,
                                 3,
                                 3>
      numeric(new ImuAttitudeCostFunctor(
          observed, sigma, s.mapping_from_nav, s.dt_strip));
  ExpectJacobiansAgree(*autodiff, numeric, s.ImuBlocks(), 1e-4);
}

TEST(ParameterPriorCostFunctor, ZeroAtPriorAndWeighted) {
  double x[3] = {1.0, 2.0, 3.0};
  std::unique_ptr<ceres::CostFunction> cost(
      ParameterPriorCostFunctor<3>::Create(Eigen::Vector3d(1.0, 2.0, 3.0),
                                           Eigen::Vector3d(10.0, 0.0, 100.0)));
  for (double v : Evaluate(*cost, {x})) EXPECT_EQ(v, 0.0);
  x[0] = 1.1;
  x[1] = 5.0;  // zero weight: unconstrained
  const auto r = Evaluate(*cost, {x});
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_EQ(r[1], 0.0);
}

TEST(BoresightPriorCostFunctor, ZeroAtPriorAndJacobian) {
  GnssImuScene s;
  const Eigen::Vector3d sigma = Eigen::Vector3d::Constant(1e-3);
  std::unique_ptr<ceres::CostFunction> cost(
      BoresightPriorCostFunctor::Create(s.nominal, s.boresight, sigma));
  for (double v : Evaluate(*cost, {s.mounting})) EXPECT_NEAR(v, 0.0, 1e-8);
  ceres::
      NumericDiffCostFunction<BoresightPriorCostFunctor, ceres::RIDDERS, 3, 4>
          numeric(new BoresightPriorCostFunctor(s.nominal, s.boresight, sigma));
  ExpectJacobiansAgree(*cost, numeric, {s.mounting}, 1e-4);
}

// The joint prior's squared residual is the Mahalanobis distance
// f^T Sigma^-1 f (hand-derived for a 2 x 2 covariance, and one boresight
// angle of a mounting quaternion).
TEST(CorrelatedPriorFunctor, MahalanobisDistance) {
  // Sigma = [[4, 2], [2, 3]]: det 8, Sigma^-1 = [[3, -2], [-2, 4]] / 8.
  Eigen::Matrix2d sigma;
  sigma << 4, 2, 2, 3;
  CorrelatedPriorFunctor functor;
  functor.components = {{0, 1, false}, {1, 0, false}};
  functor.prior = Eigen::Vector2d(10.0, -1.0);
  functor.whitening = Eigen::Matrix2d(sigma.llt().matrixL()).inverse();
  const double a[3] = {0.0, 11.0, 0.0};  // component 1: f = 1
  const double b[1] = {1.0};             // f = 2
  const double* blocks[2] = {a, b};
  double r[2];
  ASSERT_TRUE(functor(blocks, r));
  // f = (1, 2): f^T Sigma^-1 f = (3 - 8 + 16) / 8 = 11 / 8.
  EXPECT_NEAR(r[0] * r[0] + r[1] * r[1], 11.0 / 8.0, 1e-12);

  // A boresight angle: the mounting R_c^b = R(0, 0.01, 0) R_c^b0.
  const Eigen::Matrix3d nominal = DefaultBodyFromCameraMounting();
  double mounting[4];
  EigenQuaternionFromRotation(
      RotationFromRollPitchYaw(0.0, 0.01, 0.0) * nominal, mounting);
  CorrelatedPriorFunctor angle;
  angle.components = {{0, 1, true}};
  angle.prior = Eigen::VectorXd::Constant(1, 0.004);
  angle.whitening = Eigen::MatrixXd::Constant(1, 1, 1.0 / 0.002);
  angle.nominal = nominal;
  const double* mounting_blocks[1] = {mounting};
  double ra[1];
  ASSERT_TRUE(angle(mounting_blocks, ra));
  EXPECT_NEAR(ra[0], (0.01 - 0.004) / 0.002, 1e-9);
}

TEST(WrapAngleT, JetKeepsDerivative) {
  ceres::Jet<double, 1> x(3.0 * kPi / 2.0, 0);
  const ceres::Jet<double, 1> w = WrapAngleT(x);
  EXPECT_NEAR(w.a, -kPi / 2.0, 1e-12);
  EXPECT_EQ(w.v[0], 1.0);
}

}  // namespace
}  // namespace aat

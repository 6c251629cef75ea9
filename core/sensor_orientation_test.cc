// SPDX-License-Identifier: BSD-3-Clause
#include "core/sensor_orientation.h"

#include "core/rotation.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

constexpr double kTol = 1e-14;

// R_n^m at the origin of the mapping frame and R_c^b0 are the same axis
// swap A = [0 1 0; 1 0 0; 0 0 -1], so R_c^m = A R_b^n A. Written out by
// hand: A Rx(r) A = Ry(r), A Ry(p) A = Rx(p), A Rz(y) A = Rz(-y).
const Eigen::Matrix3d kNedToEnu = EnuFromNedAxes();

TEST(SensorOrientation, LevelFlightNorthIsIdentity) {
  const Eigen::Matrix3d r = MappingFromCamera(
      kNedToEnu, Eigen::Vector3d::Zero(), DefaultBodyFromCameraMounting());
  EXPECT_TRUE(r.isApprox(Eigen::Matrix3d::Identity(), kTol));
}

TEST(SensorOrientation, RollIsPhiPitchIsOmegaYawIsMinusKappa) {
  const Eigen::Matrix3d mount = DefaultBodyFromCameraMounting();
  const double a = 0.0321;
  const Eigen::Vector3d opk_roll =
      OpkFromRotation(MappingFromCamera(kNedToEnu, {a, 0, 0}, mount));
  EXPECT_TRUE(opk_roll.isApprox(Eigen::Vector3d(0, a, 0), kTol));
  const Eigen::Vector3d opk_pitch =
      OpkFromRotation(MappingFromCamera(kNedToEnu, {0, a, 0}, mount));
  EXPECT_TRUE(opk_pitch.isApprox(Eigen::Vector3d(a, 0, 0), kTol));
  // A pure yaw of 100 gon (heading east): kappa = -100 gon; image y' points
  // east in the mapping frame.
  const Eigen::Matrix3d r =
      MappingFromCamera(kNedToEnu, {0, 0, GonToRad(100)}, mount);
  const Eigen::Vector3d opk = OpkFromRotation(r);
  EXPECT_NEAR(opk.x(), 0, kTol);
  EXPECT_NEAR(opk.y(), 0, kTol);
  EXPECT_NEAR(RadToGon(opk.z()), -100.0, 1e-12);
  EXPECT_TRUE(
      (r * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitX(), kTol));
}

TEST(SensorOrientation, AttitudeRoundTripThroughTheChain) {
  const Eigen::Matrix3d mount = BodyFromCamera(
      DefaultBodyFromCameraMounting(), {0.001, -0.002, GonToRad(161.8383)});
  const Eigen::Matrix3d nav = RotationZ(0.01) * kNedToEnu;  // convergence
  const Eigen::Vector3d rpy(0.02, -0.01, 1.3);
  const Eigen::Matrix3d r = MappingFromCamera(nav, rpy, mount);
  EXPECT_TRUE(RollPitchYawFromCamera(nav, r, mount).isApprox(rpy, 1e-13));
}

TEST(SensorOrientation, DirectGeoreferenceWithLeverArmAndShift) {
  // Antenna 1.5 m above the projection centre: body lever arm (0, 0, -1.5)
  // (body z points down), i.e. d_c = (0, 0, 1.5) in the camera frame. With
  // roll r, R_c^m = Ry(r), so X0 = X_GNSS - shift - (1.5 sin r, 0, 1.5 cos r).
  Project project;
  project.nominal_body_from_camera = DefaultBodyFromCameraMounting();
  project.lever_arm.offset_m = Eigen::Vector3d(0, 0, -1.5);
  project.lever_arm.frame = LeverArmFrame::BODY;
  Image image;
  image.image_id = 1;
  image.name = "a.tif";
  image.gnss_imu.has_position = image.gnss_imu.has_attitude = true;
  image.gnss_imu.position_in_mapping = Eigen::Vector3d(1000, 2000, 800);
  image.gnss_imu.mapping_from_nav = kNedToEnu;
  const double r = 0.1;
  image.gnss_imu.roll_pitch_yaw_rad = Eigen::Vector3d(r, 0, 0);
  SystemCalibration calibration;
  calibration.gnss_shift_m = Eigen::Vector3d(0.1, -0.2, 0.3);
  const ExteriorOrientation eo =
      DirectGeoreference(project, calibration, image);
  EXPECT_TRUE(eo.mapping_from_camera.isApprox(RotationY(r), kTol));
  const Eigen::Vector3d expected(1000 - 0.1 - 1.5 * std::sin(r),
                                 2000 + 0.2,
                                 800 - 0.3 - 1.5 * std::cos(r));
  EXPECT_TRUE(eo.center_in_mapping.isApprox(expected, 1e-14));
}

TEST(SensorOrientation, StripShiftDriftAndTimeOffset) {
  SystemCalibration calibration;
  StripSystematics strip;
  strip.t0_s = 100.0;
  strip.gnss_shift_m = Eigen::Vector3d(1, 0, 0);
  strip.gnss_drift_m_per_s = Eigen::Vector3d(0, 0.01, 0);
  strip.attitude_shift_rad = Eigen::Vector3d(0.001, 0, 0);
  strip.attitude_drift_rad_per_s = Eigen::Vector3d(0, 0, 1e-5);
  calibration.strips[3] = strip;
  calibration.time_offset_s = 0.002;
  Image image;
  image.strip_id = 3;
  image.time_s = 110.0;
  const Eigen::Vector3d v(60, 0, 0);
  // DESIGN.md section 3: the exposure recorded at t took place at GNSS time
  // t + dt, 0.12 m further east along the track (v dt), so the GNSS position
  // of t lies 0.12 m behind: shift + (t - t0) drift - v dt
  // = (1, 0.1, 0) - (0.12, 0, 0).
  EXPECT_TRUE(GnssOffset(calibration, image, v)
                  .isApprox(Eigen::Vector3d(0.88, 0.1, 0), kTol));
  EXPECT_TRUE(AttitudeOffset(calibration, image)
                  .isApprox(Eigen::Vector3d(0.001, 0, 1e-4), kTol));
  image.strip_id = 4;  // no systematics for this strip
  EXPECT_TRUE(AttitudeOffset(calibration, image).isZero());
}

TEST(SensorOrientation, AssignStripsFromHeadingAndGaps) {
  // Two east-bound images, a turn to west-bound (new strip), then a 5-minute
  // gap on the same heading (new strip): strips 1, 1, 2, 2, 3.
  std::vector<Image> images(5);
  const double yaws[] = {1.57, 1.58, -1.57, -1.56, -1.56};
  const double times[] = {0, 5, 100, 105, 405};
  for (int i = 0; i < 5; ++i) {
    images[i].image_id = i + 1;
    images[i].time_s = times[i];
    images[i].gnss_imu.roll_pitch_yaw_rad.z() = yaws[i];
  }
  StripOptions options;
  options.max_time_gap_s = 120;
  AssignStrips(options, &images);
  const StripId expected[] = {1, 1, 2, 2, 3};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(images[i].strip_id, expected[i]) << i;
}

TEST(SensorOrientation, VelocityFromStripNeighbours) {
  Project project;
  for (int i = 0; i < 3; ++i) {
    Image image;
    image.image_id = i + 1;
    image.strip_id = 1;
    image.time_s = 10.0 * i;
    image.gnss_imu.has_position = true;
    image.gnss_imu.position_in_mapping = Eigen::Vector3d(600.0 * i, 0, 800);
    project.images.push_back(image);
  }
  const auto v = EstimateVelocities(project);
  for (ImageId id = 1; id <= 3; ++id) {
    EXPECT_TRUE(v.at(id).isApprox(Eigen::Vector3d(60, 0, 0))) << id;
  }
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "core/rotation.h"

#include "core/units.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace aat {
namespace {

constexpr double kTol = 1e-14;

TEST(Rotation, ElementaryRotationsAreActive) {
  // A quarter turn about z takes x to y, about x takes y to z, about y takes
  // z to x (right-hand rule, derived by hand).
  const double q = kPi / 2;
  EXPECT_TRUE((RotationZ(q) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), kTol));
  EXPECT_TRUE((RotationX(q) * Eigen::Vector3d::UnitY())
                  .isApprox(Eigen::Vector3d::UnitZ(), kTol));
  EXPECT_TRUE((RotationY(q) * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d::UnitX(), kTol));
  // Eigen's AngleAxis is a second implementation of the same active rotation.
  for (double a : {0.3, -1.2, 2.9}) {
    EXPECT_TRUE(RotationX(a).isApprox(
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(),
        kTol));
    EXPECT_TRUE(RotationY(a).isApprox(
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(),
        kTol));
    EXPECT_TRUE(RotationZ(a).isApprox(
        Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
        kTol));
  }
}

TEST(Rotation, OpkHandDerivedMatrix) {
  // R(omega, phi, kappa) = Rx Ry Rz written out element by element
  // (Kraus, Photogrammetry vol. 1, eq. for the omega-phi-kappa system).
  const double o = 0.1, p = -0.2, k = 0.7;
  const double so = std::sin(o), co = std::cos(o), sp = std::sin(p),
               cp = std::cos(p), sk = std::sin(k), ck = std::cos(k);
  Eigen::Matrix3d expected;
  expected << cp * ck, -cp * sk, sp,                             //
      co * sk + so * sp * ck, co * ck - so * sp * sk, -so * cp,  //
      so * sk - co * sp * ck, so * ck + co * sp * sk, co * cp;
  EXPECT_TRUE(RotationFromOpk(o, p, k).isApprox(expected, kTol));
  const Eigen::Vector3d opk = OpkFromRotation(expected);
  EXPECT_NEAR(opk.x(), o, kTol);
  EXPECT_NEAR(opk.y(), p, kTol);
  EXPECT_NEAR(opk.z(), k, kTol);
}

TEST(Rotation, RollPitchYawHandDerivedMatrix) {
  // R_b^n = Rz(yaw) Ry(pitch) Rx(roll), the ARINC 705 / aerospace sequence.
  const double r = 0.05, p = -0.03, y = 2.5;
  const double sr = std::sin(r), cr = std::cos(r), sp = std::sin(p),
               cp = std::cos(p), sy = std::sin(y), cy = std::cos(y);
  Eigen::Matrix3d expected;
  expected << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,          //
      -sp, cp * sr, cp * cr;
  EXPECT_TRUE(RotationFromRollPitchYaw(r, p, y).isApprox(expected, kTol));
  const Eigen::Vector3d rpy = RollPitchYawFromRotation<double>(expected);
  EXPECT_NEAR(rpy.x(), r, kTol);
  EXPECT_NEAR(rpy.y(), p, kTol);
  EXPECT_NEAR(rpy.z(), y, kTol);
}

TEST(Rotation, PureYawOf100GonPointsTheNoseEast) {
  // Navigation frame NED: a yaw of 100 gon (90 deg) turns body x (forward)
  // from north to east, body y (right wing) from east to south.
  const Eigen::Matrix3d r = RotationFromRollPitchYaw(0.0, 0.0, GonToRad(100.0));
  EXPECT_TRUE(
      (r * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d(0, 1, 0), kTol));
  EXPECT_TRUE(
      (r * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d(-1, 0, 0), kTol));
}

TEST(Rotation, DefaultMountingAxes) {
  // DESIGN.md: image y' along body x, x' along body y, z' along body -z.
  const Eigen::Matrix3d m = DefaultBodyFromCameraMounting();
  EXPECT_TRUE(
      (m * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(
      (m * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(
      (m * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(m.determinant(), 1.0, kTol);
}

TEST(Rotation, BoresightOfAnySize) {
  // The seed's table 5 boresight (0.1032, 0.0561, 161.8383 gon): the yaw
  // misalignment is a rotation of the body axes about body z, i.e. the
  // camera's x' axis (nominally body y) turns by 161.8383 gon about body z.
  const Eigen::Vector3d boresight(
      GonToRad(0.1032), GonToRad(0.0561), GonToRad(161.8383));
  const Eigen::Matrix3d nominal = DefaultBodyFromCameraMounting();
  const Eigen::Matrix3d mounting = BodyFromCamera(nominal, boresight);
  const Eigen::Vector3d back = BoresightFromMounting(nominal, mounting);
  EXPECT_NEAR(back.x(), boresight.x(), 1e-13);
  EXPECT_NEAR(back.y(), boresight.y(), 1e-13);
  EXPECT_NEAR(back.z(), boresight.z(), 1e-13);
  // Pure yaw misalignment: x' in body = Rz(dyaw) * (0,1,0).
  const double dyaw = GonToRad(161.8383);
  const Eigen::Matrix3d yaw_only =
      BodyFromCamera(nominal, Eigen::Vector3d(0, 0, dyaw));
  EXPECT_TRUE(
      (yaw_only * Eigen::Vector3d::UnitX())
          .isApprox(Eigen::Vector3d(-std::sin(dyaw), std::cos(dyaw), 0), kTol));
  EXPECT_NEAR(RotationAngleBetween(nominal, yaw_only), dyaw, 1e-12);
}

}  // namespace
}  // namespace aat

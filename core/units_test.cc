// SPDX-License-Identifier: BSD-3-Clause
#include "core/units.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

TEST(Units, Nominal) {
  // 100 gon is a right angle, 90 degrees, pi/2 radians (definition).
  EXPECT_DOUBLE_EQ(ToRadians(100.0, AngleUnit::GON), kPi / 2);
  EXPECT_DOUBLE_EQ(ToRadians(90.0, AngleUnit::DEG), kPi / 2);
  EXPECT_DOUBLE_EQ(ToRadians(0.5, AngleUnit::RAD), 0.5);
  EXPECT_NEAR(FromRadians(kPi, AngleUnit::GON), 200.0, 1e-12);
  // 1 mgon = pi/200000 rad = 15.707963... urad.
  EXPECT_NEAR(RadToUrad(MgonToRad(1.0)), 15.707963267948966, 1e-9);
}

TEST(Units, ParseAngleUnit) {
  EXPECT_EQ(ParseAngleUnit("deg"), AngleUnit::DEG);
  EXPECT_EQ(ParseAngleUnit("gon"), AngleUnit::GON);
  EXPECT_EQ(ParseAngleUnit("rad"), AngleUnit::RAD);
  EXPECT_FALSE(ParseAngleUnit("grad").has_value());
  EXPECT_FALSE(ParseAngleUnit("DEG").has_value());
  EXPECT_FALSE(ParseAngleUnit("").has_value());
  EXPECT_EQ(AngleUnitName(AngleUnit::GON), "gon");
}

TEST(Units, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(WrapAngle(kPi), kPi);   // pi stays, (-pi, pi]
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);  // -pi maps to pi
  EXPECT_NEAR(WrapAngle(0.1 + 4 * kPi), 0.1, 1e-12);
}

}  // namespace
}  // namespace aat

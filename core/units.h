// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Angle units of project files. Inside the library every angle is in radians;
// the project names the unit of its input and output (DESIGN.md section 2).

#include <optional>
#include <string>

namespace aat {

constexpr double kPi = 3.14159265358979323846;

enum class AngleUnit { DEG, GON, RAD };

// Parses "deg", "gon" or "rad" (exactly, lower case); std::nullopt otherwise.
std::optional<AngleUnit> ParseAngleUnit(const std::string& name);
std::string AngleUnitName(AngleUnit unit);

// Radians per one unit: pi/180 for degrees, pi/200 for gon, 1 for radians.
double RadiansPerUnit(AngleUnit unit);
inline double ToRadians(double value, AngleUnit unit) {
  return value * RadiansPerUnit(unit);
}
inline double FromRadians(double value_rad, AngleUnit unit) {
  return value_rad / RadiansPerUnit(unit);
}

inline double DegToRad(double deg) { return deg * kPi / 180.0; }
inline double RadToDeg(double rad) { return rad * 180.0 / kPi; }
inline double GonToRad(double gon) { return gon * kPi / 200.0; }
inline double RadToGon(double rad) { return rad * 200.0 / kPi; }
// Milligon and microradian, the units the reports use for attitude precision.
inline double RadToMgon(double rad) { return RadToGon(rad) * 1e3; }
inline double MgonToRad(double mgon) { return GonToRad(mgon * 1e-3); }
inline double RadToUrad(double rad) { return rad * 1e6; }

// Wraps an angle to (-pi, pi]; used for roll/pitch/yaw residuals.
double WrapAngle(double angle_rad);

}  // namespace aat

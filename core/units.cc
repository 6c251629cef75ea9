// SPDX-License-Identifier: BSD-3-Clause
#include "core/units.h"

#include <cmath>

namespace aat {

std::optional<AngleUnit> ParseAngleUnit(const std::string& name) {
  if (name == "deg") return AngleUnit::DEG;
  if (name == "gon") return AngleUnit::GON;
  if (name == "rad") return AngleUnit::RAD;
  return std::nullopt;
}

std::string AngleUnitName(AngleUnit unit) {
  switch (unit) {
    case AngleUnit::DEG:
      return "deg";
    case AngleUnit::GON:
      return "gon";
    case AngleUnit::RAD:
      return "rad";
  }
  return "rad";
}

double RadiansPerUnit(AngleUnit unit) {
  switch (unit) {
    case AngleUnit::DEG:
      return kPi / 180.0;
    case AngleUnit::GON:
      return kPi / 200.0;
    case AngleUnit::RAD:
      return 1.0;
  }
  return 1.0;
}

double WrapAngle(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

}  // namespace aat

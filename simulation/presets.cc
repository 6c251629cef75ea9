// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/presets.h"

namespace aat {
namespace {

// 60 % side overlap: strip spacing A = 0.4 * format * scale.
constexpr double kSideOverlap = 0.6;

double StripSpacingM(const Camera& camera, double scale_number) {
  return (1.0 - kSideOverlap) * camera.WidthMm() * 1e-3 * scale_number;
}

StripSpec EastWest(double y, double x_min, double x_max, bool both) {
  StripSpec strip;
  strip.start_xy_m = Eigen::Vector2d(x_min, y);
  strip.end_xy_m = Eigen::Vector2d(x_max, y);
  strip.both_directions = both;
  return strip;
}

StripSpec SouthNorth(double x, double y_min, double y_max, bool both) {
  StripSpec strip;
  strip.start_xy_m = Eigen::Vector2d(x, y_min);
  strip.end_xy_m = Eigen::Vector2d(x, y_max);
  strip.both_directions = both;
  return strip;
}

}  // namespace

SimulationPreset FredrikstadPreset() {
  SimulationPreset preset;
  preset.name = "fredrikstad";
  preset.description =
      "Replica of the seed paper's Fredrikstad test (section 4, table 3): "
      "calibration flights 1:5000 and 1:10000 and the test block 1:5000 "
      "over a 5 x 6 km field with 51 signalised ground points; true system "
      "calibration of table 5.";
  SimulationOptions& options = preset.options;
  const Camera& camera = options.camera;
  const double x_min = options.ground_points.field_min_xy_m.x();
  const double x_max = options.ground_points.field_max_xy_m.x();
  const double y_min = options.ground_points.field_min_xy_m.y();
  const double y_max = options.ground_points.field_max_xy_m.y();

  FlightSpec cal5000;
  cal5000.name = "cal5000";
  cal5000.scale_number = 5000.0;
  cal5000.start_time_s = 30000.0;
  const double a5 = StripSpacingM(camera, 5000.0);  // 460 m
  cal5000.strips = {EastWest(-0.5 * a5, x_min, x_max, true),
                    EastWest(0.5 * a5, x_min, x_max, true),
                    SouthNorth(-0.5 * a5, y_min, y_max, true),
                    SouthNorth(0.5 * a5, y_min, y_max, true)};

  FlightSpec cal10000;
  cal10000.name = "cal10000";
  cal10000.scale_number = 10000.0;
  cal10000.start_time_s = 36000.0;
  const double a10 = StripSpacingM(camera, 10000.0);  // 920 m
  for (int k = 0; k < 4; ++k) {
    cal10000.strips.push_back(
        SouthNorth((k - 1.5) * a10, y_min, y_max, /*both=*/k == 1));
  }
  cal10000.strips.push_back(EastWest(0.0, x_min, x_max, true));

  FlightSpec test5000;
  test5000.name = "test5000";
  test5000.scale_number = 5000.0;
  test5000.start_time_s = 43200.0;
  for (int k = 0; k < 9; ++k) {
    test5000.strips.push_back(SouthNorth((k - 4) * a5, y_min, y_max, false));
  }
  test5000.strips.push_back(EastWest(y_min + 500.0, x_min, x_max, false));
  test5000.strips.push_back(EastWest(y_max - 500.0, x_min, x_max, false));

  options.flights = {cal5000, cal10000, test5000};

  SimulatedProjectSpec p_cal5000{
      "cal5000",
      "calibration flight 1:5000, all 51 ground points control",
      {0},
      CheckPointRule::NONE};
  SimulatedProjectSpec p_cal10000{
      "cal10000",
      "calibration flight 1:10000, all 51 ground points control",
      {1},
      CheckPointRule::NONE};
  SimulatedProjectSpec p_both{
      "cal_both",
      "both calibration flights (1:5000 and 1:10000), all 51 ground points "
      "control",
      {0, 1},
      CheckPointRule::NONE};
  SimulatedProjectSpec p_test{
      "test5000",
      "test block 1:5000 (9 + 2 strips), 49 check points, 2 control points "
      "(nearest the SW and NE field corners)",
      {2},
      CheckPointRule::ALL_BUT_DIAGONAL_CORNERS};
  preset.projects = {p_cal5000, p_cal10000, p_both, p_test};
  return preset;
}

std::optional<SimulationPreset> MakeSimulationPreset(const std::string& name) {
  if (name == "fredrikstad") return FredrikstadPreset();
  return std::nullopt;
}

std::vector<std::string> SimulationPresetNames() { return {"fredrikstad"}; }

}  // namespace aat

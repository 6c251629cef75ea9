// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/presets.h"

#include "simulation/terrain.h"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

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

// Parameters of a rendered preset (see presets.h).
struct RenderedPresetParams {
  std::string name;
  std::string description;
  int width_px = 1600;
  int height_px = 1200;
  double pixel_pitch_mm = 0.0115;
  int num_strips = 3;
  int images_per_strip = 6;
  int ground_columns = 4;
  int ground_rows = 3;
  double terrain_spacing_m = 4.0;
  double texel_size_m = 0.3048;
};

constexpr double kRenderedGsdM = 0.12;
constexpr double kRenderedCameraConstantMm = 35.0;
constexpr double kRenderedForwardOverlap = 0.7;
constexpr double kRenderedSideOverlap = 0.4;
constexpr double kRenderedReliefFraction = 0.03;
constexpr double kRenderedMeanHeightM = 115.0;

SimulationPreset MakeRenderedPreset(const RenderedPresetParams& params) {
  SimulationPreset preset;
  preset.name = params.name;
  preset.description = params.description;
  SimulationOptions& options = preset.options;
  options.crs = "EPSG:32610";
  options.origin_lat_lon_h = Eigen::Vector3d(44.058, -123.068, 0.0);
  options.angle_unit = AngleUnit::DEG;
  options.image_name_suffix = ".jpg";
  options.format_margin_mm = 20.0 * params.pixel_pitch_mm;  // 20 px

  Camera& camera = options.camera;
  camera.camera_id = 1;
  camera.name = "simulated digital frame camera " +
                std::to_string(params.width_px) + " x " +
                std::to_string(params.height_px);
  camera.camera_constant_mm = kRenderedCameraConstantMm;
  camera.principal_point_mm = Eigen::Vector2d::Zero();
  camera.pixel_pitch_mm = params.pixel_pitch_mm;
  camera.width_px = params.width_px;
  camera.height_px = params.height_px;

  // Scale and flying height for the ground sampling distance.
  const double scale_number = kRenderedGsdM / (params.pixel_pitch_mm * 1e-3);
  const double flying_height_m =
      kRenderedCameraConstantMm * 1e-3 * scale_number;
  const double footprint_across_m = camera.WidthMm() * 1e-3 * scale_number;
  const double footprint_along_m = camera.HeightMm() * 1e-3 * scale_number;
  const double base_m = (1.0 - kRenderedForwardOverlap) * footprint_along_m;
  const double spacing_m = (1.0 - kRenderedSideOverlap) * footprint_across_m;
  const double half_length_m = 0.5 * (params.images_per_strip - 1) * base_m;

  FlightSpec flight;
  flight.name = "r";
  flight.scale_number = scale_number;
  flight.forward_overlap = kRenderedForwardOverlap;
  flight.extra_exposures_per_end = 0;
  flight.ground_speed_m_per_s = 60.0;
  flight.start_time_s = 36000.0;
  flight.turn_time_s = 120.0;
  for (int k = 0; k < params.num_strips; ++k) {
    const double y = (k - 0.5 * (params.num_strips - 1)) * spacing_m;
    // Alternating directions: even strips eastwards, odd ones westwards.
    const bool east = k % 2 == 0;
    flight.strips.push_back(EastWest(y,
                                     east ? -half_length_m : half_length_m,
                                     east ? half_length_m : -half_length_m,
                                     false));
  }
  options.flights = {flight};

  // Coverage of the block (nominal), m.
  const Eigen::Vector2d coverage_half(
      half_length_m + 0.5 * footprint_along_m,
      0.5 * (params.num_strips - 1) * spacing_m + 0.5 * footprint_across_m);

  TerrainOptions terrain;
  const Eigen::Vector2d terrain_half =
      coverage_half + Eigen::Vector2d::Constant(0.25 * flying_height_m);
  terrain.min_corner_in_mapping = -terrain_half;
  terrain.size_m = 2.0 * terrain_half;
  terrain.spacing_m = params.terrain_spacing_m;
  terrain.mean_height_m = kRenderedMeanHeightM;
  terrain.relief_m = kRenderedReliefFraction * flying_height_m;
  terrain.seed = 1;
  options.terrain = std::make_shared<const Terrain>(MakeTerrain(terrain));
  options.relief.mean_height_m = kRenderedMeanHeightM;

  GroundPointOptions& gp = options.ground_points;
  gp.field_min_xy_m = -0.8 * coverage_half;
  gp.field_max_xy_m = 0.8 * coverage_half;
  gp.grid_columns = params.ground_columns;
  gp.grid_rows = params.ground_rows;
  gp.inset_m = 0.0;
  gp.jitter_fraction = 0.15;
  gp.extra_points_xy_m.clear();
  gp.survey_sigma_m = 0.01;

  options.tie_points.enabled = false;

  TrueCalibrationOptions& truth = options.truth;
  // Misalignment only: the mounting of a digital camera is known (nominal
  // R_c^b0), unlike the seed's 161.8 gon yaw "boresight".
  truth.boresight_rpy_rad =
      Eigen::Vector3d(GonToRad(0.1032), GonToRad(0.0561), GonToRad(0.0900));
  truth.dc_mm = -0.012;
  truth.dx0_mm = 0.006;
  truth.dy0_mm = -0.009;
  // The lens distortion is in the camera certificate (a digital camera's
  // calibration report has it); the flight-condition truth differs from the
  // certificate only by dc, dx0, dy0, which sets 6 and 9 can model.
  options.camera.k1 = -0.02;
  options.camera.k2 = 0.01;
  options.camera.p1 = 1e-4;
  options.camera.p2 = -5e-5;

  options.noise.image_sigma_mm = 0.3 * params.pixel_pitch_mm;
  options.noise.gnss_sigma_m = Eigen::Vector3d::Constant(0.05);

  SimulatedImageOptions& images = preset.images;
  images.enabled = true;
  images.jpeg_quality = 92;
  images.texture.texel_size_m = params.texel_size_m;
  images.render.noise_sigma = 1.5;
  images.render.supersampling = 1;

  preset.projects = {
      {params.name, params.description, {0}, CheckPointRule::CHECKERBOARD}};
  return preset;
}

RenderedPresetParams RenderedSmallParams() {
  RenderedPresetParams params;
  params.name = "rendered-small";
  params.description =
      "rendered block for CI: 3 strips x 6 images (alternating directions), "
      "1600 x 1200 px, ground sampling 0.12 m, 365 m above ground, relief 3 "
      "%; no simulated tie points";
  return params;
}

RenderedPresetParams RenderedLargeParams() {
  RenderedPresetParams params;
  params.name = "rendered-large";
  params.width_px = 1000;
  params.height_px = 750;
  params.num_strips = 10;
  params.images_per_strip = 20;
  params.ground_columns = 3;
  params.ground_rows = 3;
  return params;
}

// The description of a resized block (the shape is in it).
std::string ShapeDescription(const RenderedPresetParams& params,
                             const std::string& what) {
  return what + ": " + std::to_string(params.num_strips) + " strips x " +
         std::to_string(params.images_per_strip) +
         " images (alternating directions), " +
         std::to_string(params.width_px) + " x " +
         std::to_string(params.height_px) +
         " px, ground sampling 0.12 m; no simulated tie points";
}

RenderedPresetParams RenderedParams() {
  RenderedPresetParams params;
  params.name = "rendered";
  params.description =
      "rendered benchmark block: 5 strips x 12 images (alternating "
      "directions), 4000 x 3000 px, ground sampling 0.12 m, 913 m above "
      "ground, relief 3 %; no simulated tie points";
  params.width_px = 4000;
  params.height_px = 3000;
  params.pixel_pitch_mm = 0.0046;
  params.num_strips = 5;
  params.images_per_strip = 12;
  params.ground_columns = 6;
  params.ground_rows = 5;
  params.terrain_spacing_m = 5.0;
  params.texel_size_m = 0.55;
  return params;
}

// `params` resized to `shape` (RenderedBlockShape).
RenderedPresetParams Resized(RenderedPresetParams params,
                             const RenderedBlockShape& shape) {
  auto check = [](int value, int min, const char* what) {
    if (value != 0 && value < min) {
      throw std::invalid_argument(std::string(what) + " must be at least " +
                                  std::to_string(min) + " (got " +
                                  std::to_string(value) + ")");
    }
  };
  check(shape.num_strips, 1, "strips");
  check(shape.images_per_strip, 2, "images per strip");
  check(shape.width_px, 64, "image width");
  check(shape.height_px, 48, "image height");
  if (shape.num_strips > 0) params.num_strips = shape.num_strips;
  if (shape.images_per_strip > 0)
    params.images_per_strip = shape.images_per_strip;
  if (shape.width_px > 0) params.width_px = shape.width_px;
  if (shape.height_px > 0) params.height_px = shape.height_px;
  // About one ground point per 4 x 4 images, at least the preset's grid.
  params.ground_columns =
      std::max(params.ground_columns, (params.num_strips + 3) / 4);
  params.ground_rows =
      std::max(params.ground_rows, (params.images_per_strip + 3) / 4);
  return params;
}

}  // namespace

SimulationPreset RenderedSmallPreset() {
  return MakeRenderedPreset(RenderedSmallParams());
}

SimulationPreset RenderedPreset() {
  return MakeRenderedPreset(RenderedParams());
}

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

void UseGaussMarkovTrajectoryNoise(SimulationOptions* options) {
  ObservationNoiseOptions& noise = options->noise;
  noise.gnss_sigma_m = Eigen::Vector3d::Constant(0.03);
  noise.gnss_markov_sigma_m = Eigen::Vector3d::Constant(0.095);
  noise.gnss_markov_time_s = 300.0;
  noise.imu_sigma_rad =
      Eigen::Vector3d(MgonToRad(2.0), MgonToRad(2.0), MgonToRad(3.3));
  noise.imu_markov_sigma_rad =
      Eigen::Vector3d(MgonToRad(5.1), MgonToRad(5.1), MgonToRad(8.3));
  noise.imu_markov_time_s = 300.0;
}

std::optional<SimulationPreset> MakeSimulationPreset(
    const std::string& name, const RenderedBlockShape& shape) {
  std::optional<RenderedPresetParams> rendered;
  if (name == "rendered-small") rendered = RenderedSmallParams();
  if (name == "rendered") rendered = RenderedParams();
  if (name == "rendered-large") rendered = RenderedLargeParams();
  if (rendered) {
    if (shape.IsDefault() && name != "rendered-large")
      return MakeRenderedPreset(*rendered);
    RenderedPresetParams params = Resized(*rendered, shape);
    params.description =
        ShapeDescription(params,
                         name == "rendered-large" ? "rendered scaling block"
                                                  : name + " resized");
    return MakeRenderedPreset(params);
  }
  if (!shape.IsDefault()) {
    throw std::invalid_argument(
        "the block shape (strips, images per strip, image size) applies to "
        "the rendered presets only, not to '" +
        name + "'");
  }
  if (name == "fredrikstad") return FredrikstadPreset();
  return std::nullopt;
}

std::vector<std::string> SimulationPresetNames() {
  return {"fredrikstad", "rendered-small", "rendered", "rendered-large"};
}

}  // namespace aat

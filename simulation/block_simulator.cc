// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/block_simulator.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "simulation/random.h"

#include <Eigen/LU>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace aat {
namespace {

bool IsValidFlightName(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-';
  });
}

bool IsNonNegative(const Eigen::Vector3d& v) {
  return v.minCoeff() >= 0.0 && v.allFinite();
}

// Air base B (m) of a flight: the format in flight direction is the image's
// y' extent, because the nominal mounting puts y' along body x.
double AirBaseM(const FlightSpec& flight, const Camera& camera) {
  return (1.0 - flight.forward_overlap) * camera.HeightMm() * 1e-3 *
         flight.scale_number;
}

std::string ImageName(const std::string& flight, StripId strip, int k) {
  char buffer[64];
  std::snprintf(
      buffer, sizeof(buffer), "_s%02d_%03d", static_cast<int>(strip), k);
  return flight + buffer;
}

std::string NumberedName(const char* format, int number) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), format, number);
  return buffer;
}

// Geometry of one strip line as planned: nominal exposure stations along it.
struct LineGeometry {
  Eigen::Vector2d mid_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // unit, start -> end
  std::vector<double> stations_m;  // along-track offsets from mid_xy
};

// Right-hand side of a horizontal direction (east for a northward track).
Eigen::Vector2d RightOf(const Eigen::Vector2d& direction) {
  return Eigen::Vector2d(direction.y(), -direction.x());
}

// The certificate camera, the true camera and the true system calibration
// (without the strip systematics, drawn with the trajectory).
void SetTrueCalibration(const SimulationOptions& options,
                        SimulatedBlock* block) {
  block->certificate_camera = options.camera;
  block->certificate_camera.camera_id = 1;
  const TrueCalibrationOptions& truth = options.truth;
  Eigen::Matrix<double, kNumCameraParams, 1> interior;
  interior << truth.dc_mm, truth.dx0_mm, truth.dy0_mm, truth.k1, truth.k2,
      truth.k3, truth.p1, truth.p2;
  block->true_camera = block->certificate_camera;
  block->true_camera.SetParams(block->certificate_camera.Params() + interior);
  SystemCalibration& calibration = block->true_calibration;
  calibration.boresight_rpy_rad = truth.boresight_rpy_rad;
  calibration.gnss_shift_m = truth.gnss_shift_m;
  calibration.lever_arm_correction_m = truth.lever_arm_correction_m;
  calibration.time_offset_s = truth.time_offset_s;
  calibration.interior_corrections[block->certificate_camera.camera_id] =
      interior;
  block->true_body_from_camera =
      BodyFromCamera(options.nominal_body_from_camera, truth.boresight_rpy_rad);
}

// Ground points on the jittered grid, then the extra points, with their
// surveyed coordinates (not yet measured in the images).
void SimulateGroundPoints(const SimulationOptions& options,
                          SimulatedBlock* block) {
  SimulationRng layout_rng(options.seed, RandomStream::GROUND_POINT_LAYOUT);
  SimulationRng survey_rng(options.seed, RandomStream::SURVEY_NOISE);
  const GroundPointOptions& gp = options.ground_points;
  std::vector<Eigen::Vector2d> ground_xy;
  const Eigen::Vector2d grid_min =
      gp.field_min_xy_m + Eigen::Vector2d::Constant(gp.inset_m);
  const Eigen::Vector2d grid_max =
      gp.field_max_xy_m - Eigen::Vector2d::Constant(gp.inset_m);
  const Eigen::Vector2d spacing(
      (grid_max.x() - grid_min.x()) / (gp.grid_columns - 1),
      (grid_max.y() - grid_min.y()) / (gp.grid_rows - 1));
  for (int row = 0; row < gp.grid_rows; ++row) {
    for (int col = 0; col < gp.grid_columns; ++col) {
      Eigen::Vector2d xy =
          grid_min + Eigen::Vector2d(col * spacing.x(), row * spacing.y());
      xy.x() +=
          layout_rng.Uniform(-1.0, 1.0) * gp.jitter_fraction * spacing.x();
      xy.y() +=
          layout_rng.Uniform(-1.0, 1.0) * gp.jitter_fraction * spacing.y();
      ground_xy.push_back(
          xy.cwiseMax(gp.field_min_xy_m).cwiseMin(gp.field_max_xy_m));
    }
  }
  for (const Eigen::Vector2d& xy : gp.extra_points_xy_m)
    ground_xy.push_back(xy);
  for (size_t i = 0; i < ground_xy.size(); ++i) {
    SimulatedPoint point;
    point.name = NumberedName("GCP%02d", static_cast<int>(i) + 1);
    point.kind = SimulatedPointKind::GROUND;
    point.true_in_mapping = Eigen::Vector3d(
        ground_xy[i].x(),
        ground_xy[i].y(),
        options.TerrainHeightAt(ground_xy[i].x(), ground_xy[i].y()));
    Eigen::Vector3d noise;
    for (int axis = 0; axis < 3; ++axis) {
      noise[axis] = survey_rng.Gaussian(gp.survey_sigma_m);
    }
    point.observed_in_mapping = point.true_in_mapping + noise;
    block->points.push_back(point);
  }
}

// The random shifts and drifts of one pass (seed eq. 5), t0 at its middle.
StripSystematics DrawStripSystematics(const TrueCalibrationOptions& truth,
                                      double t0_s,
                                      SimulationRng* rng) {
  StripSystematics systematics;
  systematics.t0_s = t0_s;
  for (int axis = 0; axis < 3; ++axis) {
    systematics.gnss_shift_m[axis] =
        rng->Gaussian(truth.strip_gnss_shift_sigma_m);
    systematics.gnss_drift_m_per_s[axis] =
        truth.strip_gnss_drift_m_per_s[axis] +
        rng->Gaussian(truth.strip_gnss_drift_sigma_m_per_s);
    systematics.attitude_shift_rad[axis] =
        rng->Gaussian(truth.strip_attitude_shift_sigma_rad);
    systematics.attitude_drift_rad_per_s[axis] =
        rng->Gaussian(truth.strip_attitude_drift_sigma_rad_per_s);
  }
  return systematics;
}

// What the exposures of one pass over a strip line share.
struct PassPlan {
  int flight_index = 0;
  StripId strip_id = 0;
  bool reverse = false;  // flown from the line's end to its start
  double start_time_s = 0.0;
  double exposure_interval_s = 0.0;
  double flying_z = 0.0;  // nominal height of the camera, m
};

// The true exterior orientations of one pass, appended to block->exposures:
// the pass's heading, cross-track and height offsets, then per exposure the
// position jitter, roll, pitch and heading deviation, all from `rng` in
// this order.
void FlyPass(const SimulationOptions& options,
             const LineGeometry& line,
             const PassPlan& plan,
             SimulationRng* rng,
             SimulatedBlock* block) {
  const TrajectoryOptions& traj = options.trajectory;
  const FlightSpec& flight = options.flights[plan.flight_index];
  const MappingFrame& frame = *block->frame;
  const int n = static_cast<int>(line.stations_m.size());
  const Eigen::Vector2d direction =
      plan.reverse ? Eigen::Vector2d(-line.direction) : line.direction;
  const Eigen::Vector2d right = RightOf(direction);
  const double heading_offset = rng->Gaussian(traj.pass_heading_sigma_rad);
  const double cross_offset = rng->Gaussian(traj.pass_offset_sigma_m);
  const double height_offset = rng->Gaussian(traj.pass_offset_sigma_m);
  for (int j = 0; j < n; ++j) {
    const int k = plan.reverse ? n - 1 - j : j;
    const Eigen::Vector2d xy = line.mid_xy +
                               line.stations_m[k] * line.direction +
                               cross_offset * right;
    SimulatedExposure exposure;
    exposure.flight_index = plan.flight_index;
    Eigen::Vector3d center(xy.x(), xy.y(), plan.flying_z + height_offset);
    for (int axis = 0; axis < 3; ++axis) {
      center[axis] += rng->Gaussian(traj.position_sigma_m);
    }
    const double roll = rng->Gaussian(traj.roll_pitch_sigma_rad);
    const double pitch = rng->Gaussian(traj.roll_pitch_sigma_rad);
    const double heading_noise = rng->Gaussian(traj.heading_sigma_rad);
    // Heading of the track in the exposure's own navigation frame
    // (NED: yaw = atan2(east, north)).
    const Eigen::Matrix3d nav_at_center = frame.MappingFromNavAt(center);
    const Eigen::Vector3d track_in_nav =
        nav_at_center.transpose() *
        Eigen::Vector3d(direction.x(), direction.y(), 0.0);
    const double heading = std::atan2(track_in_nav.y(), track_in_nav.x()) +
                           heading_offset + heading_noise;
    exposure.true_eo.center_in_mapping = center;
    exposure.true_eo.mapping_from_camera =
        nav_at_center * RotationFromRollPitchYaw(roll, pitch, heading) *
        options.nominal_body_from_camera;
    exposure.velocity_m_per_s =
        flight.ground_speed_m_per_s *
        Eigen::Vector3d(direction.x(), direction.y(), 0.0);
    Image& image = exposure.image;
    image.image_id = static_cast<ImageId>(block->exposures.size() + 1);
    image.name = ImageName(flight.name, plan.strip_id, j + 1) +
                 options.image_name_suffix;
    image.camera_id = block->certificate_camera.camera_id;
    image.time_s = plan.start_time_s + j * plan.exposure_interval_s;
    image.strip_id = plan.strip_id;
    block->exposures.push_back(exposure);
  }
}

// Trajectory: the true EO of every exposure, flight by flight, pass by pass,
// and the strip systematics of every pass. Returns the strip lines as
// planned, per flight.
std::vector<std::vector<LineGeometry>> SimulateTrajectory(
    const SimulationOptions& options, SimulatedBlock* block) {
  SimulationRng trajectory_rng(options.seed, RandomStream::TRAJECTORY);
  SimulationRng strip_rng(options.seed, RandomStream::STRIP_SYSTEMATICS);
  const Camera& camera = block->certificate_camera;
  std::vector<std::vector<LineGeometry>> lines(options.flights.size());
  StripId strip_id = 0;
  for (size_t f = 0; f < options.flights.size(); ++f) {
    const FlightSpec& flight = options.flights[f];
    const double base = AirBaseM(flight, camera);
    PassPlan plan;
    plan.flight_index = static_cast<int>(f);
    plan.flying_z = options.MeanTerrainHeight() +
                    camera.camera_constant_mm * 1e-3 * flight.scale_number;
    plan.exposure_interval_s = base / flight.ground_speed_m_per_s;
    double t = flight.start_time_s;
    for (const StripSpec& strip : flight.strips) {
      const int n = NumExposuresOfStrip(strip, flight, camera);
      LineGeometry line;
      line.mid_xy = 0.5 * (strip.start_xy_m + strip.end_xy_m);
      line.direction = (strip.end_xy_m - strip.start_xy_m).normalized();
      for (int k = 0; k < n; ++k) {
        line.stations_m.push_back((k - 0.5 * (n - 1)) * base);
      }
      lines[f].push_back(line);
      for (int pass = 0; pass < (strip.both_directions ? 2 : 1); ++pass) {
        plan.strip_id = ++strip_id;
        plan.reverse = pass == 1;
        plan.start_time_s = t;
        if (options.truth.HasStripSystematics()) {
          block->true_calibration.strips[strip_id] =
              DrawStripSystematics(options.truth,
                                   t + 0.5 * (n - 1) * plan.exposure_interval_s,
                                   &strip_rng);
        }
        FlyPass(options, line, plan, &trajectory_rng, block);
        t += (n - 1) * plan.exposure_interval_s + flight.turn_time_s;
      }
    }
  }
  return lines;
}

// GNSS/IMU observations by inverting the sensor chain: white noise plus the
// Gauss-Markov errors (ObservationNoiseOptions), each from its own stream.
void SimulateGnssImu(const SimulationOptions& options, SimulatedBlock* block) {
  const MappingFrame& frame = *block->frame;
  const SystemCalibration& calibration = block->true_calibration;
  const Eigen::Vector3d lever_arm_in_camera =
      LeverArmInCamera(options.lever_arm,
                       options.truth.lever_arm_correction_m,
                       block->true_body_from_camera);
  SimulationRng gnss_rng(options.seed, RandomStream::GNSS_NOISE);
  SimulationRng imu_rng(options.seed, RandomStream::IMU_NOISE);
  SimulationRng gnss_markov_rng(options.seed, RandomStream::GNSS_MARKOV);
  SimulationRng imu_markov_rng(options.seed, RandomStream::IMU_MARKOV);
  const std::vector<Eigen::Vector3d> gnss_markov =
      GaussMarkovErrors(block->exposures,
                        options.noise.gnss_markov_sigma_m,
                        options.noise.gnss_markov_time_s,
                        &gnss_markov_rng);
  const std::vector<Eigen::Vector3d> imu_markov =
      GaussMarkovErrors(block->exposures,
                        options.noise.imu_markov_sigma_rad,
                        options.noise.imu_markov_time_s,
                        &imu_markov_rng);
  for (size_t e = 0; e < block->exposures.size(); ++e) {
    SimulatedExposure& exposure = block->exposures[e];
    const Eigen::Matrix3d& mapping_from_camera =
        exposure.true_eo.mapping_from_camera;
    exposure.true_antenna_in_mapping =
        exposure.true_eo.center_in_mapping +
        mapping_from_camera * lever_arm_in_camera;
    exposure.true_mapping_from_nav =
        frame.MappingFromNavAt(exposure.true_antenna_in_mapping);
    exposure.true_roll_pitch_yaw_rad =
        RollPitchYawFromCamera(exposure.true_mapping_from_nav,
                               mapping_from_camera,
                               block->true_body_from_camera);
    Image& image = exposure.image;
    GnssImuObservation& obs = image.gnss_imu;
    obs.has_position = true;
    obs.has_attitude = true;
    Eigen::Vector3d gnss_noise;
    Eigen::Vector3d imu_noise;
    for (int axis = 0; axis < 3; ++axis) {
      gnss_noise[axis] = gnss_rng.Gaussian(options.noise.gnss_sigma_m[axis]);
      imu_noise[axis] = imu_rng.Gaussian(options.noise.imu_sigma_rad[axis]);
    }
    gnss_noise += gnss_markov[e];
    imu_noise += imu_markov[e];
    obs.position_in_mapping =
        exposure.true_antenna_in_mapping +
        GnssOffset(calibration, image, exposure.velocity_m_per_s) + gnss_noise;
    obs.position_in_crs = frame.CrsFromMapping(obs.position_in_mapping);
    obs.mapping_from_nav = frame.MappingFromNavAt(obs.position_in_mapping);
    const Eigen::Vector3d rpy = exposure.true_roll_pitch_yaw_rad +
                                AttitudeOffset(calibration, image) + imu_noise;
    for (int axis = 0; axis < 3; ++axis) {
      obs.roll_pitch_yaw_rad[axis] = WrapAngle(rpy[axis]);
    }
  }
}

// The image measurements of points: where they project into the format
// (less the margin) of the exposures, then the image noise, drawn in the
// order the measurements are added.
class ImageMeasurer {
 public:
  ImageMeasurer(const SimulationOptions& options, const SimulatedBlock& block)
      : block_(block),
        image_sigma_mm_(options.noise.image_sigma_mm),
        half_width_(0.5 * block.certificate_camera.WidthMm() -
                    options.format_margin_mm),
        half_height_(0.5 * block.certificate_camera.HeightMm() -
                     options.format_margin_mm),
        image_rng_(options.seed, RandomStream::IMAGE_NOISE) {}

  // The true measurements of one point in the exposures of `flight_index`
  // (-1: all flights), exposure by exposure; noise not yet added.
  std::vector<SimulatedMeasurement> Measure(
      const Eigen::Vector3d& point_in_mapping,
      int flight_index,
      size_t point_index) const {
    std::vector<SimulatedMeasurement> result;
    for (size_t e = 0; e < block_.exposures.size(); ++e) {
      const SimulatedExposure& exposure = block_.exposures[e];
      if (flight_index >= 0 && exposure.flight_index != flight_index) continue;
      Eigen::Vector2d xy;
      if (!block_.true_camera.Project(
              exposure.true_eo.CameraFromMapping(point_in_mapping), &xy)) {
        continue;
      }
      if (std::abs(xy.x()) > half_width_ || std::abs(xy.y()) > half_height_) {
        continue;
      }
      SimulatedMeasurement measurement;
      measurement.exposure_index = e;
      measurement.point_index = point_index;
      measurement.true_xy_mm = xy;
      result.push_back(measurement);
    }
    return result;
  }

  // Adds the noise (x, then y of each) and appends to `measurements`.
  void Add(std::vector<SimulatedMeasurement> measured,
           std::vector<SimulatedMeasurement>* measurements) {
    for (SimulatedMeasurement& m : measured) {
      const double nx = image_rng_.Gaussian(image_sigma_mm_);
      const double ny = image_rng_.Gaussian(image_sigma_mm_);
      m.observed_xy_mm = m.true_xy_mm + Eigen::Vector2d(nx, ny);
      measurements->push_back(m);
    }
  }

 private:
  const SimulatedBlock& block_;
  const double image_sigma_mm_;
  const double half_width_;
  const double half_height_;
  SimulationRng image_rng_;
};

// Along-track offsets of the von Gruber positions of a line: every station
// and the midpoints between consecutive ones, 2N - 1 in line order.
std::vector<double> VonGruberStations(const LineGeometry& line) {
  std::vector<double> along;
  for (size_t k = 0; k < line.stations_m.size(); ++k) {
    if (k > 0) {
      along.push_back(0.5 * (line.stations_m[k - 1] + line.stations_m[k]));
    }
    along.push_back(line.stations_m[k]);
  }
  return along;
}

// Tie points in the von Gruber positions of every model, measured in the
// images of their own flight; those with fewer than min_rays rays are
// dropped (their positions' draws are made all the same).
void SimulateTiePoints(const SimulationOptions& options,
                       const std::vector<std::vector<LineGeometry>>& lines,
                       ImageMeasurer* measurer,
                       SimulatedBlock* block) {
  SimulationRng tie_rng(options.seed, RandomStream::TIE_POINT_LAYOUT);
  const TiePointOptions& tie = options.tie_points;
  int tie_number = 0;
  for (size_t f = 0; f < options.flights.size(); ++f) {
    const double scale_m_per_mm = options.flights[f].scale_number * 1e-3;
    const double across_m = tie.across_offset_mm * scale_m_per_mm;
    const double jitter_m = tie.jitter_mm * scale_m_per_mm;
    for (const LineGeometry& line : lines[f]) {
      const Eigen::Vector2d right = RightOf(line.direction);
      for (const double s : VonGruberStations(line)) {
        for (int across = -1; across <= 1; ++across) {
          for (int i = 0; i < tie.points_per_position; ++i) {
            const double ds = tie_rng.Uniform(-jitter_m, jitter_m);
            const double dq = tie_rng.Uniform(-jitter_m, jitter_m);
            const Eigen::Vector2d xy = line.mid_xy + (s + ds) * line.direction +
                                       (across * across_m + dq) * right;
            const Eigen::Vector3d x(
                xy.x(), xy.y(), options.TerrainHeightAt(xy.x(), xy.y()));
            std::vector<SimulatedMeasurement> rays =
                measurer->Measure(x, static_cast<int>(f), block->points.size());
            if (static_cast<int>(rays.size()) < tie.min_rays) continue;
            SimulatedPoint point;
            point.name = NumberedName("T%06d", ++tie_number);
            point.kind = SimulatedPointKind::TIE;
            point.flight_index = static_cast<int>(f);
            point.true_in_mapping = x;
            point.observed_in_mapping = x;
            block->points.push_back(point);
            measurer->Add(std::move(rays), &block->measurements);
          }
        }
      }
    }
  }
}

}  // namespace

bool ReliefOptions::Check() const {
  CHECK_OPTION(std::isfinite(mean_height_m));
  CHECK_OPTION_GE(amplitude_m, 0.0);
  CHECK_OPTION_GT(wavelength_m, 0.0);
  return true;
}

double ReliefHeight(const ReliefOptions& options, double x_m, double y_m) {
  const double l = options.wavelength_m;
  const double two_pi = 2.0 * kPi;
  const double wave1 = std::sin(two_pi * x_m / l + 0.3) *
                       std::cos(two_pi * y_m / (1.3 * l) - 0.5);
  const double wave2 =
      std::sin(two_pi * (0.6 * x_m - 0.8 * y_m) / (0.45 * l) + 1.1);
  return options.mean_height_m +
         options.amplitude_m * (0.6 * wave1 + 0.4 * wave2);
}

bool FlightSpec::Check() const {
  CHECK_OPTION(IsValidFlightName(name));
  CHECK_OPTION_GT(scale_number, 0.0);
  CHECK_OPTION_GT(forward_overlap, 0.0);
  CHECK_OPTION_LT(forward_overlap, 1.0);
  CHECK_OPTION_GE(extra_exposures_per_end, 0);
  CHECK_OPTION_GT(ground_speed_m_per_s, 0.0);
  CHECK_OPTION(std::isfinite(start_time_s));
  CHECK_OPTION_GT(turn_time_s, 0.0);
  CHECK_OPTION(!strips.empty());
  for (const StripSpec& strip : strips) {
    CHECK_OPTION((strip.end_xy_m - strip.start_xy_m).norm() > 0.0);
  }
  return true;
}

bool TrajectoryOptions::Check() const {
  CHECK_OPTION_GE(roll_pitch_sigma_rad, 0.0);
  CHECK_OPTION_GE(pass_heading_sigma_rad, 0.0);
  CHECK_OPTION_GE(heading_sigma_rad, 0.0);
  CHECK_OPTION_GE(pass_offset_sigma_m, 0.0);
  CHECK_OPTION_GE(position_sigma_m, 0.0);
  return true;
}

bool GroundPointOptions::Check() const {
  CHECK_OPTION(field_min_xy_m.x() < field_max_xy_m.x());
  CHECK_OPTION(field_min_xy_m.y() < field_max_xy_m.y());
  CHECK_OPTION_GE(grid_columns, 2);
  CHECK_OPTION_GE(grid_rows, 2);
  CHECK_OPTION_GE(inset_m, 0.0);
  CHECK_OPTION_LT(2.0 * inset_m, (field_max_xy_m - field_min_xy_m).minCoeff());
  CHECK_OPTION_GE(jitter_fraction, 0.0);
  CHECK_OPTION_LT(jitter_fraction, 0.5);
  CHECK_OPTION_GE(survey_sigma_m, 0.0);
  return true;
}

bool TiePointOptions::Check() const {
  CHECK_OPTION_GE(points_per_position, 1);
  CHECK_OPTION_GT(across_offset_mm, 0.0);
  CHECK_OPTION_GE(jitter_mm, 0.0);
  CHECK_OPTION_GE(min_rays, 2);
  return true;
}

bool ObservationNoiseOptions::Check() const {
  CHECK_OPTION_GE(image_sigma_mm, 0.0);
  CHECK_OPTION(IsNonNegative(gnss_sigma_m));
  CHECK_OPTION(IsNonNegative(imu_sigma_rad));
  CHECK_OPTION(IsNonNegative(gnss_markov_sigma_m));
  CHECK_OPTION(IsNonNegative(imu_markov_sigma_rad));
  if (gnss_markov_sigma_m.maxCoeff() > 0)
    CHECK_OPTION_GT(gnss_markov_time_s, 0.0);
  if (imu_markov_sigma_rad.maxCoeff() > 0)
    CHECK_OPTION_GT(imu_markov_time_s, 0.0);
  return true;
}

bool TrueCalibrationOptions::HasStripSystematics() const {
  return !strip_gnss_drift_m_per_s.isZero() || strip_gnss_shift_sigma_m > 0 ||
         strip_gnss_drift_sigma_m_per_s > 0 ||
         strip_attitude_shift_sigma_rad > 0 ||
         strip_attitude_drift_sigma_rad_per_s > 0;
}

bool TrueCalibrationOptions::Check() const {
  CHECK_OPTION(boresight_rpy_rad.allFinite());
  CHECK_OPTION(gnss_shift_m.allFinite());
  CHECK_OPTION(std::isfinite(dc_mm) && std::isfinite(dx0_mm) &&
               std::isfinite(dy0_mm));
  CHECK_OPTION(std::isfinite(k1) && std::isfinite(k2) && std::isfinite(k3) &&
               std::isfinite(p1) && std::isfinite(p2));
  CHECK_OPTION(std::isfinite(time_offset_s));
  CHECK_OPTION(lever_arm_correction_m.allFinite());
  CHECK_OPTION(strip_gnss_drift_m_per_s.allFinite());
  CHECK_OPTION_GE(strip_gnss_shift_sigma_m, 0.0);
  CHECK_OPTION_GE(strip_gnss_drift_sigma_m_per_s, 0.0);
  CHECK_OPTION_GE(strip_attitude_shift_sigma_rad, 0.0);
  CHECK_OPTION_GE(strip_attitude_drift_sigma_rad_per_s, 0.0);
  return true;
}

Camera DefaultFilmCamera() {
  Camera camera;
  camera.camera_id = 1;
  camera.name = "Leica RC30 (simulated film camera, scanned at 12.5 um)";
  camera.camera_constant_mm = 153.0;
  camera.principal_point_mm = Eigen::Vector2d::Zero();
  camera.pixel_pitch_mm = 0.0125;
  camera.width_px = 18400;  // 230 mm / 12.5 um
  camera.height_px = 18400;
  return camera;
}

LeverArm SimulationOptions::DefaultLeverArm() {
  LeverArm lever_arm;
  lever_arm.offset_m = Eigen::Vector3d(0.12, -0.05, -1.45);
  lever_arm.frame = LeverArmFrame::BODY;
  return lever_arm;
}

bool SimulationOptions::Check() const {
  CHECK_OPTION(!MappingFrame::IsLocalCrs(crs) && !crs.empty());
  CHECK_OPTION(origin_lat_lon_h.allFinite());
  CHECK_OPTION(std::abs(origin_lat_lon_h.x()) < 89.0);
  CHECK_OPTION_GT(camera.camera_constant_mm, 0.0);
  CHECK_OPTION_GT(camera.pixel_pitch_mm, 0.0);
  CHECK_OPTION_GT(camera.width_px, 0);
  CHECK_OPTION_GT(camera.height_px, 0);
  CHECK_OPTION(std::abs(nominal_body_from_camera.determinant() - 1.0) < 1e-9);
  CHECK_OPTION(lever_arm.offset_m.allFinite());
  CHECK_OPTION_GE(format_margin_mm, 0.0);
  CHECK_OPTION_LT(format_margin_mm,
                  0.5 * std::min(camera.WidthMm(), camera.HeightMm()));
  CHECK_OPTION(relief.Check());
  CHECK_OPTION(image_name_suffix.find_first_of("/\\,\"") == std::string::npos);
  CHECK_OPTION(ground_points.Check());
  CHECK_OPTION(tie_points.Check());
  CHECK_OPTION(trajectory.Check());
  CHECK_OPTION(noise.Check());
  CHECK_OPTION(truth.Check());
  CHECK_OPTION(!flights.empty());
  for (size_t i = 0; i < flights.size(); ++i) {
    CHECK_OPTION(flights[i].Check());
    for (size_t j = 0; j < i; ++j) {
      CHECK_OPTION(flights[i].name != flights[j].name);
    }
  }
  return true;
}

double SimulationOptions::TerrainHeightAt(double x_m, double y_m) const {
  return terrain ? terrain->HeightAt(x_m, y_m) : ReliefHeight(relief, x_m, y_m);
}

double SimulationOptions::MeanTerrainHeight() const {
  return terrain ? terrain->MeanHeight() : relief.mean_height_m;
}

int SimulatedBlock::NumExposures(int flight_index) const {
  return static_cast<int>(std::count_if(
      exposures.begin(), exposures.end(), [flight_index](const auto& e) {
        return e.flight_index == flight_index;
      }));
}

int SimulatedBlock::NumGroundPoints() const {
  return static_cast<int>(
      std::count_if(points.begin(), points.end(), [](const auto& p) {
        return p.kind == SimulatedPointKind::GROUND;
      }));
}

int SimulatedBlock::NumTiePoints() const {
  return static_cast<int>(points.size()) - NumGroundPoints();
}

int NumExposuresOfStrip(const StripSpec& strip,
                        const FlightSpec& flight,
                        const Camera& camera) {
  const double length = (strip.end_xy_m - strip.start_xy_m).norm();
  const double base = AirBaseM(flight, camera);
  // The small tolerance keeps a length of exactly k bases at k + 1
  // exposures despite rounding.
  return static_cast<int>(std::ceil(length / base - 1e-9)) + 1 +
         2 * flight.extra_exposures_per_end;
}

std::vector<Eigen::Vector3d> GaussMarkovErrors(
    const std::vector<SimulatedExposure>& exposures,
    const Eigen::Vector3d& sigma,
    double tau_s,
    SimulationRng* rng) {
  std::vector<Eigen::Vector3d> out(exposures.size(), Eigen::Vector3d::Zero());
  if (!(sigma.maxCoeff() > 0)) return out;
  std::vector<size_t> order(exposures.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const SimulatedExposure& ea = exposures[a];
    const SimulatedExposure& eb = exposures[b];
    return ea.flight_index != eb.flight_index
               ? ea.flight_index < eb.flight_index
               : ea.image.time_s < eb.image.time_s;
  });
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < order.size(); ++k) {
    const SimulatedExposure& exposure = exposures[order[k]];
    const bool first =
        k == 0 || exposures[order[k - 1]].flight_index != exposure.flight_index;
    const double phi = first
                           ? 0.0
                           : std::exp(-(exposure.image.time_s -
                                        exposures[order[k - 1]].image.time_s) /
                                      tau_s);
    for (int axis = 0; axis < 3; ++axis) {
      e[axis] = phi * e[axis] +
                rng->Gaussian(sigma[axis] * std::sqrt(1.0 - phi * phi));
    }
    out[order[k]] = e;
  }
  return out;
}

SimulatedBlock SimulateBlock(const SimulationOptions& options) {
  THROW_CHECK(options.Check());
  SimulatedBlock block;
  block.options = options;
  block.frame =
      std::make_shared<MappingFrame>(options.crs, options.origin_lat_lon_h);
  // Every component draws from its own random stream (simulation/random.h),
  // so the order of these steps does not change the numbers; within a
  // step the order of the draws is that of the block's data.
  SetTrueCalibration(options, &block);
  SimulateGroundPoints(options, &block);
  const std::vector<std::vector<LineGeometry>> lines =
      SimulateTrajectory(options, &block);
  SimulateGnssImu(options, &block);
  // Ground points first, then the tie points: both draw image noise.
  ImageMeasurer measurer(options, block);
  for (size_t p = 0; p < block.points.size(); ++p) {
    measurer.Add(measurer.Measure(block.points[p].true_in_mapping, -1, p),
                 &block.measurements);
  }
  if (options.tie_points.enabled) {
    SimulateTiePoints(options, lines, &measurer, &block);
  }
  return block;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/block_simulator.h"

#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "simulation/presets.h"
#include "simulation/random.h"
#include "simulation/simulation_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

namespace aat {
namespace {

// The preset is simulated once for all tests of this file (~0.2 s).
const SimulatedBlock& Fredrikstad() {
  static const SimulatedBlock* block =
      new SimulatedBlock(SimulateBlock(FredrikstadPreset().options));
  return *block;
}

// Sum of squared whitened residuals and their number.
struct ChiSquare {
  double sum = 0.0;
  int n = 0;
  void Add(double residual, double sigma) {
    sum += (residual / sigma) * (residual / sigma);
    ++n;
  }
  // For n independent N(0, 1) residuals chi2 has mean n and variance 2n; with
  // n in the thousands it is normal to good approximation. |z| < 4 fails
  // a correct simulation with probability 6e-5 (and the seed is fixed).
  double Z() const { return (sum - n) / std::sqrt(2.0 * n); }
  bool WithinBound() const { return std::abs(Z()) < 4.0; }
};

TEST(SimulationRng, DeterministicAndStandardNormal) {
  SimulationRng a(5, RandomStream::GNSS_NOISE);
  SimulationRng b(5, RandomStream::GNSS_NOISE);
  SimulationRng c(5, RandomStream::IMU_NOISE);
  SimulationRng d(6, RandomStream::GNSS_NOISE);
  EXPECT_EQ(a.Gaussian(), b.Gaussian());
  SimulationRng a2(5, RandomStream::GNSS_NOISE);
  const double first = a2.Gaussian();
  EXPECT_NE(first, c.Gaussian());
  EXPECT_NE(first, d.Gaussian());
  // Moments of 200000 draws: mean 0 +- 4/sqrt(n), variance 1 +- 4 sqrt(2/n).
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0, uniform_sum = 0.0;
  SimulationRng rng(1, RandomStream::TRAJECTORY);
  for (int i = 0; i < n; ++i) {
    const double z = rng.Gaussian();
    sum += z;
    sum2 += z * z;
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    uniform_sum += u;
  }
  EXPECT_NEAR(sum / n, 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 4.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(uniform_sum / n, 0.5, 4.0 * std::sqrt(1.0 / 12.0 / n));
}

TEST(ReliefHeight, BoundedAndGentle) {
  const ReliefOptions relief;
  double min_h = 1e9, max_h = -1e9, max_slope = 0.0;
  for (double x = -3000; x <= 3000; x += 50) {
    for (double y = -3500; y <= 3500; y += 50) {
      const double h = ReliefHeight(relief, x, y);
      min_h = std::min(min_h, h);
      max_h = std::max(max_h, h);
      const double dx = ReliefHeight(relief, x + 1, y) - h;
      const double dy = ReliefHeight(relief, x, y + 1) - h;
      max_slope = std::max(max_slope, std::hypot(dx, dy));
    }
  }
  EXPECT_GE(min_h, relief.mean_height_m - relief.amplitude_m);
  EXPECT_LE(max_h, relief.mean_height_m + relief.amplitude_m);
  EXPECT_GT(max_h - min_h, relief.amplitude_m);  // there is relief
  EXPECT_LT(max_slope, 0.05);                    // gentle: < 5 %
}

TEST(SimulationOptions, CheckAcceptsPresetAndRejectsBrokenFields) {
  const SimulationOptions good = FredrikstadPreset().options;
  EXPECT_TRUE(good.Check());
  EXPECT_FALSE(SimulationOptions().Check());  // no flights
  auto broken = [&good](auto mutate) {
    SimulationOptions options = good;
    mutate(&options);
    return options.Check();
  };
  EXPECT_FALSE(broken([](SimulationOptions* o) { o->crs = "local"; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->camera.pixel_pitch_mm = 0; }));
  EXPECT_FALSE(broken([](SimulationOptions* o) { o->format_margin_mm = -1; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->relief.wavelength_m = 0; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->ground_points.grid_rows = 1; }));
  EXPECT_FALSE(broken(
      [](SimulationOptions* o) { o->ground_points.jitter_fraction = 0.5; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->ground_points.inset_m = 2500; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->tie_points.min_rays = 1; }));
  EXPECT_FALSE(broken(
      [](SimulationOptions* o) { o->tie_points.points_per_position = 0; }));
  EXPECT_FALSE(broken(
      [](SimulationOptions* o) { o->trajectory.position_sigma_m = -1; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->noise.image_sigma_mm = -1; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->noise.gnss_sigma_m.x() = -0.1; }));
  EXPECT_FALSE(broken([](SimulationOptions* o) {
    o->truth.strip_gnss_drift_sigma_m_per_s = -1;
  }));
  EXPECT_FALSE(broken(
      [](SimulationOptions* o) { o->flights[0].forward_overlap = 1.0; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->flights[0].name = "a b"; }));
  EXPECT_FALSE(broken(
      [](SimulationOptions* o) { o->flights[1].name = o->flights[0].name; }));
  EXPECT_FALSE(
      broken([](SimulationOptions* o) { o->flights[0].strips.clear(); }));
  EXPECT_FALSE(broken([](SimulationOptions* o) {
    o->flights[0].strips[0].end_xy_m = o->flights[0].strips[0].start_xy_m;
  }));
  SimulationOptions invalid = good;
  invalid.flights.clear();
  EXPECT_THROW(SimulateBlock(invalid), std::invalid_argument);
}

TEST(FredrikstadPreset, ExactCounts) {
  const SimulatedBlock& block = Fredrikstad();
  // Air base = strip spacing = 0.4 * 230 mm * scale: 460 m at 1:5000, 920 m
  // at 1:10000. A strip of length L has ceil(L / B) + 1 + 2 exposures (one
  // extra beyond each end):
  //   1:5000  east-west  L = 5000: ceil(10.87) = 11 -> 14
  //   1:5000  north-south L = 6000: ceil(13.04) = 14 -> 17
  //   1:10000 north-south L = 6000: ceil(6.52) = 7 -> 10
  //   1:10000 east-west  L = 5000: ceil(5.43) = 6 -> 9
  const FlightSpec& cal5000 = block.options.flights[0];
  EXPECT_EQ(
      NumExposuresOfStrip(cal5000.strips[0], cal5000, block.certificate_camera),
      14);
  EXPECT_EQ(
      NumExposuresOfStrip(cal5000.strips[2], cal5000, block.certificate_camera),
      17);
  // cal5000: 2 east-west and 2 north-south lines, each flown twice:
  //   2 * 2 * 14 + 2 * 2 * 17 = 56 + 68 = 124.
  EXPECT_EQ(block.NumExposures(0), 124);
  // cal10000: 4 north-south lines (one flown twice) and one east-west cross
  // line flown twice: 5 * 10 + 2 * 9 = 68.
  EXPECT_EQ(block.NumExposures(1), 68);
  // test5000: 9 north-south and 2 east-west lines, once: 9 * 17 + 2 * 14 =
  // 181 images, 9 * 16 + 2 * 13 = 170 stereo models.
  EXPECT_EQ(block.NumExposures(2), 181);
  EXPECT_EQ(block.exposures.size(), 124u + 68u + 181u);
  // Strips (passes): 8 + 7 + 11 = 26, ids 1..26.
  EXPECT_EQ(block.exposures.back().image.strip_id, 26);

  // 7 x 7 grid + 2 extra ground points = 51; test5000 has 49 check points.
  EXPECT_EQ(block.NumGroundPoints(), 51);
  const std::vector<GroundPointRole> roles =
      GroundPointRoles(block, CheckPointRule::ALL_BUT_DIAGONAL_CORNERS);
  EXPECT_EQ(std::count(roles.begin(), roles.end(), GroundPointRole::CHECK), 49);

  // Tie points: a line of N exposures has 2N - 1 along-track stations, 3
  // positions across, 3 points per position: 9 (2N - 1) per line.
  //   cal5000:  2 * 9 * 27 + 2 * 9 * 33 = 486 + 594 = 1080
  //   cal10000: 4 * 9 * 19 + 9 * 17 = 684 + 153 = 837
  //   test5000: 9 * 9 * 33 + 2 * 9 * 27 = 2673 + 486 = 3159
  // Every one of them is seen at least twice (none dropped).
  std::map<int, int> ties_per_flight;
  std::map<size_t, int> rays;
  for (const SimulatedMeasurement& m : block.measurements)
    ++rays[m.point_index];
  for (size_t p = 0; p < block.points.size(); ++p) {
    const SimulatedPoint& point = block.points[p];
    if (point.kind != SimulatedPointKind::TIE) continue;
    ++ties_per_flight[point.flight_index];
    EXPECT_GE(rays[p], 2) << point.name;
  }
  EXPECT_EQ(ties_per_flight[0], 1080);
  EXPECT_EQ(ties_per_flight[1], 837);
  EXPECT_EQ(ties_per_flight[2], 3159);
  EXPECT_EQ(block.NumTiePoints(), 1080 + 837 + 3159);

  // Every tie measurement lies in an image of the point's own flight.
  for (const SimulatedMeasurement& m : block.measurements) {
    const SimulatedPoint& point = block.points[m.point_index];
    if (point.kind == SimulatedPointKind::TIE) {
      ASSERT_EQ(block.exposures[m.exposure_index].flight_index,
                point.flight_index);
    }
  }
  // The calibration flight 1:5000 (a cross of strips) sees part of the
  // field, the 1:10000 flight and the test block nearly all of it.
  std::map<int, std::set<size_t>> ground_seen;
  for (const SimulatedMeasurement& m : block.measurements) {
    if (block.points[m.point_index].kind == SimulatedPointKind::GROUND) {
      ground_seen[block.exposures[m.exposure_index].flight_index].insert(
          m.point_index);
    }
  }
  std::printf("ground points seen: cal5000 %zu, cal10000 %zu, test5000 %zu\n",
              ground_seen[0].size(),
              ground_seen[1].size(),
              ground_seen[2].size());
  EXPECT_GE(ground_seen[0].size(), 15u);
  EXPECT_EQ(ground_seen[1].size(), 51u);
  EXPECT_EQ(ground_seen[2].size(), 51u);
}

TEST(FredrikstadPreset, TruthIsConsistent) {
  const SimulatedBlock& block = Fredrikstad();
  // The true camera is the certificate plus the calibration's corrections.
  Camera corrected = block.certificate_camera;
  corrected.SetParams(corrected.Params() +
                      block.true_calibration.InteriorCorrection(1));
  EXPECT_NEAR(block.true_camera.camera_constant_mm, 153.0 - 0.0068, 1e-12);
  EXPECT_NEAR(block.true_camera.principal_point_mm.y(), 0.0656, 1e-12);
  for (size_t i = 0; i < block.measurements.size(); i += 97) {
    const SimulatedMeasurement& m = block.measurements[i];
    Eigen::Vector2d xy;
    ASSERT_TRUE(corrected.Project(
        block.exposures[m.exposure_index].true_eo.CameraFromMapping(
            block.points[m.point_index].true_in_mapping),
        &xy));
    EXPECT_LT((xy - m.true_xy_mm).norm(), 1e-12);
  }
  for (const SimulatedExposure& e : block.exposures) {
    // The images fly along their strip: image y' along the track.
    const Eigen::Vector3d y_axis = e.true_eo.mapping_from_camera.col(1);
    const Eigen::Vector3d track = e.velocity_m_per_s.normalized();
    EXPECT_GT(y_axis.dot(track), std::cos(DegToRad(3.0)));
    // The IMU yaw differs from the track heading by about the boresight yaw
    // (161.8383 gon = 145.65 deg): the misalignment is in the truth.
    const double track_heading = std::atan2(track.x(), track.y());
    EXPECT_NEAR(
        std::abs(WrapAngle(track_heading - e.true_roll_pitch_yaw_rad.z() -
                           GonToRad(161.8383))),
        0.0,
        DegToRad(3.0));
    // Re-applying the chain to the true IMU angles gives the true attitude.
    const Eigen::Matrix3d r = MappingFromCamera(e.true_mapping_from_nav,
                                                e.true_roll_pitch_yaw_rad,
                                                block.true_body_from_camera);
    EXPECT_LT(RotationAngleBetween(r, e.true_eo.mapping_from_camera), 1e-12);
    // R_n^m is not the identity swap: it varies across the block.
    EXPECT_GT(RotationAngleBetween(e.true_mapping_from_nav, EnuFromNedAxes()),
              0.0);
  }
  // Meridian convergence across 5 km at 59.2 N: about 5000 / 6.4e6 * tan-ish,
  // several tens of microradians between the western and eastern strips.
  const SimulatedExposure* west = &block.exposures.front();
  const SimulatedExposure* east = &block.exposures.front();
  for (const SimulatedExposure& e : block.exposures) {
    if (e.true_eo.center_in_mapping.x() < west->true_eo.center_in_mapping.x())
      west = &e;
    if (e.true_eo.center_in_mapping.x() > east->true_eo.center_in_mapping.x())
      east = &e;
  }
  EXPECT_GT(RotationAngleBetween(west->true_mapping_from_nav,
                                 east->true_mapping_from_nav),
            5e-4);
}

// Must show (issue 3): the scatter of the simulated observations around the
// truth matches the configured sigma, a chi-square bound over all
// observations; and the bound has the power to reject a wrong sigma or a
// forgotten systematic error.
TEST(FredrikstadPreset, ObservationScatterMatchesSigma) {
  const SimulatedBlock& block = Fredrikstad();
  const ObservationNoiseOptions& noise = block.options.noise;
  ChiSquare image, image_wrong_sigma, gnss, gnss_without_shift, imu, survey;
  for (const SimulatedMeasurement& m : block.measurements) {
    const Eigen::Vector2d r = m.observed_xy_mm - m.true_xy_mm;
    for (int k = 0; k < 2; ++k) {
      image.Add(r[k], noise.image_sigma_mm);
      image_wrong_sigma.Add(r[k], 1.02 * noise.image_sigma_mm);
    }
  }
  for (const SimulatedExposure& e : block.exposures) {
    const Eigen::Vector3d expected =
        e.true_antenna_in_mapping +
        GnssOffset(block.true_calibration, e.image, e.velocity_m_per_s);
    const Eigen::Vector3d r = e.image.gnss_imu.position_in_mapping - expected;
    const Eigen::Vector3d r_no_shift =
        e.image.gnss_imu.position_in_mapping - e.true_antenna_in_mapping;
    const Eigen::Vector3d a = e.image.gnss_imu.roll_pitch_yaw_rad -
                              e.true_roll_pitch_yaw_rad -
                              AttitudeOffset(block.true_calibration, e.image);
    for (int k = 0; k < 3; ++k) {
      gnss.Add(r[k], noise.gnss_sigma_m[k]);
      gnss_without_shift.Add(r_no_shift[k], noise.gnss_sigma_m[k]);
      imu.Add(WrapAngle(a[k]), noise.imu_sigma_rad[k]);
    }
  }
  for (const SimulatedPoint& p : block.points) {
    if (p.kind != SimulatedPointKind::GROUND) continue;
    const Eigen::Vector3d r = p.observed_in_mapping - p.true_in_mapping;
    for (int k = 0; k < 3; ++k)
      survey.Add(r[k], block.options.ground_points.survey_sigma_m);
  }
  ChiSquare all;
  for (const ChiSquare* group : {&image, &gnss, &imu, &survey}) {
    all.sum += group->sum;
    all.n += group->n;
  }
  std::printf(
      "chi2/n: image %.4f (n %d, z %.2f), gnss %.4f (n %d, z %.2f), imu %.4f "
      "(n %d, z %.2f), survey %.4f (n %d, z %.2f), all %.4f (n %d, z %.2f)\n",
      image.sum / image.n,
      image.n,
      image.Z(),
      gnss.sum / gnss.n,
      gnss.n,
      gnss.Z(),
      imu.sum / imu.n,
      imu.n,
      imu.Z(),
      survey.sum / survey.n,
      survey.n,
      survey.Z(),
      all.sum / all.n,
      all.n,
      all.Z());
  EXPECT_TRUE(image.WithinBound()) << image.Z();
  EXPECT_TRUE(gnss.WithinBound()) << gnss.Z();
  EXPECT_TRUE(imu.WithinBound()) << imu.Z();
  EXPECT_TRUE(survey.WithinBound()) << survey.Z();
  EXPECT_TRUE(all.WithinBound()) << all.Z();
  // Power: a sigma misstated by 2 % or the GNSS shift left out are rejected.
  EXPECT_FALSE(image_wrong_sigma.WithinBound()) << image_wrong_sigma.Z();
  EXPECT_FALSE(gnss_without_shift.WithinBound()) << gnss_without_shift.Z();
}

// With noise switched off, direct georeferencing with the true calibration
// (core's DirectGeoreference, on the simulator's own Image records)
// reproduces the true EO exactly: the simulator inverted the same chain.
TEST(FredrikstadPreset, NoiseFreeDirectGeoreferenceIsExact) {
  SimulationOptions options = FredrikstadPreset().options;
  options.noise.image_sigma_mm = 0.0;
  options.noise.gnss_sigma_m.setZero();
  options.noise.imu_sigma_rad.setZero();
  options.tie_points.enabled = false;
  options.truth.time_offset_s = 0.02;
  options.truth.strip_gnss_drift_sigma_m_per_s = 0.01;
  options.truth.strip_attitude_shift_sigma_rad = MgonToRad(10.0);
  options.truth.lever_arm_correction_m = Eigen::Vector3d(0.02, -0.01, 0.05);
  const SimulatedBlock block = SimulateBlock(options);
  EXPECT_EQ(block.true_calibration.strips.size(), 26u);
  Project project;
  project.nominal_body_from_camera = options.nominal_body_from_camera;
  project.lever_arm = options.lever_arm;
  for (const SimulatedExposure& e : block.exposures) {
    // The image record as a reader fills it: R_n^m at the observed GNSS
    // position, which lies off the true antenna by the shift, the drift and
    // v dt (1.4 m): the attitude differs by < 1e-6 rad, the centre by < 2 um.
    const ExteriorOrientation eo = DirectGeoreference(
        project, block.true_calibration, e.image, e.velocity_m_per_s);
    EXPECT_LT(RotationAngleBetween(eo.mapping_from_camera,
                                   e.true_eo.mapping_from_camera),
              1e-6);
    EXPECT_LT((eo.center_in_mapping - e.true_eo.center_in_mapping).norm(),
              2e-6);
    // With R_n^m at the true antenna the chain is inverted exactly.
    Image exact = e.image;
    exact.gnss_imu.mapping_from_nav = e.true_mapping_from_nav;
    const ExteriorOrientation eo_exact = DirectGeoreference(
        project, block.true_calibration, exact, e.velocity_m_per_s);
    EXPECT_LT(RotationAngleBetween(eo_exact.mapping_from_camera,
                                   e.true_eo.mapping_from_camera),
              1e-12);
    EXPECT_LT((eo_exact.center_in_mapping - e.true_eo.center_in_mapping).norm(),
              1e-8);
  }
  for (const SimulatedMeasurement& m : block.measurements) {
    ASSERT_EQ(m.observed_xy_mm, m.true_xy_mm);
  }
}

}  // namespace
}  // namespace aat

namespace aat {
namespace {

// The Gauss-Markov trajectory errors: per epoch the stated sigma, and
// consecutive exposures of a strip (6.6 s apart at 1:5000) correlated by
// exp(-dt / tau) = 0.98; the white noise alone is uncorrelated (so the
// correlation check can fail).
TEST(FredrikstadPreset, GaussMarkovTrajectoryErrors) {
  auto errors = [](bool markov) {
    SimulationOptions options = FredrikstadPreset().options;
    options.tie_points.enabled = false;
    if (markov) {
      options.noise.gnss_sigma_m.setZero();
      options.noise.imu_sigma_rad.setZero();
      options.noise.gnss_markov_sigma_m = Eigen::Vector3d(0.1, 0.2, 0.3);
      options.noise.gnss_markov_time_s = 300.0;
      options.noise.imu_markov_sigma_rad =
          Eigen::Vector3d::Constant(MgonToRad(5.0));
      options.noise.imu_markov_time_s = 300.0;
    }
    const SimulatedBlock block = SimulateBlock(options);
    std::vector<Eigen::Vector3d> gnss;
    std::vector<Eigen::Vector3d> imu;
    for (const SimulatedExposure& e : block.exposures) {
      gnss.push_back(
          e.image.gnss_imu.position_in_mapping - e.true_antenna_in_mapping -
          GnssOffset(block.true_calibration, e.image, e.velocity_m_per_s));
      Eigen::Vector3d d = e.image.gnss_imu.roll_pitch_yaw_rad -
                          e.true_roll_pitch_yaw_rad -
                          AttitudeOffset(block.true_calibration, e.image);
      for (int i = 0; i < 3; ++i) d[i] = WrapAngle(d[i]);
      imu.push_back(d);
    }
    return std::make_pair(gnss, imu);
  };
  // RMS per axis and the lag-1 correlation within strips.
  auto statistics = [](const std::vector<Eigen::Vector3d>& e,
                       const std::vector<SimulatedExposure>& exposures,
                       Eigen::Vector3d* rms,
                       Eigen::Vector3d* lag1) {
    rms->setZero();
    Eigen::Vector3d cross = Eigen::Vector3d::Zero();
    Eigen::Vector3d square = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < e.size(); ++k) {
      *rms += e[k].cwiseAbs2();
      if (k + 1 < e.size() &&
          exposures[k].image.strip_id == exposures[k + 1].image.strip_id) {
        cross += e[k].cwiseProduct(e[k + 1]);
        square += e[k].cwiseAbs2();
      }
    }
    *rms = (*rms / static_cast<double>(e.size())).cwiseSqrt();
    *lag1 = cross.cwiseQuotient(square);
  };
  const SimulatedBlock block = SimulateBlock(FredrikstadPreset().options);
  const auto [gnss, imu] = errors(true);
  Eigen::Vector3d rms, lag1;
  statistics(gnss, block.exposures, &rms, &lag1);
  const Eigen::Vector3d gnss_sigma(0.1, 0.2, 0.3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(rms[i], 0.7 * gnss_sigma[i]) << i;
    EXPECT_LT(rms[i], 1.3 * gnss_sigma[i]) << i;
    EXPECT_GT(lag1[i], 0.9) << i;
  }
  statistics(imu, block.exposures, &rms, &lag1);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(RadToMgon(rms[i]), 0.7 * 5.0) << i;
    EXPECT_LT(RadToMgon(rms[i]), 1.3 * 5.0) << i;
    EXPECT_GT(lag1[i], 0.9) << i;
  }
  const auto [white_gnss, white_imu] = errors(false);
  statistics(white_gnss, block.exposures, &rms, &lag1);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(lag1[i]), 0.2) << i;
}

// GaussMarkovErrors on four exposures of two flights, given out of time
// order, against the recursion written out with the Gaussians z0, z1, ... of
// a fresh stream: flight 0 at t = 0, tau ln 2 (phi = 1/2) and tau ln 8
// (phi = 1/4 after tau ln 4), then flight 1 started again from the
// stationary state.
TEST(GaussMarkovErrors, RecursionPerFlightInTimeOrder) {
  const double tau = 100.0;
  auto exposure = [](int flight, double t) {
    SimulatedExposure e;
    e.flight_index = flight;
    e.image.time_s = t;
    return e;
  };
  const std::vector<SimulatedExposure> exposures = {
      exposure(0, tau * std::log(2.0)),
      exposure(1, 5.0),
      exposure(0, 0.0),
      exposure(0, tau * std::log(8.0))};
  const Eigen::Vector3d sigma(0.1, 0.2, 0.3);
  SimulationRng rng(11, RandomStream::GNSS_MARKOV);
  const std::vector<Eigen::Vector3d> e =
      GaussMarkovErrors(exposures, sigma, tau, &rng);
  SimulationRng fresh(11, RandomStream::GNSS_MARKOV);
  auto z = [&]() {  // x, y, z in this order
    Eigen::Vector3d v;
    for (int axis = 0; axis < 3; ++axis) v[axis] = fresh.Gaussian();
    return v;
  };
  const Eigen::Vector3d e0 = sigma.cwiseProduct(z());  // t = 0, stationary
  const Eigen::Vector3d e1 =
      0.5 * e0 + std::sqrt(1.0 - 0.25) * sigma.cwiseProduct(z());
  const Eigen::Vector3d e2 =
      0.25 * e1 + std::sqrt(1.0 - 1.0 / 16.0) * sigma.cwiseProduct(z());
  const Eigen::Vector3d f0 = sigma.cwiseProduct(z());  // flight 1 anew
  ASSERT_EQ(e.size(), 4u);
  EXPECT_LT((e[2] - e0).norm(), 1e-12);
  EXPECT_LT((e[0] - e1).norm(), 1e-12);
  EXPECT_LT((e[3] - e2).norm(), 1e-12);
  EXPECT_LT((e[1] - f0).norm(), 1e-12);
  // Twelve Gaussians drawn, no more.
  EXPECT_EQ(rng.Uniform(), fresh.Uniform());

  // Sigma zero: all zero, and the stream untouched.
  SimulationRng untouched(11, RandomStream::IMU_MARKOV);
  for (const Eigen::Vector3d& v :
       GaussMarkovErrors(exposures, Eigen::Vector3d::Zero(), tau, &untouched)) {
    EXPECT_EQ(v, Eigen::Vector3d::Zero());
  }
  SimulationRng first(11, RandomStream::IMU_MARKOV);
  EXPECT_EQ(untouched.Uniform(), first.Uniform());
}

}  // namespace
}  // namespace aat

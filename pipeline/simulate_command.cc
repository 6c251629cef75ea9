// SPDX-License-Identifier: BSD-3-Clause
// `aat simulate`: writes a simulated block with ground truth (issue 3;
// simulation/presets.h, simulation/block_simulator.h; pipeline/
// simulate_project.h). The flags become SimulationOptions here and nowhere
// else.
#include "core/units.h"
#include "pipeline/commands.h"
#include "pipeline/simulate_project.h"
#include "simulation/block_simulator.h"
#include "simulation/presets.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace aat {
namespace {

// Flag values; an empty vector means "keep the preset's value".
struct SimulateFlags {
  std::string preset;
  std::string out_dir;
  uint64_t seed = 1;
  std::vector<std::string> projects;
  std::vector<double> boresight_gon;
  std::vector<double> gnss_shift_m;
  std::vector<double> interior_um;
  std::vector<double> distortion;
  std::vector<double> time_offset_s;
  std::vector<double> lever_arm_m;
  std::vector<double> lever_arm_error_m;
  std::vector<double> strip_gnss_drift_m_per_s;
  std::vector<double> strip_gnss_shift_sigma_m;
  std::vector<double> strip_gnss_drift_sigma_m_per_s;
  std::vector<double> strip_attitude_shift_sigma_mgon;
  std::vector<double> strip_attitude_drift_sigma_mgon_per_s;
  std::vector<double> image_sigma_um;
  std::vector<double> gnss_sigma_m;
  std::vector<double> imu_sigma_mgon;
  std::string trajectory_noise = "white";
  std::vector<double> gnss_markov_m;
  std::vector<double> gnss_markov_time_s;
  std::vector<double> imu_markov_mgon;
  std::vector<double> imu_markov_time_s;
  std::vector<int> tie_points_per_position;
  bool no_tie_points = false;
  bool noise_free = false;
  // Rendered presets.
  int strips = 0;
  int images_per_strip = 0;
  std::vector<int> image_size;
  std::vector<int> jpeg_quality;
  std::vector<double> image_noise_grey;
  std::vector<int> supersampling;
  std::vector<int> render_threads;
  bool no_images = false;
};

Eigen::Vector3d Vec3(const std::vector<double>& v) {
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

// Applies the overrides to the preset's options.
void ApplyFlags(const SimulateFlags& f, SimulationOptions* options) {
  options->seed = f.seed;
  TrueCalibrationOptions& truth = options->truth;
  if (!f.boresight_gon.empty()) {
    truth.boresight_rpy_rad = GonToRad(1.0) * Vec3(f.boresight_gon);
  }
  if (!f.gnss_shift_m.empty()) truth.gnss_shift_m = Vec3(f.gnss_shift_m);
  if (!f.interior_um.empty()) {
    truth.dx0_mm = 1e-3 * f.interior_um[0];
    truth.dy0_mm = 1e-3 * f.interior_um[1];
    truth.dc_mm = 1e-3 * f.interior_um[2];
  }
  if (!f.distortion.empty()) {
    truth.k1 = f.distortion[0];
    truth.k2 = f.distortion[1];
    truth.k3 = f.distortion[2];
    truth.p1 = f.distortion[3];
    truth.p2 = f.distortion[4];
  }
  if (!f.time_offset_s.empty()) truth.time_offset_s = f.time_offset_s[0];
  if (!f.lever_arm_m.empty()) {
    options->lever_arm.offset_m = Vec3(f.lever_arm_m);
    options->lever_arm.frame = LeverArmFrame::BODY;
  }
  if (!f.lever_arm_error_m.empty()) {
    truth.lever_arm_correction_m = Vec3(f.lever_arm_error_m);
  }
  if (!f.strip_gnss_drift_m_per_s.empty()) {
    truth.strip_gnss_drift_m_per_s = Vec3(f.strip_gnss_drift_m_per_s);
  }
  if (!f.strip_gnss_shift_sigma_m.empty()) {
    truth.strip_gnss_shift_sigma_m = f.strip_gnss_shift_sigma_m[0];
  }
  if (!f.strip_gnss_drift_sigma_m_per_s.empty()) {
    truth.strip_gnss_drift_sigma_m_per_s = f.strip_gnss_drift_sigma_m_per_s[0];
  }
  if (!f.strip_attitude_shift_sigma_mgon.empty()) {
    truth.strip_attitude_shift_sigma_rad =
        MgonToRad(f.strip_attitude_shift_sigma_mgon[0]);
  }
  if (!f.strip_attitude_drift_sigma_mgon_per_s.empty()) {
    truth.strip_attitude_drift_sigma_rad_per_s =
        MgonToRad(f.strip_attitude_drift_sigma_mgon_per_s[0]);
  }
  ObservationNoiseOptions& noise = options->noise;
  if (!f.image_sigma_um.empty())
    noise.image_sigma_mm = 1e-3 * f.image_sigma_um[0];
  if (!f.gnss_sigma_m.empty()) noise.gnss_sigma_m = Vec3(f.gnss_sigma_m);
  if (!f.imu_sigma_mgon.empty()) {
    const Eigen::Vector3d mgon = Vec3(f.imu_sigma_mgon);
    noise.imu_sigma_rad = Eigen::Vector3d(
        MgonToRad(mgon.x()), MgonToRad(mgon.y()), MgonToRad(mgon.z()));
  }
  if (f.trajectory_noise == "gauss-markov")
    UseGaussMarkovTrajectoryNoise(options);
  if (!f.gnss_markov_m.empty())
    noise.gnss_markov_sigma_m = Vec3(f.gnss_markov_m);
  if (!f.gnss_markov_time_s.empty())
    noise.gnss_markov_time_s = f.gnss_markov_time_s[0];
  if (!f.imu_markov_mgon.empty()) {
    const Eigen::Vector3d mgon = Vec3(f.imu_markov_mgon);
    noise.imu_markov_sigma_rad = Eigen::Vector3d(
        MgonToRad(mgon.x()), MgonToRad(mgon.y()), MgonToRad(mgon.z()));
  }
  if (!f.imu_markov_time_s.empty())
    noise.imu_markov_time_s = f.imu_markov_time_s[0];
  if (f.noise_free) {
    noise.gnss_markov_sigma_m.setZero();
    noise.imu_markov_sigma_rad.setZero();
    noise.image_sigma_mm = 0.0;
    noise.gnss_sigma_m.setZero();
    noise.imu_sigma_rad.setZero();
    options->ground_points.survey_sigma_m = 0.0;
  }
  if (!f.tie_points_per_position.empty()) {
    options->tie_points.points_per_position = f.tie_points_per_position[0];
  }
  if (f.no_tie_points) options->tie_points.enabled = false;
}

// Applies the image overrides of the rendered presets.
void ApplyImageFlags(const SimulateFlags& f, SimulatedImageOptions* images) {
  if (!f.jpeg_quality.empty()) images->jpeg_quality = f.jpeg_quality[0];
  if (!f.image_noise_grey.empty()) {
    images->render.noise_sigma = f.image_noise_grey[0];
  }
  if (f.noise_free) images->render.noise_sigma = 0.0;
  if (!f.supersampling.empty()) {
    images->render.supersampling = f.supersampling[0];
  }
  if (!f.render_threads.empty()) {
    images->render.num_threads = f.render_threads[0];
  }
  if (f.no_images) images->enabled = false;
}

}  // namespace

void AddSimulateCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "simulate",
      "Simulated block with ground truth: project folders (project.yaml, "
      "GNSS/IMU, ground points, image and tie measurements) plus truth/");
  auto f = std::make_shared<SimulateFlags>();
  cmd->add_option(
         "--preset", f->preset, "Preset: " + JoinNames(SimulationPresetNames()))
      ->required();
  cmd->add_option(
         "--out", f->out_dir, "Output folder (one sub-folder per project)")
      ->required();
  cmd->add_option("--seed", f->seed, "Seed of every random stream (default 1)");
  cmd->add_option("--projects",
                  f->projects,
                  "Write only these projects of the preset (default: all)")
      ->delimiter(',');
  cmd->add_option("--boresight-gon",
                  f->boresight_gon,
                  "True boresight droll dpitch dyaw, gon")
      ->expected(3);
  cmd->add_option("--gnss-shift-m",
                  f->gnss_shift_m,
                  "True GNSS shift X Y Z (mapping frame), m")
      ->expected(3);
  cmd->add_option("--interior-um",
                  f->interior_um,
                  "True interior corrections dx0 dy0 dc, um")
      ->expected(3);
  cmd->add_option("--distortion",
                  f->distortion,
                  "True lens distortion k1 k2 k3 p1 p2 (core/camera.h; the "
                  "certificate has none)")
      ->expected(5);
  cmd->add_option(
         "--time-offset-s", f->time_offset_s, "True GNSS/camera time offset, s")
      ->expected(1);
  cmd->add_option("--lever-arm-m",
                  f->lever_arm_m,
                  "Measured lever arm x y z (body frame), m, written to the "
                  "project")
      ->expected(3);
  cmd->add_option("--lever-arm-error-m",
                  f->lever_arm_error_m,
                  "True lever arm minus the measured one (body frame), m")
      ->expected(3);
  cmd->add_option("--strip-gnss-drift-m-per-s",
                  f->strip_gnss_drift_m_per_s,
                  "GNSS drift X Y Z of every strip, m/s")
      ->expected(3);
  cmd->add_option("--strip-gnss-shift-sigma-m",
                  f->strip_gnss_shift_sigma_m,
                  "Random GNSS shift per strip, sigma per axis, m")
      ->expected(1);
  cmd->add_option("--strip-gnss-drift-sigma-m-per-s",
                  f->strip_gnss_drift_sigma_m_per_s,
                  "Random GNSS drift per strip, sigma per axis, m/s")
      ->expected(1);
  cmd->add_option("--strip-attitude-shift-sigma-mgon",
                  f->strip_attitude_shift_sigma_mgon,
                  "Random attitude shift per strip, sigma per angle, mgon")
      ->expected(1);
  cmd->add_option("--strip-attitude-drift-sigma-mgon-per-s",
                  f->strip_attitude_drift_sigma_mgon_per_s,
                  "Random attitude drift per strip, sigma per angle, mgon/s")
      ->expected(1);
  cmd->add_option("--image-sigma-um",
                  f->image_sigma_um,
                  "Image coordinate noise, um (default 6)")
      ->expected(1);
  cmd->add_option("--gnss-sigma-m",
                  f->gnss_sigma_m,
                  "GNSS noise X Y Z, m (default 0.1 0.1 0.1)")
      ->expected(3);
  cmd->add_option("--imu-sigma-mgon",
                  f->imu_sigma_mgon,
                  "IMU noise roll pitch yaw, mgon (default 5.5 5.5 8.9)")
      ->expected(3);
  cmd->add_option("--trajectory-noise",
                  f->trajectory_noise,
                  "GNSS/IMU noise: white (default; what the adjustment's "
                  "stochastic model assumes) or gauss-markov (the same total "
                  "sigma, most of it a first-order Gauss-Markov process of "
                  "300 s correlation time; simulation/presets.h)")
      ->check(CLI::IsMember({"white", "gauss-markov"}));
  cmd->add_option("--gnss-markov-m",
                  f->gnss_markov_m,
                  "Gauss-Markov GNSS error sigma X Y Z, m (added to the white "
                  "noise)")
      ->expected(3);
  cmd->add_option("--gnss-markov-time-s",
                  f->gnss_markov_time_s,
                  "Correlation time of the GNSS Gauss-Markov error, s")
      ->expected(1);
  cmd->add_option("--imu-markov-mgon",
                  f->imu_markov_mgon,
                  "Gauss-Markov IMU error sigma roll pitch yaw, mgon (added "
                  "to the white noise)")
      ->expected(3);
  cmd->add_option("--imu-markov-time-s",
                  f->imu_markov_time_s,
                  "Correlation time of the IMU Gauss-Markov error, s")
      ->expected(1);
  cmd->add_option("--tie-points-per-position",
                  f->tie_points_per_position,
                  "Tie points per von Gruber position (default 3)")
      ->expected(1);
  cmd->add_flag("--no-tie-points", f->no_tie_points, "Simulate no tie points");
  cmd->add_flag("--noise-free",
                f->noise_free,
                "No observation noise (systematic errors stay; rendered "
                "images without pixel noise)");
  cmd->add_option("--strips",
                  f->strips,
                  "Rendered presets: number of strips (default: the preset's)");
  cmd->add_option("--images-per-strip",
                  f->images_per_strip,
                  "Rendered presets: images per strip (default: the preset's)");
  cmd->add_option("--image-size",
                  f->image_size,
                  "Rendered presets: image width and height, px, at the "
                  "preset's pixel pitch (default: the preset's)")
      ->expected(2);
  cmd->add_option("--jpeg-quality",
                  f->jpeg_quality,
                  "Rendered presets: JPEG quality of the images, 1-100 "
                  "(default 92)")
      ->expected(1);
  cmd->add_option("--image-noise-grey",
                  f->image_noise_grey,
                  "Rendered presets: Gaussian pixel noise, grey levels "
                  "(default 1.5)")
      ->expected(1);
  cmd->add_option("--supersampling",
                  f->supersampling,
                  "Rendered presets: s x s samples per pixel, 1-8 (default 1)")
      ->expected(1);
  cmd->add_option("--render-threads",
                  f->render_threads,
                  "Rendered presets: rendering threads (default: all cores)")
      ->expected(1);
  cmd->add_flag("--no-images",
                f->no_images,
                "Rendered presets: write the project without rendering the "
                "images");
  cmd->callback([f]() {
    RenderedBlockShape shape;
    shape.num_strips = f->strips;
    shape.images_per_strip = f->images_per_strip;
    if (f->image_size.size() == 2) {
      shape.width_px = f->image_size[0];
      shape.height_px = f->image_size[1];
    }
    std::optional<SimulationPreset> preset;
    try {
      preset = MakeSimulationPreset(f->preset, shape);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("aat simulate: ") + e.what());
    }
    if (!preset) {
      throw std::runtime_error("unknown preset '" + f->preset + "' (known: " +
                               JoinNames(SimulationPresetNames()) + ")");
    }
    ApplyFlags(*f, &preset->options);
    ApplyImageFlags(*f, &preset->images);
    WriteSimulatedProjects(
        *preset, f->preset, f->projects, f->out_dir, std::cout);
  });
}

}  // namespace aat

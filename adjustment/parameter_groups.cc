// SPDX-License-Identifier: BSD-3-Clause
// Configuration of the adjustment: the options' checks, the named
// calibration sets (0, 6, 9, auto) and the resolution of `auto` groups from
// what the project observes (bundle_adjuster.h).
#include "adjustment/bundle_adjuster.h"
#include "core/logging.h"

#include <string>
#include <vector>

namespace aat {

BundleAdjustmentOptions::BundleAdjustmentOptions() {
  solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.max_num_iterations = 100;
  solver_options.function_tolerance = 1e-10;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
}

bool BundleAdjustmentOptions::Check() const {
  CHECK_OPTION_GT(tie_point_loss_scale, 0.0);
  CHECK_OPTION_GT(tie_point_rejection_threshold, 0.0);
  if (image_sigma_mm) CHECK_OPTION_GT(*image_sigma_mm, 0.0);
  if (gcp_sigma_xy_m) CHECK_OPTION_GT(*gcp_sigma_xy_m, 0.0);
  if (gcp_sigma_z_m) CHECK_OPTION_GT(*gcp_sigma_z_m, 0.0);
  if (gnss_sigma_m) CHECK_OPTION(gnss_sigma_m->minCoeff() > 0.0);
  if (imu_sigma_rad) CHECK_OPTION(imu_sigma_rad->minCoeff() > 0.0);
  CHECK_OPTION_GT(snooping_threshold, 0.0);
  CHECK_OPTION_GT(tie_point_snooping_threshold, 0.0);
  CHECK_OPTION_GE(max_snooping_iterations, 0);
  CHECK_OPTION_GT(min_redundancy_number, 0.0);
  CHECK_OPTION_LT(min_redundancy_number, 1.0);
  CHECK_OPTION_GT(max_correlation, 0.0);
  CHECK_OPTION_LE(max_correlation, 1.0);
  CHECK_OPTION_GT(rank_tolerance, 0.0);
  CHECK_OPTION_LT(rank_tolerance, 1.0);
  CHECK_OPTION_GT(max_covariance_parameters, 0);
  CHECK_OPTION_GE(max_dense_inverse_parameters, 0);
  CHECK_OPTION_GE(max_variance_component_iterations, 1);
  CHECK_OPTION_GT(boresight_search_step_rad, 0.0);
  CHECK_OPTION_GT(preliminary_function_tolerance, 0.0);
  CHECK_OPTION_LT(preliminary_function_tolerance, 1.0);
  CHECK_OPTION_GE(min_intersection_angle_rad, 0.0);
  CHECK_OPTION_GE(num_threads, 0);
  CHECK_OPTION(solver_options.linear_solver_type == ceres::SPARSE_SCHUR ||
               solver_options.linear_solver_type == ceres::ITERATIVE_SCHUR ||
               solver_options.linear_solver_type == ceres::DENSE_SCHUR ||
               solver_options.linear_solver_type ==
                   ceres::SPARSE_NORMAL_CHOLESKY);
  std::string error;
  CHECK_OPTION(solver_options.IsValid(&error));
  return true;
}

std::optional<BundleAdjustmentConfig>
BundleAdjustmentConfig::FromCalibrationSet(const std::string& name) {
  BundleAdjustmentConfig config;
  if (name == "0") return config;
  if (name == "auto") {
    for (ParameterGroupConfig* group : {&config.boresight,
                                        &config.gnss_shift,
                                        &config.camera_constant,
                                        &config.principal_point,
                                        &config.radial_distortion}) {
      group->mode = ParameterMode::AUTO;
    }
    return config;
  }
  if (name != "6" && name != "9") return std::nullopt;
  config.boresight.mode = ParameterMode::FREE;
  config.gnss_shift.mode = ParameterMode::FREE;
  if (name == "9") {
    config.camera_constant.mode = ParameterMode::FREE;
    config.principal_point.mode = ParameterMode::FREE;
  }
  return config;
}

BundleAdjustmentConfig BundleAdjustmentConfig::ResolveAuto(
    const Project& project, std::vector<std::string>* notes) const {
  BundleAdjustmentConfig config = *this;
  auto decide = [notes](ParameterGroupConfig* group,
                        const char* name,
                        bool free,
                        const std::string& reason) {
    if (group->mode != ParameterMode::AUTO) return;
    group->mode = free ? ParameterMode::FREE : ParameterMode::FIXED;
    if (notes != nullptr) {
      notes->push_back(std::string("auto calibration: ") + name +
                       (free ? " free" : " fixed") + " (" + reason + ")");
    }
  };
  bool has_attitude = false;
  for (const Image& image : project.images)
    has_attitude |= image.gnss_imu.has_attitude;
  int num_control = 0;
  for (const GroundPoint& point : project.ground_points) {
    const bool selected = config.control_points
                              ? config.control_points->count(point.name) > 0
                              : point.role == GroundPointRole::CONTROL;
    if (selected) ++num_control;
  }
  bool nominal = false;
  for (const auto& [id, camera] : project.cameras) nominal |= camera.nominal;
  const bool control = num_control > 0;
  const std::string control_reason =
      control ? std::to_string(num_control) + " control points"
              : "no control points";
  decide(&config.boresight,
         "boresight",
         has_attitude && config.use_imu,
         has_attitude && config.use_imu ? "the images have attitudes"
                                        : "no attitude observations");
  decide(&config.gnss_shift,
         "gnss_shift",
         control,
         control ? control_reason
                 : control_reason + ": the GNSS positions are the datum");
  decide(&config.camera_constant,
         "camera_constant",
         control,
         control
             ? control_reason
             : control_reason + ": c is not separable from the flying height");
  decide(&config.principal_point,
         "principal_point",
         control || nominal,
         control   ? control_reason
         : nominal ? "nominal camera from EXIF"
                   : control_reason + ": not separable from the boresight");
  if (config.radial_distortion.mode == ParameterMode::AUTO && nominal)
    config.num_radial_terms = 2;
  decide(&config.radial_distortion,
         "radial_distortion (k1, k2)",
         nominal,
         nominal ? "nominal camera from EXIF, self-calibrated"
                 : "calibrated camera: held at the certificate");
  // Any other group left AUTO (set by a caller) is held.
  for (ParameterGroupConfig* group : {&config.decentring_distortion,
                                      &config.lever_arm,
                                      &config.time_offset,
                                      &config.strip_gnss_shift,
                                      &config.strip_gnss_drift,
                                      &config.strip_attitude_shift,
                                      &config.strip_attitude_drift,
                                      &config.rolling_shutter}) {
    if (group->mode == ParameterMode::AUTO) group->mode = ParameterMode::FIXED;
  }
  return config;
}

}  // namespace aat

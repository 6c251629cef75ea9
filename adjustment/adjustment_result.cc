// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/adjustment_result.h"

#include "adjustment/adjustment_state.h"
#include "adjustment/initial_values.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace aat {
namespace internal {

namespace {

// Blocks of the inverse of the normal matrix, scaled (sigma0^2 where the
// options say so); none when there was no analysis.
class CovarianceBlocks {
 public:
  CovarianceBlocks(const NormalAnalysis* analysis, double scale)
      : analysis_(analysis != nullptr && analysis->ok ? analysis : nullptr),
        scale_(scale) {}
  bool available() const { return analysis_ != nullptr; }
  double scale() const { return scale_; }
  bool Has(const double* block) const {
    return available() && analysis_->column_of_block.count(block) > 0;
  }
  // The (block_a, block_b) block over the blocks' tangent spaces.
  std::optional<Eigen::MatrixXd> Block(const double* block_a,
                                       const double* block_b) const {
    if (!available()) return std::nullopt;
    const auto a = analysis_->column_of_block.find(block_a);
    const auto b = analysis_->column_of_block.find(block_b);
    if (a == analysis_->column_of_block.end() ||
        b == analysis_->column_of_block.end()) {
      return std::nullopt;
    }
    const ColumnBlock& ca = analysis_->columns[a->second];
    const ColumnBlock& cb = analysis_->columns[b->second];
    return Eigen::MatrixXd(
        scale_ * analysis_->q.Block(ca.offset, ca.size, cb.offset, cb.size));
  }

 private:
  const NormalAnalysis* analysis_;
  double scale_;
};

bool StripsEstimated(const BundleAdjustmentConfig& config) {
  return config.strip_gnss_shift.IsEstimated() ||
         config.strip_gnss_drift.IsEstimated() ||
         config.strip_attitude_shift.IsEstimated() ||
         config.strip_attitude_drift.IsEstimated();
}

// Counts, redundancy and sigma0.
void CountObservations(AdjustmentState* state, const NormalAnalysis* analysis) {
  int num_residuals = 0;
  for (const Observation& obs : state->observations) {
    if (obs.pass.residual_block == nullptr) continue;
    if (obs.group == ObservationGroup::PRIOR) {
      for (int i = 0; i < obs.prior_weight.size(); ++i) {
        if (obs.prior_weight[i] > 0.0) ++num_residuals;
      }
    } else {
      num_residuals += obs.size;
    }
  }
  int num_parameters = 0;
  std::vector<double*> blocks;
  state->problem->GetParameterBlocks(&blocks);
  for (double* block : blocks) {
    if (!state->problem->IsParameterBlockConstant(block)) {
      num_parameters += state->problem->ParameterBlockTangentSize(block);
    }
  }
  state->summary.num_residuals = num_residuals;
  state->summary.num_parameters = num_parameters;
  state->summary.redundancy = num_residuals - num_parameters;
  state->summary.sum_of_redundancy_numbers = 0.0;
  if (analysis != nullptr && analysis->ok) {
    for (const Observation& obs : state->observations) {
      if (obs.pass.residual_block == nullptr || !obs.pass.has_redundancy)
        continue;
      const int n = obs.group == ObservationGroup::PRIOR
                        ? static_cast<int>(obs.prior_weight.size())
                        : std::min(obs.size, 3);
      for (int i = 0; i < n && i < 3; ++i) {
        if (obs.group == ObservationGroup::PRIOR && !(obs.prior_weight[i] > 0))
          continue;
        state->summary.sum_of_redundancy_numbers += obs.pass.redundancy[i];
      }
    }
  }
  state->summary.sigma0 =
      state->summary.redundancy > 0
          ? std::sqrt(2.0 * state->last_final_cost / state->summary.redundancy)
          : 0.0;
  state->summary.sigma0_um =
      state->summary.sigma0 * state->summary.image_sigma_um;
  state->summary.num_tie_points = 0;
  state->summary.num_control_points = 0;
  for (const PointBlock& point : state->points) {
    if (!point.active) continue;
    if (point.kind == AdjustedPointKind::CONTROL) {
      ++state->summary.num_control_points;
    } else {
      ++state->summary.num_tie_points;
    }
  }
}

// Residual statistics per group; sigma0 in image space.
void ResidualStatistics(AdjustmentState* state) {
  // Residual statistics per group.
  const ObservationGroup kGroups[] = {ObservationGroup::TIE_IMAGE,
                                      ObservationGroup::CONTROL_IMAGE,
                                      ObservationGroup::GCP,
                                      ObservationGroup::GNSS,
                                      ObservationGroup::IMU,
                                      ObservationGroup::PRIOR};
  for (ObservationGroup group : kGroups) {
    ResidualGroupStatistics stats;
    stats.group = group;
    const int n = group == ObservationGroup::TIE_IMAGE ||
                          group == ObservationGroup::CONTROL_IMAGE
                      ? 2
                      : 3;
    stats.rms = Eigen::VectorXd::Zero(n);
    double sum_normalized = 0.0;
    double sum_weighted = 0.0;  // v'Pv of the components with redundancy
    int count_components = 0;
    bool any = false;
    for (const Observation& obs : state->observations) {
      if (obs.group != group) continue;
      any = true;
      if (obs.pass.residual_block == nullptr) continue;
      ++stats.num_observations;
      for (int i = 0; i < std::min(obs.size, n); ++i) {
        double v = obs.pass.whitened[i];
        sum_normalized += v * v;
        ++count_components;
        if (obs.pass.has_redundancy) {
          stats.redundancy += obs.pass.redundancy[i];
          sum_weighted += v * v;
        }
        if (group == ObservationGroup::PRIOR) {
          stats.rms[i] += v * v;
          continue;
        }
        v *= obs.pass.sigma[i];
        if (n == 2) v *= 1e3;  // mm -> um
        if (group == ObservationGroup::IMU) v = RadToMgon(v);
        stats.rms[i] += v * v;
      }
    }
    if (!any) continue;
    for (const RejectedObservation& r : state->summary.rejected) {
      if (r.group == group) ++stats.num_rejected;
    }
    if (stats.num_observations > 0) {
      stats.rms = (stats.rms / stats.num_observations).cwiseSqrt();
      stats.rms_normalized = std::sqrt(sum_normalized / count_components);
    }
    if (stats.redundancy > 0.5)
      stats.sigma0 = std::sqrt(sum_weighted / stats.redundancy);
    stats.unit = n == 2                             ? "um"
                 : group == ObservationGroup::IMU   ? "mgon"
                 : group == ObservationGroup::PRIOR ? "sigma"
                                                    : "m";
    state->summary.groups.push_back(stats);
  }
  // sigma0 in image space: the a-posteriori sigma of a tie image coordinate,
  // the tie group's sigma0 times the tie sigma it was weighted with (the
  // stated image sigma, or its variance-component estimate); without tie
  // redundancy, sigma0 times the image sigma.
  for (const ResidualGroupStatistics& g : state->summary.groups) {
    if (g.group == ObservationGroup::TIE_IMAGE && g.sigma0 > 0)
      state->summary.sigma0_um = g.sigma0 * state->summary.tie_sigma_um;
  }
}

// Tie-point residuals in pixels; GNSS and IMU residuals per image.
void ImageResiduals(AdjustmentState* state) {
  // Tie-point residuals in pixels.
  double sum_px2 = 0.0;
  int num_px = 0;
  for (const Observation& obs : state->observations) {
    if (obs.group != ObservationGroup::TIE_IMAGE ||
        obs.pass.residual_block == nullptr) {
      continue;
    }
    const double pitch_mm = state->cameras[state->images[obs.image].camera]
                                .certificate.pixel_pitch_mm;
    for (int i = 0; i < 2; ++i) {
      const double v_px = obs.pass.whitened[i] * obs.pass.sigma[i] / pitch_mm;
      sum_px2 += v_px * v_px;
      ++num_px;
    }
  }
  state->summary.tie_rms_px = num_px > 0 ? std::sqrt(sum_px2 / num_px) : 0.0;

  // GNSS and IMU residuals per image (v = whitened residual times sigma).
  std::map<ImageId, ImageGnssImuResiduals> per_image;
  for (const Observation& obs : state->observations) {
    if ((obs.group != ObservationGroup::GNSS &&
         obs.group != ObservationGroup::IMU) ||
        obs.image < 0) {
      continue;
    }
    const Image& image = *state->images[obs.image].image;
    ImageGnssImuResiduals& r = per_image[image.image_id];
    r.image_id = image.image_id;
    r.image = image.name;
    r.strip_id = image.strip_id;
    if (obs.pass.residual_block == nullptr) continue;
    const Eigen::Vector3d v = obs.pass.whitened.cwiseProduct(obs.pass.sigma);
    if (obs.group == ObservationGroup::GNSS) {
      r.gnss_m = v;
      if (obs.pass.has_redundancy) r.gnss_normalized = obs.pass.normalized;
    } else {
      r.imu_rad = v;
      if (obs.pass.has_redundancy) r.imu_normalized = obs.pass.normalized;
    }
  }
  state->summary.image_residuals.clear();
  for (const auto& [id, r] : per_image)
    state->summary.image_residuals.push_back(r);
}

// A calibration parameter: its estimate, the block it lives in and its
// Jacobian row over the block's tangent (no block: held).
struct CalEntry {
  CalibrationParameterEstimate estimate;
  const double* block = nullptr;
  Eigen::VectorXd jacobian;  // over the block's tangent
};

// Calibration parameters: (name, unit, value, a priori, block, component,
// jacobian row over the block's tangent).
std::vector<CalEntry> CalibrationEntries(const AdjustmentState& state) {
  std::vector<CalEntry> entries;
  const Eigen::Matrix3d mounting = RotationFromEigenQuaternion(state.mounting);
  const Eigen::Matrix3d nominal = state.project.nominal_body_from_camera;
  const Eigen::Vector3d boresight = BoresightFromMounting(nominal, mounting);
  const Eigen::Matrix3d boresight_jacobian =
      AngleJacobian(RotationManifoldOf(state.problem.get(), state.mounting),
                    state.mounting,
                    [&nominal](const Eigen::Matrix3d& r) {
                      return BoresightFromMounting(nominal, r);
                    });
  auto add_entry = [&](const std::string& name,
                       const std::string& unit,
                       double value,
                       double a_priori,
                       const double* block,
                       const Eigen::VectorXd& jacobian) {
    CalEntry entry;
    entry.estimate.name = name;
    entry.estimate.unit = unit;
    entry.estimate.value = value;
    entry.estimate.a_priori = a_priori;
    entry.block = block;
    entry.jacobian = jacobian;
    entries.push_back(entry);
  };
  auto unit_row = [](int size, int index) {
    Eigen::VectorXd row = Eigen::VectorXd::Zero(size);
    row[index] = 1.0;
    return row;
  };
  const SystemCalibration& prior = state.project.calibration;
  for (int i = 0; i < 3; ++i) {
    add_entry(std::string("boresight_") + kRpy[i],
              "rad",
              boresight[i],
              prior.boresight_rpy_rad[i],
              state.mounting,
              boresight_jacobian.row(i).transpose());
  }
  for (int i = 0; i < 3; ++i) {
    add_entry(std::string("gnss_shift_") + kXyz[i],
              "m",
              state.gnss_shift[i],
              prior.gnss_shift_m[i],
              state.gnss_shift,
              unit_row(3, i));
  }
  for (int i = 0; i < 3; ++i) {
    add_entry(std::string("lever_arm_") + kXyz[i],
              "m",
              state.lever_arm[i],
              prior.lever_arm_correction_m[i],
              state.lever_arm,
              unit_row(3, i));
  }
  add_entry("time_offset",
            "s",
            state.time_offset[0],
            prior.time_offset_s,
            state.time_offset,
            unit_row(1, 0));
  for (const CameraBlock& camera : state.cameras) {
    int tangent = 0;
    const int tangent_size =
        kNumCameraParams - static_cast<int>(camera.constant_indices.size());
    const Eigen::Matrix<double, kNumCameraParams, 1> prior_correction =
        prior.InteriorCorrection(camera.id);
    for (int i = 0; i < kNumCameraParams; ++i) {
      std::string name = CameraParamName(i);
      if (i <= kParamY0) name = "d" + name;
      const bool fixed = std::binary_search(
          camera.constant_indices.begin(), camera.constant_indices.end(), i);
      const std::string unit = i <= kParamY0 ? "mm" : "";
      add_entry(name + camera.suffix,
                unit,
                camera.params[i] - camera.certificate.Params()[i],
                prior_correction[i],
                fixed ? nullptr : camera.params,
                fixed ? Eigen::VectorXd() : unit_row(tangent_size, tangent));
      if (!fixed) ++tangent;
    }
  }
  if (StripsEstimated(state.config)) {
    for (const StripBlock& strip : state.strips) {
      const std::string s = "strip" + std::to_string(strip.id) + ".";
      for (int i = 0; i < 3; ++i) {
        add_entry(s + "gnss_shift_" + kXyz[i],
                  "m",
                  strip.gnss_shift[i],
                  strip.a_priori.gnss_shift_m[i],
                  strip.gnss_shift,
                  unit_row(3, i));
        add_entry(s + "gnss_drift_" + kXyz[i],
                  "m/s",
                  strip.gnss_drift[i],
                  strip.a_priori.gnss_drift_m_per_s[i],
                  strip.gnss_drift,
                  unit_row(3, i));
        add_entry(s + "attitude_shift_" + kRpy[i],
                  "rad",
                  strip.attitude_shift[i],
                  strip.a_priori.attitude_shift_rad[i],
                  strip.attitude_shift,
                  unit_row(3, i));
        add_entry(s + "attitude_drift_" + kRpy[i],
                  "rad/s",
                  strip.attitude_drift[i],
                  strip.a_priori.attitude_drift_rad_per_s[i],
                  strip.attitude_drift,
                  unit_row(3, i));
      }
    }
  }
  return entries;
}

// summary.calibration with the sigma and the correlations of the estimated
// parameters; |rho| above options.max_correlation is a degeneracy.
void CalibrationCovariance(AdjustmentState* state,
                           std::vector<CalEntry> entries,
                           const CovarianceBlocks& q) {
  // Covariance of the estimated entries.
  std::vector<int> estimated;
  for (size_t k = 0; k < entries.size(); ++k) {
    if (entries[k].block != nullptr && q.Has(entries[k].block)) {
      estimated.push_back(static_cast<int>(k));
    }
  }
  const int ne = static_cast<int>(estimated.size());
  Eigen::MatrixXd cal_cov = Eigen::MatrixXd::Zero(ne, ne);
  for (int a = 0; a < ne; ++a) {
    for (int b = 0; b < ne; ++b) {
      const CalEntry& ea = entries[estimated[a]];
      const CalEntry& eb = entries[estimated[b]];
      const auto qab = q.Block(ea.block, eb.block);
      cal_cov(a, b) = ea.jacobian.dot(*qab * eb.jacobian);
    }
  }
  state->summary.calibration.clear();
  for (CalEntry& entry : entries)
    state->summary.calibration.push_back(entry.estimate);
  state->summary.calibration_correlation_names.clear();
  state->summary.calibration_correlation = Eigen::MatrixXd::Identity(ne, ne);
  for (int a = 0; a < ne; ++a) {
    state->summary.calibration[estimated[a]].sigma =
        std::sqrt(std::max(0.0, cal_cov(a, a)));
    state->summary.calibration_correlation_names.push_back(
        entries[estimated[a]].estimate.name);
  }
  for (int a = 0; a < ne; ++a) {
    for (int b = 0; b < ne; ++b) {
      const double denom = std::sqrt(cal_cov(a, a) * cal_cov(b, b));
      state->summary.calibration_correlation(a, b) =
          denom > 0 ? cal_cov(a, b) / denom : (a == b ? 1.0 : 0.0);
    }
  }
  for (int a = 0; a < ne; ++a) {
    for (int b = a + 1; b < ne; ++b) {
      const double rho = state->summary.calibration_correlation(a, b);
      if (std::abs(rho) > state->options.max_correlation) {
        state->Degenerate(
            state->summary.calibration_correlation_names[a] + " vs " +
            state->summary.calibration_correlation_names[b] +
            ": rho = " + FormatDouble(rho, 3) + " (not separable)");
      }
    }
  }
}

// The adjusted calibration and cameras.
void AdjustedCalibration(const AdjustmentState& state,
                         BundleAdjustmentResult* result) {
  result->calibration = state.project.calibration;
  result->calibration.boresight_rpy_rad =
      BoresightFromMounting(state.project.nominal_body_from_camera,
                            RotationFromEigenQuaternion(state.mounting));
  for (int i = 0; i < 3; ++i) {
    result->calibration.gnss_shift_m[i] = state.gnss_shift[i];
    result->calibration.lever_arm_correction_m[i] = state.lever_arm[i];
  }
  result->calibration.time_offset_s = state.time_offset[0];
  result->cameras.clear();
  for (const CameraBlock& camera : state.cameras) {
    Eigen::Matrix<double, kNumCameraParams, 1> params;
    for (int i = 0; i < kNumCameraParams; ++i) params[i] = camera.params[i];
    Camera adjusted = camera.certificate;
    adjusted.SetParams(params);
    result->cameras[camera.id] = adjusted;
    const Eigen::Matrix<double, kNumCameraParams, 1> correction =
        params - camera.certificate.Params();
    if (correction.cwiseAbs().maxCoeff() > 0.0 ||
        result->calibration.interior_corrections.count(camera.id)) {
      result->calibration.interior_corrections[camera.id] = correction;
    }
  }
  if (StripsEstimated(state.config)) {
    for (const StripBlock& strip : state.strips) {
      StripSystematics& s = result->calibration.strips[strip.id];
      s.t0_s = strip.t0_s;
      s.gnss_shift_m = Eigen::Map<const Eigen::Vector3d>(strip.gnss_shift);
      s.gnss_drift_m_per_s =
          Eigen::Map<const Eigen::Vector3d>(strip.gnss_drift);
      s.attitude_shift_rad =
          Eigen::Map<const Eigen::Vector3d>(strip.attitude_shift);
      s.attitude_drift_rad_per_s =
          Eigen::Map<const Eigen::Vector3d>(strip.attitude_drift);
    }
  }
}

// The adjusted images with their sigma; notes on the rolling shutter and
// warnings on weakly tied images.
void AdjustedImages(AdjustmentState* state,
                    const CovarianceBlocks& q,
                    BundleAdjustmentResult* result) {
  std::vector<int> image_points(state->images.size(), 0);
  for (const Observation& obs : state->observations) {
    if ((obs.group == ObservationGroup::TIE_IMAGE ||
         obs.group == ObservationGroup::CONTROL_IMAGE) &&
        obs.pass.residual_block != nullptr) {
      ++image_points[obs.image];
    }
  }
  std::vector<std::string> weak_images;
  result->images.clear();
  for (const ImageBlock& image : state->images) {
    AdjustedImage adjusted;
    adjusted.num_image_points = image_points[&image - state->images.data()];
    if (adjusted.num_image_points < kMinImagePointsForOrientation)
      weak_images.push_back(image.image->name);
    adjusted.image_id = image.image->image_id;
    adjusted.eo.center_in_mapping =
        Eigen::Map<const Eigen::Vector3d>(image.center);
    adjusted.eo.mapping_from_camera =
        RotationFromEigenQuaternion(image.rotation);
    const auto qc = q.Block(image.center, image.center);
    const auto qr = q.Block(image.rotation, image.rotation);
    if (qc && qr) {
      const Eigen::Matrix3d jr = AngleJacobian(
          RotationManifoldOf(state->problem.get(), image.rotation),
          image.rotation,
          [](const Eigen::Matrix3d& r) { return OpkFromRotation(r); });
      const Eigen::Matrix3d opk_cov =
          jr * Eigen::Matrix3d(*qr) * jr.transpose();
      Eigen::Matrix<double, 6, 1> sigma;
      for (int i = 0; i < 3; ++i) {
        sigma[i] = std::sqrt(std::max(0.0, (*qc)(i, i)));
        sigma[3 + i] = std::sqrt(std::max(0.0, opk_cov(i, i)));
      }
      adjusted.sigma = sigma;
    } else if (image.constant && q.available()) {
      adjusted.sigma = Eigen::Matrix<double, 6, 1>::Zero();
    }
    if (state->ReadoutOf(image) > 0.0) {
      adjusted.shutter_rate_rad_s =
          Eigen::Map<const Eigen::Vector3d>(image.rate);
      state->summary.shutter_rates_rad_s[image.image->name] =
          *adjusted.shutter_rate_rad_s;
    }
    result->images.push_back(adjusted);
  }
  if (!state->summary.shutter_rates_rad_s.empty()) {
    // One line on the rolling shutter: the rates the images needed.
    double sum2 = 0.0, largest = 0.0, readout = 0.0;
    std::string largest_name;
    for (const auto& [name, rate] : state->summary.shutter_rates_rad_s) {
      sum2 += rate.squaredNorm();
      if (rate.norm() >= largest) {
        largest = rate.norm();
        largest_name = name;
      }
    }
    for (const CameraBlock& camera : state->cameras)
      readout = std::max(readout, camera.certificate.rolling_shutter_readout_s);
    const double n =
        static_cast<double>(state->summary.shutter_rates_rad_s.size());
    std::ostringstream note;
    note << "rolling shutter: readout " << FormatDouble(readout * 1e3, 1)
         << " ms, " << state->summary.shutter_rates_rad_s.size()
         << " images, angular rate during the readout "
         << (state->config.rolling_shutter.IsEstimated() ? "estimated"
                                                         : "held at 0")
         << ": RMS " << FormatDouble(RadToDeg(std::sqrt(sum2 / n)), 1)
         << " deg/s, largest " << FormatDouble(RadToDeg(largest), 1)
         << " deg/s (" << largest_name << ")";
    state->summary.notes.push_back(note.str());
  }
  if (!weak_images.empty()) {
    std::string names;
    for (size_t i = 0; i < weak_images.size() && i < 5; ++i)
      names += (i ? ", " : "") + weak_images[i];
    if (weak_images.size() > 5) names += ", ...";
    state->summary.warnings.push_back(
        std::to_string(weak_images.size()) + " of " +
        std::to_string(state->images.size()) + " images have fewer than " +
        std::to_string(kMinImagePointsForOrientation) +
        " image points in the adjustment (" + names +
        "): not tied into the block, their orientation rests on GNSS/IMU "
        "alone");
    LOG(WARNING) << "adjustment: " << state->summary.warnings.back();
  }
}

// The adjusted points and the check-point predictions.
void AdjustedPoints(AdjustmentState* state,
                    const CovarianceBlocks& q,
                    BundleAdjustmentResult* result) {
  result->points.clear();
  for (size_t p = 0; p < state->points.size(); ++p) {
    const PointBlock& point = state->points[p];
    if (!point.active) continue;
    AdjustedPoint adjusted;
    adjusted.kind = point.kind;
    adjusted.point_id = point.id;
    adjusted.name = point.name;
    adjusted.position_in_mapping = Eigen::Map<const Eigen::Vector3d>(point.xyz);
    adjusted.num_rays = point.num_rays;
    if (p < state->point_covariance_valid.size() &&
        state->point_covariance_valid[p]) {
      adjusted.covariance = q.scale() * state->point_covariances[p];
    }
    result->points.push_back(adjusted);
  }
  // Check points: intersected with the final parameters (the analysis
  // intersected them already when it ran).
  if (!q.available()) IntersectCheckPoints(state);
  result->check_points.clear();
  for (const CheckPointBlock& check : state->check_points) {
    if (!check.intersected) continue;
    CheckPointPrediction prediction;
    prediction.point_id = check.ground->point_id;
    prediction.name = check.ground->name;
    prediction.position_in_mapping = check.xyz;
    prediction.num_rays = static_cast<int>(check.rays.size());
    if (q.available() && check.covariance_valid)
      prediction.covariance = q.scale() * check.covariance;
    result->check_points.push_back(prediction);
  }
}

}  // namespace

void Finish(AdjustmentState* state,
            const NormalAnalysis* analysis,
            BundleAdjustmentResult* result) {
  CountObservations(state, analysis);
  ResidualStatistics(state);
  ImageResiduals(state);
  // Scale of the covariance.
  const double scale =
      state->options.scale_covariance_by_sigma0 && state->summary.sigma0 > 0
          ? state->summary.sigma0 * state->summary.sigma0
          : 1.0;
  const CovarianceBlocks q(analysis, scale);
  state->summary.covariance_computed = q.available();
  CalibrationCovariance(state, CalibrationEntries(*state), q);
  if (result == nullptr) return;
  AdjustedCalibration(*state, result);
  AdjustedImages(state, q, result);
  AdjustedPoints(state, q, result);
}

}  // namespace internal

std::string TiePointLabel(PointId id) { return "tie " + std::to_string(id); }

std::set<std::pair<std::string, std::string>>
BundleAdjustmentSummary::RejectedImageObservations(bool with_control) const {
  std::set<std::pair<std::string, std::string>> out;
  for (const RejectedObservation& r : rejected) {
    if (r.group == ObservationGroup::TIE_IMAGE ||
        (with_control && r.group == ObservationGroup::CONTROL_IMAGE)) {
      out.insert({r.image, r.point});
    }
  }
  return out;
}

std::string BundleAdjustmentSummary::BriefReport() const {
  using internal::FormatDouble;
  std::ostringstream s;
  s << "Bundle adjustment: " << (success ? "success" : "FAILURE");
  if (!message.empty()) s << " (" << message << ")";
  s << "\n  images " << num_images << ", tie points " << num_tie_points
    << ", control points " << num_control_points << ", dropped points "
    << num_dropped_points << "\n  observations " << num_residuals
    << ", parameters " << num_parameters << ", redundancy " << redundancy
    << "\n  sigma0 " << FormatDouble(sigma0_um, 2) << " um ("
    << FormatDouble(sigma0, 3) << " x " << FormatDouble(image_sigma_um, 2)
    << " um), tie-point RMS " << FormatDouble(tie_rms_px, 3)
    << " px\n  tie sigma " << FormatDouble(tie_sigma_um, 2) << " um"
    << (num_variance_component_iterations > 0
            ? " (variance component, " +
                  std::to_string(num_variance_component_iterations) +
                  " iterations)"
            : std::string());
  if (gnss_sigma_factor != 1.0 || imu_sigma_factor != 1.0) {
    s << "\n  GNSS sigma x " << FormatDouble(gnss_sigma_factor, 2)
      << ", IMU sigma x " << FormatDouble(imu_sigma_factor, 2)
      << " (variance components of the priors)";
  }
  s << "\n  passes " << num_passes << ", iterations " << num_iterations
    << ", solve " << FormatDouble(solve_time_s, 2) << " s, covariance "
    << FormatDouble(covariance_time_s, 2) << " s, total "
    << FormatDouble(total_time_s, 2) << " s\n";
  for (const ResidualGroupStatistics& g : groups) {
    s << "  residuals " << ObservationGroupName(g.group) << ": "
      << g.num_observations << " obs, " << g.num_rejected << " rejected, RMS";
    for (int i = 0; i < g.rms.size(); ++i)
      s << " " << FormatDouble(g.rms[i], 4);
    s << " " << g.unit << " (normalised " << FormatDouble(g.rms_normalized, 3)
      << ")\n";
  }
  // The image with the largest GNSS residual, and the largest IMU one.
  const ImageGnssImuResiduals *worst_gnss = nullptr, *worst_imu = nullptr;
  for (const ImageGnssImuResiduals& r : image_residuals) {
    if (r.gnss_m && (worst_gnss == nullptr ||
                     r.gnss_m->norm() > worst_gnss->gnss_m->norm())) {
      worst_gnss = &r;
    }
    if (r.imu_rad && (worst_imu == nullptr ||
                      r.imu_rad->norm() > worst_imu->imu_rad->norm())) {
      worst_imu = &r;
    }
  }
  if (worst_gnss != nullptr) {
    s << "  largest GNSS residual: " << worst_gnss->image << " "
      << FormatDouble(worst_gnss->gnss_m->x(), 3) << " "
      << FormatDouble(worst_gnss->gnss_m->y(), 3) << " "
      << FormatDouble(worst_gnss->gnss_m->z(), 3) << " m (|v| "
      << FormatDouble(worst_gnss->gnss_m->norm(), 3) << " m)\n";
  }
  if (worst_imu != nullptr) {
    s << "  largest IMU residual: " << worst_imu->image << " "
      << FormatDouble(RadToMgon(worst_imu->imu_rad->x()), 1) << " "
      << FormatDouble(RadToMgon(worst_imu->imu_rad->y()), 1) << " "
      << FormatDouble(RadToMgon(worst_imu->imu_rad->z()), 1) << " mgon\n";
  }
  for (const std::string& note : notes) s << "  " << note << "\n";
  for (const CalibrationParameterEstimate& c : calibration) {
    if (c.sigma <= 0.0) continue;
    double value = c.value, sigma = c.sigma;
    std::string unit = c.unit;
    if (unit == "rad") {
      value = RadToGon(value);
      sigma = RadToMgon(sigma);
      s << "  " << c.name << " = " << FormatDouble(value, 5) << " gon +- "
        << FormatDouble(sigma, 2) << " mgon\n";
      continue;
    }
    if (unit == "mm") {
      s << "  " << c.name << " = " << FormatDouble(value * 1e3, 2) << " um +- "
        << FormatDouble(sigma * 1e3, 2) << " um\n";
      continue;
    }
    s << "  " << c.name << " = " << value << " " << unit << " +- " << sigma
      << " " << unit << "\n";
  }
  // DESIGN.md section 3: a time offset is nearly indistinguishable from a
  // principal-point shift in flight direction; show their correlation.
  const auto index_of = [&](const std::string& name) {
    for (size_t i = 0; i < calibration_correlation_names.size(); ++i) {
      if (calibration_correlation_names[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  const int dt = index_of("time_offset");
  if (dt >= 0) {
    for (const char* pp : {"dx0", "dy0"}) {
      const int k = index_of(pp);
      if (k >= 0) {
        s << "  correlation time_offset vs " << pp << ": "
          << FormatDouble(calibration_correlation(dt, k), 3) << "\n";
      }
    }
  }
  for (const std::string& d : degeneracies) s << "  DEGENERACY: " << d << "\n";
  for (const std::string& w : warnings) {
    if (std::find(degeneracies.begin(), degeneracies.end(), w) ==
        degeneracies.end()) {
      s << "  warning: " << w << "\n";
    }
  }
  s << "  rejected observations: " << rejected.size() << "\n";
  for (const RejectedObservation& r : rejected) {
    if (r.group == ObservationGroup::TIE_IMAGE) continue;
    s << "    " << ObservationGroupName(r.group) << " " << r.image << " "
      << r.point << " component " << r.component
      << ": w = " << FormatDouble(r.normalized_residual, 2)
      << ", r = " << FormatDouble(r.redundancy_number, 3) << " (" << r.stage
      << ")\n";
  }
  return s.str();
}

namespace internal {}  // namespace internal
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/plausibility.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <locale>
#include <set>
#include <sstream>
#include <utility>

namespace aat {
namespace {

// A number with at most three significant digits, classic locale, never in
// exponent notation, trailing zeros dropped (200, 16, 5.01, 0.0312, 5).
std::string Short(double value) {
  const double a = std::abs(value);
  int decimals = 0;
  if (a < 1e-12) {
    decimals = 0;
  } else if (a < 1.0) {
    decimals =
        std::min(9, 2 + static_cast<int>(std::ceil(-std::log10(a) - 1e-12)));
  } else if (a < 10.0) {
    decimals = 2;
  } else if (a < 100.0) {
    decimals = 1;
  }
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(decimals) << value;
  std::string out = s.str();
  if (out.find('.') != std::string::npos) {
    out.erase(out.find_last_not_of('0') + 1);
    if (out.back() == '.') out.pop_back();
  }
  return out == "-0" ? "0" : out;
}

std::string Percent(double share) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(0) << 100.0 * share << " %";
  return s.str();
}

std::string Angle(double value_rad, AngleUnit unit) {
  return Short(FromRadians(value_rad, unit)) + " " + AngleUnitName(unit);
}

// "a, b, c, ... (n in all)": the first `max_named` entries.
std::string NameList(const std::vector<std::string>& entries, int max_named) {
  std::string out;
  const size_t n = std::min(entries.size(), static_cast<size_t>(max_named));
  for (size_t i = 0; i < n; ++i) out += (i ? ", " : "") + entries[i];
  if (entries.size() > n) {
    out += ", ... (" + std::to_string(entries.size()) + " in all)";
  }
  return out;
}

const char* const kComponentNames[2][3] = {{"X", "Y", "Z"},
                                           {"roll", "pitch", "yaw"}};

// One image's GNSS or IMU observation judged against the adjusted block.
struct ObservationMisfit {
  std::string image;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();           // predicted - observed
  Eigen::Vector3d normalized = Eigen::Vector3d::Zero();  // v / sigma
  bool rejected = false;
};

const ResidualGroupStatistics* FindGroup(const BundleAdjustmentSummary& s,
                                         ObservationGroup group) {
  for (const ResidualGroupStatistics& g : s.groups) {
    if (g.group == group) return &g;
  }
  return nullptr;
}

void Add(std::vector<PlausibilityWarning>* warnings,
         const std::string& code,
         PlausibilitySeverity severity,
         const std::string& message,
         std::vector<std::string> items = {}) {
  PlausibilityWarning w;
  w.code = code;
  w.severity = severity;
  w.message = message;
  w.items = std::move(items);
  warnings->push_back(w);
}

// The GNSS and IMU observations judged, each with its misfit.
struct GnssImuMisfits {
  std::vector<ObservationMisfit> gnss, imu;
};

// GNSS and IMU residuals against the adjusted block, from the observation
// equations of adjustment/cost_functors.h with the adjusted calibration:
//   GNSS: v = X0 + R_c^m d_c + shift(s, t) - v_traj dt - X_obs
//   IMU:  v = wrap(T[R_m^n R_c^m R_b^c] + att_shift(s, t) - rpy_obs)
// for every image whose observation entered the adjustment, rejected or
// not (summary.image_residuals lists exactly those images).
GnssImuMisfits ComputeGnssImuMisfits(const Project& project,
                                     const BundleAdjustmentSummary& summary,
                                     const BundleAdjustmentResult& result) {
  const bool have_gnss = FindGroup(summary, ObservationGroup::GNSS) != nullptr;
  const bool have_imu = FindGroup(summary, ObservationGroup::IMU) != nullptr;
  std::map<ImageId, const ImageGnssImuResiduals*> reported;
  for (const ImageGnssImuResiduals& r : summary.image_residuals)
    reported[r.image_id] = &r;
  const SystemCalibration& calibration = result.calibration;
  const Eigen::Matrix3d body_from_camera =
      BodyFromCameraOf(project, calibration);
  const Eigen::Vector3d lever_in_camera = LeverArmInCamera(
      project.lever_arm, calibration.lever_arm_correction_m, body_from_camera);
  const std::map<ImageId, Eigen::Vector3d> velocities =
      EstimateVelocities(project);
  GnssImuMisfits misfits;
  for (const AdjustedImage& adjusted : result.images) {
    const auto rep = reported.find(adjusted.image_id);
    if (rep == reported.end()) continue;
    const Image& image = project.images.at(adjusted.image_id - 1);
    const GnssImuObservation& g = image.gnss_imu;
    const ExteriorOrientation& eo = adjusted.eo;
    if (have_gnss && g.has_position) {
      const auto vel = velocities.find(image.image_id);
      ObservationMisfit m;
      m.image = image.name;
      m.v = eo.center_in_mapping + eo.mapping_from_camera * lever_in_camera +
            GnssOffset(calibration,
                       image,
                       vel != velocities.end() ? vel->second
                                               : Eigen::Vector3d::Zero()) -
            g.position_in_mapping;
      m.normalized = m.v.cwiseQuotient(
          summary.gnss_sigma_factor *
          g.position_sigma_m.value_or(project.stochastic.gnss_sigma_m));
      m.rejected = !rep->second->gnss_m.has_value();
      misfits.gnss.push_back(m);
    }
    if (have_imu && g.has_attitude) {
      ObservationMisfit m;
      m.image = image.name;
      const Eigen::Vector3d rpy =
          RollPitchYawFromCamera(
              g.mapping_from_nav, eo.mapping_from_camera, body_from_camera) +
          AttitudeOffset(calibration, image);
      for (int i = 0; i < 3; ++i)
        m.v[i] = WrapAngle(rpy[i] - g.roll_pitch_yaw_rad[i]);
      m.normalized = m.v.cwiseQuotient(
          summary.imu_sigma_factor *
          g.attitude_sigma_rad.value_or(project.stochastic.imu_sigma_rad));
      m.rejected = !rep->second->imu_rad.has_value();
      misfits.imu.push_back(m);
    }
  }
  return misfits;
}

// gnss_residuals or imu_residuals (`angles`): the misfits beyond
// max_normalized_residual, worst first.
void CheckResiduals(const std::vector<ObservationMisfit>& misfits,
                    bool angles,
                    const std::string& code,
                    const std::string& what,
                    AngleUnit unit,
                    const PlausibilityOptions& options,
                    std::vector<PlausibilityWarning>* warnings) {
  std::vector<std::pair<double, const ObservationMisfit*>> bad;
  for (const ObservationMisfit& m : misfits) {
    const double worst = m.normalized.cwiseAbs().maxCoeff();
    if (worst > options.max_normalized_residual) bad.emplace_back(worst, &m);
  }
  if (bad.empty()) return;
  std::stable_sort(bad.begin(), bad.end(), [](const auto& a, const auto& b) {
    return a.first > b.first;
  });
  std::vector<std::string> items, entries;
  for (const auto& [worst, m] : bad) {
    int c = 0;
    m->normalized.cwiseAbs().maxCoeff(&c);
    items.push_back(m->image);
    entries.push_back(
        m->image + " " + kComponentNames[angles ? 1 : 0][c] + " " +
        (angles ? Angle(m->v[c], unit) : Short(m->v[c]) + " m") + " (" +
        Short(worst) + " sigma" + (m->rejected ? ", rejected" : "") + ")");
  }
  Add(warnings,
      code,
      PlausibilitySeverity::WARNING,
      what + " of " + std::to_string(bad.size()) + " of " +
          std::to_string(misfits.size()) +
          " images disagree with the adjusted block by more than " +
          Short(options.max_normalized_residual) +
          " sigma: " + NameList(entries, options.max_named_items),
      items);
}

// rotation_vs_prior. The prior's mounting is the a-priori one: R_prior =
// R_n^m R_b^n R_c^b(a priori), so the prior under the adjusted mounting is
// R_prior R_c^b(a priori)^T R_c^b(adjusted).
void CheckAttitudesVsPrior(
    const Project& project,
    const BundleAdjustmentResult& result,
    const std::map<ImageId, ExteriorOrientation>& prior_orientations,
    const PlausibilityOptions& options,
    std::vector<PlausibilityWarning>* warnings) {
  const Eigen::Matrix3d mounting_change =
      BodyFromCameraOf(project, project.calibration).transpose() *
      BodyFromCameraOf(project, result.calibration);
  std::vector<std::pair<double, std::string>> bad;
  int compared = 0;
  for (const AdjustedImage& adjusted : result.images) {
    const auto prior = prior_orientations.find(adjusted.image_id);
    if (prior == prior_orientations.end()) continue;
    const Image& image = project.images.at(adjusted.image_id - 1);
    if (!image.gnss_imu.has_attitude) continue;
    ++compared;
    const double angle = RotationAngleBetween(
        prior->second.mapping_from_camera * mounting_change,
        adjusted.eo.mapping_from_camera);
    if (angle > options.max_rotation_vs_prior_rad)
      bad.emplace_back(angle, image.name);
  }
  if (bad.empty()) return;
  std::stable_sort(bad.begin(), bad.end(), [](const auto& a, const auto& b) {
    return a.first > b.first;
  });
  const AngleUnit unit = project.angle_unit;
  std::vector<std::string> items, entries;
  for (const auto& [angle, name] : bad) {
    items.push_back(name);
    entries.push_back(name + " " + Angle(angle, unit));
  }
  Add(warnings,
      "rotation_vs_prior",
      PlausibilitySeverity::WARNING,
      "adjusted attitudes of " + std::to_string(bad.size()) + " of " +
          std::to_string(compared) +
          " images differ from the GNSS/IMU prior by more than " +
          Angle(options.max_rotation_vs_prior_rad, unit) + ": " +
          NameList(entries, options.max_named_items),
      items);
}

// sigma0_group of the stated GNSS/IMU sigmas re-estimated by the adjustment
// (estimate_gnss_imu_sigmas): the factor plays the part of the group's
// sigma0 against the stated sigma (its sigma0 is then ~1 by construction).
// A NOTE: the adjustment weighted the group by its actual scatter.
void CheckSigmaFactors(const BundleAdjustmentSummary& summary,
                       const PlausibilityOptions& options,
                       std::vector<PlausibilityWarning>* warnings) {
  for (const auto& [factor, name] :
       {std::pair{summary.gnss_sigma_factor, "gnss"},
        std::pair{summary.imu_sigma_factor, "imu"}}) {
    if (factor > options.max_group_sigma0 || factor < options.min_group_sigma0)
      Add(warnings,
          "sigma0_group",
          PlausibilitySeverity::NOTE,
          std::string("the ") + name + " sigma was re-estimated as " +
              Short(factor) + " x the stated one (variance component): " +
              "the stated sigma is " +
              (factor > 1.0 ? "too optimistic" : "too pessimistic"));
  }
}

// sigma0_group of the groups' a-posteriori sigma0.
void CheckGroupSigma0(const BundleAdjustmentSummary& summary,
                      const PlausibilityOptions& options,
                      std::vector<PlausibilityWarning>* warnings) {
  for (const ResidualGroupStatistics& g : summary.groups) {
    if (g.group == ObservationGroup::PRIOR || g.sigma0 <= 0.0 ||
        g.redundancy < options.min_group_redundancy) {
      continue;
    }
    const std::string head = std::string("sigma0 of the ") +
                             ObservationGroupName(g.group) + " group is " +
                             Short(g.sigma0) + " (redundancy " +
                             Short(g.redundancy) + ")";
    if (g.sigma0 > options.max_group_sigma0) {
      Add(warnings,
          "sigma0_group",
          PlausibilitySeverity::WARNING,
          head + ", above " + Short(options.max_group_sigma0) +
              ": its observations are worse than their stated sigma and "
              "over-weighted");
    } else if (g.sigma0 < options.min_group_sigma0) {
      Add(warnings,
          "sigma0_group",
          PlausibilitySeverity::NOTE,
          head + ", below " + Short(options.min_group_sigma0) +
              ": its stated sigma is too pessimistic (under-weighted, "
              "predicted precision too pessimistic)");
    }
  }
}

// The largest share of a group's observations that may be rejected, and
// what the message calls them.
struct RejectionLimit {
  double share = 0.0;
  const char* what = "";
};

// The group's limit; std::nullopt for the calibration priors (no blunders
// are looked for there).
std::optional<RejectionLimit> RejectionLimitOf(
    ObservationGroup group, const PlausibilityOptions& options) {
  switch (group) {
    case ObservationGroup::TIE_IMAGE:
      return RejectionLimit{options.max_rejected_share_tie,
                            "tie-point image observations"};
    case ObservationGroup::GNSS:
      return RejectionLimit{options.max_rejected_share_gnss, "GNSS positions"};
    case ObservationGroup::IMU:
      return RejectionLimit{options.max_rejected_share_imu, "IMU attitudes"};
    case ObservationGroup::GCP:
      return RejectionLimit{options.max_rejected_share_control,
                            "control point coordinates"};
    case ObservationGroup::CONTROL_IMAGE:
      return RejectionLimit{options.max_rejected_share_control,
                            "control point image observations"};
    case ObservationGroup::PRIOR:
      break;
  }
  return std::nullopt;
}

// rejected_share; GNSS and IMU name their images.
void CheckRejectedShares(const BundleAdjustmentSummary& summary,
                         const PlausibilityOptions& options,
                         std::vector<PlausibilityWarning>* warnings) {
  for (const ResidualGroupStatistics& g : summary.groups) {
    const std::optional<RejectionLimit> limit =
        RejectionLimitOf(g.group, options);
    if (!limit) continue;
    const int total = g.num_observations + g.num_rejected;
    if (total == 0) continue;
    const double share = static_cast<double>(g.num_rejected) / total;
    if (share <= limit->share) continue;
    std::vector<std::string> items;
    std::string detail;
    if (g.group == ObservationGroup::GNSS || g.group == ObservationGroup::IMU) {
      for (const RejectedObservation& r : summary.rejected) {
        if (r.group == g.group) items.push_back(r.image);
      }
      detail = ": " + NameList(items, options.max_named_items);
    }
    Add(warnings,
        "rejected_share",
        PlausibilitySeverity::WARNING,
        std::to_string(g.num_rejected) + " of " + std::to_string(total) + " " +
            limit->what + " (" + Percent(share) + ", limit " +
            Percent(limit->share) + ") were rejected as blunders" + detail,
        items);
  }
}

// dropped_points.
void CheckDroppedPoints(const BundleAdjustmentSummary& summary,
                        const PlausibilityOptions& options,
                        std::vector<PlausibilityWarning>* warnings) {
  const int total = summary.num_tie_points + summary.num_dropped_points;
  const double share =
      total > 0 ? static_cast<double>(summary.num_dropped_points) / total : 0.0;
  if (share > options.max_dropped_share) {
    Add(warnings,
        "dropped_points",
        PlausibilitySeverity::WARNING,
        std::to_string(summary.num_dropped_points) + " of " +
            std::to_string(total) + " tie points (" + Percent(share) +
            ", limit " + Percent(options.max_dropped_share) +
            ") were dropped without two usable rays");
  }
}

// two_ray_points.
void CheckTwoRayPoints(const BundleAdjustmentResult& result,
                       const PlausibilityOptions& options,
                       std::vector<PlausibilityWarning>* warnings) {
  int num_ties = 0, num_two_ray = 0;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind != AdjustedPointKind::TIE || p.num_rays < 2) continue;
    ++num_ties;
    if (p.num_rays == 2) ++num_two_ray;
  }
  if (num_ties < std::max(1, options.min_tie_points)) return;
  const double share = static_cast<double>(num_two_ray) / num_ties;
  if (share > options.max_two_ray_share) {
    Add(warnings,
        "two_ray_points",
        PlausibilitySeverity::WARNING,
        std::to_string(num_two_ray) + " of " + std::to_string(num_ties) +
            " tie points (" + Percent(share) + ", limit " +
            Percent(options.max_two_ray_share) +
            ") have two rays only: a mismatch along the epipolar line "
            "is not detectable and the block's multi-image connections "
            "are weak");
  }
}

// The cell (0..8, row by row from the top left) of a 3 x 3 grid over the
// format of `camera` that holds the image point `xy_mm`; points outside the
// format count to the nearest cell.
// Per image, the bit mask of the 3 x 3 grid cells (Camera::RegionOf) its
// adjusted tie
// and control points occupy; observations rejected as blunders do not count.
std::map<ImageId, int> OccupiedCells(
    const Project& project,
    const std::vector<ImageMeasurement>& tie_measurements,
    const BundleAdjustmentSummary& summary,
    const BundleAdjustmentResult& result) {
  const std::set<std::pair<std::string, std::string>> rejected =
      summary.RejectedImageObservations(true);
  std::set<PointId> ties, controls;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind == AdjustedPointKind::TIE) ties.insert(p.point_id);
    if (p.kind == AdjustedPointKind::CONTROL) controls.insert(p.point_id);
  }
  std::map<PointId, std::string> ground_names;
  for (const GroundPoint& p : project.ground_points)
    ground_names[p.point_id] = p.name;
  std::map<ImageId, int> cells;
  auto occupy = [&](const ImageMeasurement& m) {
    const Image& image = project.images.at(m.image_id - 1);
    const auto cam = result.cameras.find(image.camera_id);
    const Camera& camera =
        cam != result.cameras.end() ? cam->second : project.CameraOf(image);
    cells[m.image_id] |= 1 << camera.RegionOf(m.xy_mm, 3);
  };
  for (const ImageMeasurement& m : tie_measurements) {
    if (!ties.count(m.point_id)) continue;
    const std::string& name = project.images.at(m.image_id - 1).name;
    if (rejected.count({name, TiePointLabel(m.point_id)})) continue;
    occupy(m);
  }
  for (const ImageMeasurement& m : project.measurements) {
    if (!controls.count(m.point_id)) continue;
    const std::string& name = project.images.at(m.image_id - 1).name;
    if (rejected.count({name, ground_names[m.point_id]})) continue;
    occupy(m);
  }
  return cells;
}

// weak_image: few image points, or points in few cells of a 3 x 3 grid.
void CheckWeakImages(const Project& project,
                     const std::vector<ImageMeasurement>& tie_measurements,
                     const BundleAdjustmentSummary& summary,
                     const BundleAdjustmentResult& result,
                     const PlausibilityOptions& options,
                     std::vector<PlausibilityWarning>* warnings) {
  std::map<ImageId, int> cells =
      OccupiedCells(project, tie_measurements, summary, result);
  std::vector<std::string> items, entries;
  for (const AdjustedImage& adjusted : result.images) {
    const std::string& name = project.images.at(adjusted.image_id - 1).name;
    int num_cells = 0;
    for (int mask = cells[adjusted.image_id]; mask != 0; mask >>= 1)
      num_cells += mask & 1;
    std::vector<std::string> reasons;
    if (adjusted.num_image_points < options.min_image_points)
      reasons.push_back(
          std::to_string(adjusted.num_image_points) +
          (adjusted.num_image_points == 1 ? " image point" : " image points"));
    if (num_cells < options.min_grid_cells)
      reasons.push_back("points in " + std::to_string(num_cells) +
                        " of 9 cells");
    if (reasons.empty()) continue;
    items.push_back(name);
    std::string entry = name + " (" + reasons[0];
    for (size_t i = 1; i < reasons.size(); ++i) entry += ", " + reasons[i];
    entries.push_back(entry + ")");
  }
  if (items.empty()) return;
  Add(warnings,
      "weak_image",
      PlausibilitySeverity::WARNING,
      std::to_string(items.size()) + " of " +
          std::to_string(result.images.size()) +
          " images are weakly tied into the block (fewer than " +
          std::to_string(options.min_image_points) +
          " image points or points in fewer than " +
          std::to_string(options.min_grid_cells) +
          " of 3 x 3 cells): " + NameList(entries, options.max_named_items),
      items);
}

// single_ray_points: control and check points with a single ray.
void CheckSingleRayPoints(const Project& project,
                          const BundleAdjustmentResult& result,
                          const PlausibilityOptions& options,
                          std::vector<PlausibilityWarning>* warnings) {
  std::set<ImageId> in_block;
  for (const AdjustedImage& image : result.images)
    in_block.insert(image.image_id);
  std::map<PointId, int> check_rays;
  for (const ImageMeasurement& m : project.measurements) {
    if (in_block.count(m.image_id)) ++check_rays[m.point_id];
  }
  std::vector<std::string> items, entries;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind == AdjustedPointKind::CONTROL && p.num_rays == 1) {
      items.push_back(p.name);
      entries.push_back(p.name + " (control)");
    }
  }
  for (const GroundPoint& p : project.ground_points) {
    if (p.role == GroundPointRole::CHECK && check_rays[p.point_id] == 1) {
      items.push_back(p.name);
      entries.push_back(p.name + " (check)");
    }
  }
  if (items.empty()) return;
  Add(warnings,
      "single_ray_points",
      PlausibilitySeverity::WARNING,
      std::to_string(items.size()) +
          (items.size() == 1 ? " ground point is" : " ground points are") +
          " measured in one image only (a control "
          "point's measurement cannot be checked, a check point cannot "
          "be intersected): " +
          NameList(entries, options.max_named_items),
      items);
}

}  // namespace

const char* PlausibilitySeverityName(PlausibilitySeverity severity) {
  return severity == PlausibilitySeverity::NOTE ? "note" : "warning";
}

std::optional<PlausibilitySeverity> ParsePlausibilitySeverity(
    const std::string& name) {
  if (name == "note") return PlausibilitySeverity::NOTE;
  if (name == "warning") return PlausibilitySeverity::WARNING;
  return std::nullopt;
}

bool PlausibilityOptions::Check() const {
  CHECK_OPTION_GT(max_normalized_residual, 0.0);
  CHECK_OPTION_GT(max_group_sigma0, 1.0);
  CHECK_OPTION_LT(min_group_sigma0, 1.0);
  CHECK_OPTION_GT(min_group_sigma0, 0.0);
  CHECK_OPTION_GE(min_group_redundancy, 1.0);
  CHECK_OPTION_GT(max_rotation_vs_prior_rad, 0.0);
  for (double share : {max_rejected_share_tie,
                       max_rejected_share_gnss,
                       max_rejected_share_imu,
                       max_rejected_share_control,
                       max_dropped_share,
                       max_two_ray_share}) {
    CHECK_OPTION_GT(share, 0.0);
    CHECK_OPTION_LE(share, 1.0);
  }
  CHECK_OPTION_GE(min_tie_points, 0);
  CHECK_OPTION_GE(min_image_points, 1);
  CHECK_OPTION_GE(min_grid_cells, 1);
  CHECK_OPTION_LE(min_grid_cells, 9);
  CHECK_OPTION_GE(max_named_items, 1);
  return true;
}

std::vector<PlausibilityWarning> CheckPlausibility(
    const Project& project,
    const std::vector<ImageMeasurement>& tie_measurements,
    const BundleAdjustmentSummary& summary,
    const BundleAdjustmentResult& result,
    const std::map<ImageId, ExteriorOrientation>& prior_orientations,
    const PlausibilityOptions& options) {
  THROW_CHECK(options.Check());
  std::vector<PlausibilityWarning> warnings;
  if (result.images.empty()) return warnings;
  // In the order of the list in the header.
  const GnssImuMisfits misfits =
      ComputeGnssImuMisfits(project, summary, result);
  CheckResiduals(misfits.gnss,
                 false,
                 "gnss_residuals",
                 "GNSS positions",
                 project.angle_unit,
                 options,
                 &warnings);
  CheckResiduals(misfits.imu,
                 true,
                 "imu_residuals",
                 "IMU attitudes",
                 project.angle_unit,
                 options,
                 &warnings);
  CheckAttitudesVsPrior(
      project, result, prior_orientations, options, &warnings);
  CheckSigmaFactors(summary, options, &warnings);
  CheckGroupSigma0(summary, options, &warnings);
  CheckRejectedShares(summary, options, &warnings);
  CheckDroppedPoints(summary, options, &warnings);
  CheckTwoRayPoints(result, options, &warnings);
  CheckWeakImages(
      project, tie_measurements, summary, result, options, &warnings);
  CheckSingleRayPoints(project, result, options, &warnings);
  return warnings;
}

std::optional<std::string> StrictPlausibilityFailure(
    const std::vector<PlausibilityWarning>& warnings) {
  std::vector<std::string> codes;
  int n = 0;
  for (const PlausibilityWarning& w : warnings) {
    if (w.severity != PlausibilitySeverity::WARNING) continue;
    ++n;
    if (std::find(codes.begin(), codes.end(), w.code) == codes.end())
      codes.push_back(w.code);
  }
  if (n == 0) return std::nullopt;
  std::string list;
  for (const std::string& c : codes) list += (list.empty() ? "" : ", ") + c;
  return "plausibility (--strict): " + std::to_string(n) +
         (n == 1 ? " warning: " : " warnings: ") + list;
}

}  // namespace aat

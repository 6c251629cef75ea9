// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/precision_against_truth.h"

#include "core/camera.h"
#include "core/rotation.h"
#include "core/units.h"

#include <cmath>
#include <cstdlib>

namespace aat {
namespace {

const char* const kXyz[3] = {"x", "y", "z"};
const char* const kRpy[3] = {"roll", "pitch", "yaw"};

bool IsAngle(const std::string& name) {
  return name.rfind("boresight_", 0) == 0 ||
         name.find(".attitude_shift_") != std::string::npos;
}

// Strip id and the rest of "strip<S>.<rest>"; false for other names.
bool ParseStripName(const std::string& name,
                    StripId* strip,
                    std::string* rest) {
  if (name.rfind("strip", 0) != 0) return false;
  const size_t dot = name.find('.');
  if (dot == std::string::npos || dot == 5) return false;
  char* end = nullptr;
  const long id = std::strtol(name.c_str() + 5, &end, 10);
  if (end != name.c_str() + dot) return false;
  *strip = static_cast<StripId>(id);
  *rest = name.substr(dot + 1);
  return true;
}

// Index of `name` among prefix + {x,y,z} or prefix + {roll,pitch,yaw}.
int ComponentOf(const std::string& name,
                const std::string& prefix,
                const char* const axes[3]) {
  for (int i = 0; i < 3; ++i) {
    if (name == prefix + axes[i]) return i;
  }
  return -1;
}

}  // namespace

void NormalisedErrors::Append(const NormalisedErrors& other) {
  for (int i = 0; i < 3; ++i) {
    position[i].insert(
        position[i].end(), other.position[i].begin(), other.position[i].end());
    angle[i].insert(
        angle[i].end(), other.angle[i].begin(), other.angle[i].end());
  }
  for (const auto& [name, z] : other.calibration) {
    std::vector<double>& mine = calibration[name];
    mine.insert(mine.end(), z.begin(), z.end());
  }
}

bool TrueCalibrationValue(const SystemCalibration& truth,
                          const std::string& name,
                          double* value) {
  int i = -1;
  if ((i = ComponentOf(name, "boresight_", kRpy)) >= 0) {
    *value = truth.boresight_rpy_rad[i];
    return true;
  }
  if ((i = ComponentOf(name, "gnss_shift_", kXyz)) >= 0) {
    *value = truth.gnss_shift_m[i];
    return true;
  }
  if ((i = ComponentOf(name, "lever_arm_", kXyz)) >= 0) {
    *value = truth.lever_arm_correction_m[i];
    return true;
  }
  if (name == "time_offset") {
    *value = truth.time_offset_s;
    return true;
  }
  StripId strip = kInvalidStripId;
  std::string rest;
  if (ParseStripName(name, &strip, &rest)) {
    const auto it = truth.strips.find(strip);
    const StripSystematics s =
        it == truth.strips.end() ? StripSystematics() : it->second;
    if ((i = ComponentOf(rest, "gnss_shift_", kXyz)) >= 0) {
      *value = s.gnss_shift_m[i];
    } else if ((i = ComponentOf(rest, "gnss_drift_", kXyz)) >= 0) {
      *value = s.gnss_drift_m_per_s[i];
    } else if ((i = ComponentOf(rest, "attitude_shift_", kRpy)) >= 0) {
      *value = s.attitude_shift_rad[i];
    } else if ((i = ComponentOf(rest, "attitude_drift_", kRpy)) >= 0) {
      *value = s.attitude_drift_rad_per_s[i];
    } else {
      return false;
    }
    return true;
  }
  // Interior: "dc", "dx0", "dy0", "k1" ... "p2", optionally "[camera_id]".
  std::string base = name;
  CameraId camera_id = 1;
  const size_t bracket = name.find('[');
  if (bracket != std::string::npos && name.back() == ']') {
    base = name.substr(0, bracket);
    camera_id = static_cast<CameraId>(
        std::strtol(name.c_str() + bracket + 1, nullptr, 10));
  }
  for (int k = 0; k < kNumCameraParams; ++k) {
    std::string param = CameraParamName(k);
    if (k <= kParamY0) param = "d" + param;
    if (base == param) {
      *value = truth.InteriorCorrection(camera_id)[k];
      return true;
    }
  }
  return false;
}

NormalisedErrors NormalisedErrorsAgainstTruth(
    const BundleAdjustmentResult& result,
    const BundleAdjustmentSummary& summary,
    const std::map<ImageId, ExteriorOrientation>& true_eo,
    const SystemCalibration& true_calibration) {
  NormalisedErrors errors;
  for (const AdjustedImage& image : result.images) {
    const auto truth = true_eo.find(image.image_id);
    if (truth == true_eo.end() || !image.sigma) continue;
    const Eigen::Matrix<double, 6, 1>& sigma = *image.sigma;
    const Eigen::Vector3d dx =
        image.eo.center_in_mapping - truth->second.center_in_mapping;
    const Eigen::Vector3d opk = OpkFromRotation(image.eo.mapping_from_camera);
    const Eigen::Vector3d opk_true =
        OpkFromRotation(truth->second.mapping_from_camera);
    for (int i = 0; i < 3; ++i) {
      if (sigma[i] > 0) errors.position[i].push_back(dx[i] / sigma[i]);
      if (sigma[3 + i] > 0) {
        errors.angle[i].push_back(WrapAngle(opk[i] - opk_true[i]) /
                                  sigma[3 + i]);
      }
    }
  }
  for (const CalibrationParameterEstimate& c : summary.calibration) {
    if (!(c.sigma > 0)) continue;
    double truth = 0.0;
    if (!TrueCalibrationValue(true_calibration, c.name, &truth)) continue;
    // A strip shift refers to the strip's t0: move the true shift to the
    // adjustment's t0 with the true drift.
    StripId strip = kInvalidStripId;
    std::string rest;
    if (ParseStripName(c.name, &strip, &rest)) {
      const int gnss = ComponentOf(rest, "gnss_shift_", kXyz);
      const int attitude = ComponentOf(rest, "attitude_shift_", kRpy);
      const auto t = true_calibration.strips.find(strip);
      const auto e = result.calibration.strips.find(strip);
      if ((gnss >= 0 || attitude >= 0) && t != true_calibration.strips.end() &&
          e != result.calibration.strips.end()) {
        const double dt = e->second.t0_s - t->second.t0_s;
        truth += gnss >= 0 ? dt * t->second.gnss_drift_m_per_s[gnss]
                           : dt * t->second.attitude_drift_rad_per_s[attitude];
      }
    }
    double diff = c.value - truth;
    if (IsAngle(c.name)) diff = WrapAngle(diff);
    errors.calibration[c.name].push_back(diff / c.sigma);
  }
  return errors;
}

NormalisedErrorStatistics StatisticsOf(const std::vector<double>& z) {
  NormalisedErrorStatistics s;
  s.count = static_cast<int>(z.size());
  if (z.empty()) return s;
  int within = 0;
  for (double v : z) {
    s.mean += v;
    s.rms += v * v;
    if (std::abs(v) <= 2.0) ++within;
  }
  s.mean /= s.count;
  s.rms = std::sqrt(s.rms / s.count);
  s.share_within_2 = static_cast<double>(within) / s.count;
  return s;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/calibration_groups.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <vector>

namespace aat {
namespace {

ParameterGroupConfig ParseGroup(const YAML::Node& node,
                                const std::string& where) {
  ParameterGroupConfig group;
  std::string mode;
  if (node.IsScalar()) {
    mode = node.as<std::string>();
  } else if (node.IsMap()) {
    for (const auto& entry : node) {
      const std::string k = entry.first.as<std::string>();
      if (k == "mode") {
        mode = entry.second.as<std::string>();
      } else if (k == "sigma") {
        if (entry.second.IsSequence()) {
          group.sigma = entry.second.as<std::vector<double>>();
        } else {
          group.sigma = {entry.second.as<double>()};
        }
      } else {
        throw std::invalid_argument(where + ": unknown key '" + k + "'");
      }
    }
  }
  if (mode == "free") {
    group.mode = ParameterMode::FREE;
  } else if (mode == "fixed") {
    group.mode = ParameterMode::FIXED;
  } else if (mode == "prior") {
    group.mode = ParameterMode::PRIOR;
  } else {
    throw std::invalid_argument(where + ": '" + mode +
                                "', expected free, fixed or prior");
  }
  return group;
}

}  // namespace

BundleAdjustmentConfig CalibrationConfig(const std::string& calibration) {
  if (auto named = BundleAdjustmentConfig::FromCalibrationSet(calibration)) {
    return *named;
  }
  if (!std::filesystem::is_regular_file(calibration)) {
    throw std::invalid_argument("--calibration: '" + calibration +
                                "' is neither 0, 6, 9, auto nor a file");
  }
  const std::string file = "--calibration " + calibration;
  try {
    const YAML::Node root = YAML::LoadFile(calibration);
    if (!root.IsMap()) throw std::invalid_argument(file + ": not a YAML map");
    BundleAdjustmentConfig config;
    if (root["set"]) {
      const std::string set = root["set"].as<std::string>();
      const auto base = BundleAdjustmentConfig::FromCalibrationSet(set);
      if (!base) {
        throw std::invalid_argument(file + ": set: unknown set '" + set +
                                    "' (0, 6, 9 or auto)");
      }
      config = *base;
    }
    const std::map<std::string, ParameterGroupConfig*> groups = {
        {"boresight", &config.boresight},
        {"gnss_shift", &config.gnss_shift},
        {"lever_arm", &config.lever_arm},
        {"time_offset", &config.time_offset},
        {"camera_constant", &config.camera_constant},
        {"principal_point", &config.principal_point},
        {"radial_distortion", &config.radial_distortion},
        {"decentring_distortion", &config.decentring_distortion},
        {"strip_gnss_shift", &config.strip_gnss_shift},
        {"strip_gnss_drift", &config.strip_gnss_drift},
        {"strip_attitude_shift", &config.strip_attitude_shift},
        {"strip_attitude_drift", &config.strip_attitude_drift},
        {"rolling_shutter", &config.rolling_shutter}};
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>();
      if (key == "set") continue;
      if (key == "use_gnss") {
        config.use_gnss = entry.second.as<bool>();
      } else if (key == "use_imu") {
        config.use_imu = entry.second.as<bool>();
      } else if (const auto it = groups.find(key); it != groups.end()) {
        *it->second = ParseGroup(entry.second, file + ": " + key);
      } else {
        throw std::invalid_argument(file + ": unknown key '" + key + "'");
      }
    }
    return config;
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(file + ": " + e.what());
  }
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// project.yaml itself (docs/project-file.md): the first of the readers that
// LoadProject (io/project_reader.cc) composes. It fills the Project's own
// fields (CRS, angle unit, paths, cameras, mounting, lever arm, stochastic
// model, strip options) and returns what the readers of the named files
// need besides: the CRS converter, the parsed document for errors at its
// lines, and which parts of the model the file gave (so that EXIF defaults
// do not replace them).

#include "core/geodesy.h"
#include "core/scene.h"
#include "io/yaml_utils.h"

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <memory>
#include <optional>
#include <string>

namespace aat {

struct ProjectYaml {
  explicit ProjectYaml(const std::string& path) : yaml(path) {}

  YamlReader yaml;  // errors at project.yaml's lines
  YAML::Node root;
  std::unique_ptr<CrsTransformer> crs;    // the project CRS; null for `local`
  std::optional<Eigen::Vector3d> origin;  // `origin`, lat/lon deg, h m
  std::string calibration_path;           // `calibration`, resolved
  std::string geo_path;                   // `geo`, resolved; "" when not given
  bool geo_disabled = false;              // `geo: none`
  // The first camera of `cameras` (images without a camera column get it).
  CameraId first_camera_id = kInvalidCameraId;
  bool mounting_given = false;
  // stochastic_model.gnss_sigma_m / imu_sigma_* / image_sigma_um given.
  bool gnss_sigma_given = false;
  bool imu_sigma_given = false;
  bool image_sigma_given = false;
};

// Parses `yaml_path` into `project` (whose `path` and `base_dir` are set
// here): every key is checked, every named file must exist, paths are
// resolved against the file's folder. Throws InputError naming
// project.yaml, the line and the field.
ProjectYaml ReadProjectYaml(const std::string& yaml_path, Project* project);

// `check_points: [name, ...]`: ground points held out of every adjustment
// as independent check points, whatever their file says (a gcp_list.txt
// has no role column). InputError for a name that is no ground point.
void ApplyCheckPoints(const ProjectYaml& settings, Project* project);

}  // namespace aat

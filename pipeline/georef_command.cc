// SPDX-License-Identifier: BSD-3-Clause
// `aat georef`: direct georeferencing of every image from GNSS/IMU and a
// system calibration.
#include "pipeline/commands.h"
#include "pipeline/stage_commands.h"

#include <iostream>
#include <memory>
#include <string>

namespace aat {

void AddGeorefCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "georef",
      "Direct georeferencing: orientation table of every image from GNSS/IMU "
      "and the system calibration");
  auto project_path = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto calibration_path = std::make_shared<std::string>();
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--out", *out_dir, "Output folder")->required();
  cmd->add_option("--calibration",
                  *calibration_path,
                  "Calibration YAML (default: the project's calibration)");
  cmd->callback([=]() {
    RunGeoref({*project_path, *out_dir, *calibration_path}, std::cout);
  });
}

}  // namespace aat

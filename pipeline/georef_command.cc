// SPDX-License-Identifier: BSD-3-Clause
// `aat georef`: direct georeferencing of every image from GNSS/IMU and a
// system calibration.
#include "core/sensor_orientation.h"
#include "io/project_io.h"
#include "pipeline/commands.h"

#include <filesystem>
#include <iostream>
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
    const Project project = LoadProject(*project_path);
    const SystemCalibration calibration =
        calibration_path->empty()
            ? project.calibration
            : ReadCalibrationYaml(*calibration_path, project);
    const auto velocities = EstimateVelocities(project);
    std::vector<OrientationRow> rows;
    for (const Image& image : project.images) {
      if (!image.gnss_imu.has_position || !image.gnss_imu.has_attitude) {
        throw std::runtime_error("image " + image.name +
                                 " has no GNSS position or no attitude: "
                                 "direct georeferencing needs both");
      }
      const auto v = velocities.find(image.image_id);
      OrientationRow row;
      row.image_id = image.image_id;
      row.eo = DirectGeoreference(
          project,
          calibration,
          image,
          v == velocities.end() ? Eigen::Vector3d::Zero() : v->second);
      rows.push_back(row);
    }
    // Everything is computed before the output folder is touched.
    std::filesystem::create_directories(*out_dir);
    const std::string table = *out_dir + "/orientation.csv";
    WriteOrientationTable(table, project, rows);
    WriteCalibrationYaml(*out_dir + "/calibration.yaml", project, calibration);
    std::cout << "georef: " << rows.size() << " images -> " << table
              << std::endl;
  });
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Reading a project (project.yaml and the files it names) and writing the
// orientation table and calibration YAML. Implemented in project_reader.cc
// (which composes one reader per input format: project_yaml.h,
// gnss_imu_reader.h, exif_folder_reader.h, ground_points_reader.h,
// image_measurements_reader.h), orientation_io.cc and calibration_io.cc. The formats are documented field by
// field in docs/project-file.md. Text is read and written in the classic
// locale. Every reader error is an InputError naming file, line and field.

#include "core/scene.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace aat {

// Loads project.yaml and every file it names (GNSS/IMU CSV, GCP CSV, image
// measurements CSV or gcp_list.txt, EXIF of the image folder and ODM's
// geo.txt when no GNSS/IMU CSV is named), sets up the mapping frame (origin: the project's `origin`,
// else the centroid of the GNSS positions at ellipsoidal height 0), converts
// every coordinate into it, computes R_n^m per exposure and assigns strips.
// Throws InputError on any bad input.
Project LoadProject(const std::string& yaml_path);

// One row of the orientation table.
struct OrientationRow {
  ImageId image_id = kInvalidImageId;
  ExteriorOrientation eo;
  // Standard deviations (X0, Y0, Z0 in m, omega, phi, kappa in rad); empty
  // columns when unknown.
  std::optional<Eigen::Matrix<double, 6, 1>> sigma;
};

// Orientation table CSV: image; X0, Y0, Z0 in the input CRS; X0, Y0, Z0 in
// the mapping frame; omega, phi, kappa in the project's angle unit; sigma
// columns (m, and the angle unit). Written atomically (temporary name, then
// rename).
void WriteOrientationTable(const std::string& path,
                           const Project& project,
                           const std::vector<OrientationRow>& rows);

// Reads an orientation table written by WriteOrientationTable (mapping-frame
// columns are used). Returns one row per line, in file order.
std::vector<OrientationRow> ReadOrientationTable(const std::string& path,
                                                 const Project& project);

// Calibration YAML: boresight (project angle unit), GNSS shift (m), lever arm
// correction, time offset, interior corrections per camera, strip
// systematics, and optionally sigmas and a correlation matrix. Written
// atomically.
struct CalibrationPrecision {
  std::vector<std::string> names;  // parameter names, in order
  Eigen::VectorXd sigma;           // same order, parameter units
  Eigen::MatrixXd correlation;     // names.size() square
};
void WriteCalibrationYaml(const std::string& path,
                          const Project& project,
                          const SystemCalibration& calibration,
                          const CalibrationPrecision* precision = nullptr);
// Reads a calibration YAML. Angles are in the file's `angle_unit` (default:
// the project's); interior corrections must name cameras of `project`.
// Throws InputError naming file, line and field.
SystemCalibration ReadCalibrationYaml(const std::string& path,
                                      const Project& project);
// The `precision` block of a calibration YAML, std::nullopt when absent.
std::optional<CalibrationPrecision> ReadCalibrationPrecision(
    const std::string& path);

}  // namespace aat

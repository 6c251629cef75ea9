// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Readers of the tie-point CSV files of a run's workspace
// (matching/workspace.h) and of `aat adjust --tie-points`
// (docs/project-file.md), with the point names kept:
//
//   tiepoints_image.csv, tie_measurements.csv
//       image, point, col, row[, sigma_px]: one image measurement per line;
//       col, row in pixels with the centre of the top-left pixel at (0, 0)
//   tiepoints_object.csv
//       point, X_m, Y_m, Z_m (mapping frame), rays, max_angle_deg, rms_px:
//       the tracks stage's intersected points
//
// Every error is an InputError "path:line: field 'column': reason"
// (io/csv.h).

#include "core/scene.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace aat {

// The image measurements of a tie-point CSV (columns above) in the order of
// the file, image coordinates in mm (the image's camera). Each tie point
// name is appended to `names` on its first appearance and gets the id of its
// place there (`(*names)[id - 1]`: 1, 2, ... for an empty `names`).
// The sigma is the file's sigma_px times the pixel pitch where given, else
// 0 (the project's image sigma). Throws InputError for an unknown image or
// a missing or malformed field.
std::vector<ImageMeasurement> ReadTieMeasurements(
    const std::string& path,
    const Project& project,
    std::vector<std::string>* names);

// A point of tiepoints_object.csv: position (mapping frame, m) and RMS
// reprojection error (px).
struct TracksStagePoint {
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  double rms_px = 0.0;
};

// The points of a tiepoints_object.csv by their label in the file. Throws
// InputError for a missing or malformed field or a repeated point.
std::map<std::string, TracksStagePoint> ReadTiePointObjectCsv(
    const std::string& path);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The reader of the tracks stage's tiepoints_object.csv (matching/workspace.h):
//   point, X_m, Y_m, Z_m (mapping frame), rays, max_angle_deg, rms_px.
// The image measurements of tie points (tiepoints_image.csv,
// tie_measurements.csv) are read by ReadTieMeasurements
// (io/image_measurements_reader.h), the one reader of that format.
//
// Every error is an InputError "path:line: field 'column': reason"
// (io/csv.h).

#include "core/scene.h"

#include <Eigen/Core>

#include <map>
#include <string>

namespace aat {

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

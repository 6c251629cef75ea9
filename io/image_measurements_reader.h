// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Image measurements of a project (docs/project-file.md): the CSVs named by
// `image_measurements` (of the ground points) and `tie_points` (image,
// point, col, row, optional sigma_px), and the conversion of one measured
// pixel into image coordinates, which gcp_list.txt shares
// (io/ground_points_reader.h). Readers LoadProject (io/project_reader.cc)
// composes.

#include "core/scene.h"

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace aat {

// Reports a bad value of a measurement: `field` is "col" or "row". Throws
// (an InputError naming the file and line of the measurement).
using MeasurementFailFn =
    std::function<void(const std::string& field, const std::string& what)>;

// The measurement of pixel `col_row` (centre of the top-left pixel at
// (0, 0)) of `image` in image coordinates of its camera; `sigma_px` in
// pixels, none for the project's default (sigma_mm 0). Calls `fail` when
// the pixel is outside the image.
ImageMeasurement MeasurementFromPixel(const Project& project,
                                      const Image& image,
                                      PointId point_id,
                                      const Eigen::Vector2d& col_row,
                                      std::optional<double> sigma_px,
                                      const MeasurementFailFn& fail);

// Reads an image measurements CSV into `out`; images must be in
// `project`. Ground-point measurements (`tie_points` false) must name a
// ground point of `project`; tie-point names are free and get the tie-point
// ids 1, 2, ... in order of first appearance (ReadTieMeasurements). Throws
// InputError naming file, line and column.
void ReadImageMeasurementsCsv(const std::string& path,
                              bool tie_points,
                              const Project& project,
                              std::vector<ImageMeasurement>* out);

// The one reader of tie-point CSVs (image, point, col, row[, sigma_px]): a
// project's `tie_points`, `aat adjust --tie-points` and the workspace's
// tiepoints_image.csv (matching/workspace.h), with the same checks as
// ReadImageMeasurementsCsv (known image, non-empty name, pixel inside the
// image, sigma_px > 0, no point twice in an image). Returns the
// measurements in the order of the file, in image coordinates (mm) of each
// image's camera; each tie-point name is appended to `names` on its first
// appearance and gets the id of its place there (`(*names)[id - 1]`: 1, 2,
// ... for an empty `names`). The sigma is sigma_px times the pixel pitch
// where given, else 0 (the project's image sigma).
std::vector<ImageMeasurement> ReadTieMeasurements(
    const std::string& path,
    const Project& project,
    std::vector<std::string>* names);

}  // namespace aat

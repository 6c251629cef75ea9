// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The GNSS/IMU CSV a project names (`gnss_imu`, docs/project-file.md): one
// row per image with time, position (X, Y, Z or lat, lon, h), roll, pitch,
// yaw in the project's angle unit, and optional camera, strip and sigma
// columns. One of the readers LoadProject (io/project_reader.cc) composes.

#include "core/geodesy.h"
#include "core/scene.h"
#include "io/csv_position.h"

#include <string>
#include <vector>

namespace aat {

// Appends one Image per row to project->images (ids 1, 2, ... in file
// order) and its position, still in the CRS, to `positions`. Reads the
// project's angle unit, cameras and image folder (every image must be in it
// when one is given); images without a camera column get
// `default_camera_id`. Sets project->strip_options.from_column when the
// file has a strip column. `crs` is the project CRS, null for `local`.
// Throws InputError naming file, line and column.
void ReadGnssImuCsv(const std::string& path,
                    const CrsTransformer* crs,
                    CameraId default_camera_id,
                    Project* project,
                    std::vector<PendingPosition>* positions);

}  // namespace aat

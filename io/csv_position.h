// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Positions in the CSV files of a project (GNSS/IMU, ground points): X, Y, Z
// in the project CRS or lat, lon, h (docs/project-file.md), read before the
// mapping frame exists and converted into it once it does
// (io/project_reader.cc).

#include "core/geodesy.h"
#include "io/csv.h"

#include <Eigen/Core>

#include <cstddef>

namespace aat {

// A position read before the mapping frame exists: its geodetic coordinates
// (for EPSG CRSs) and its coordinates in the project CRS.
struct PendingPosition {
  Eigen::Vector3d lat_lon_h = Eigen::Vector3d::Zero();
  Eigen::Vector3d in_crs = Eigen::Vector3d::Zero();
};

// Which position form a CSV uses: false for X/Y/Z, true for lat/lon/h;
// false also when it has no position columns and they are not `required`.
// InputError at the header for both forms, a missing column of one, or
// lat/lon/h with `crs` null (`crs: local`).
bool CsvPositionForm(const CsvTable& csv,
                     bool required,
                     const CrsTransformer* crs);

// Reads the position of one row: X/Y/Z in the CRS or lat/lon/h
// (`geodetic_columns`), converted with the project's `crs` (null for
// `local`: no geodetic coordinates). Returns false when all position fields
// of the row are empty. InputError naming the row and column otherwise.
bool ReadCsvPosition(const CsvTable& csv,
                     size_t row,
                     bool geodetic_columns,
                     const CrsTransformer* crs,
                     PendingPosition* position);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The GIS layers of a report (issue 17): one GeoPackage (GDAL's GPKG
// driver) in the project CRS that opens in QGIS as it is. Every layer has
// an `adjustment` field ("dso", "iso", "aat") so that the columns of the
// report can be told apart in one file:
//   footprints          Polygon   image footprint on the ground plane, with
//                                 the EO, its sigma, the GNSS/IMU residuals
//                                 and the image's tie-point counts
//   projection_centres  Point Z   the projection centres
//   tie_points          Point Z   adjusted tie points: rays, sigma
//   control_points      Point Z   GCPs and check points at their known
//                                 coordinates: residual vector, sigma, rays
//   residual_vectors    LineString  each ground point's residual vector,
//                                 drawn `scale` times enlarged
// Coordinates are the project CRS's (visualization order: easting/longitude
// first); for `crs: local` the layers have no spatial reference. Residual
// vectors are along the mapping frame's axes (east, north, up), m; angles
// in the project's angle unit (the field names say which).

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"
#include "evaluation/footprints.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "evaluation/tie_point_report.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace aat {

// One oriented block of the report.
struct GisColumn {
  std::string key;  // "dso", "iso", "aat"
  const OrientedBlock* block = nullptr;
  // The adjustment (nullptr for DSO: no tie points, sigma or residuals).
  const BundleAdjustmentSummary* summary = nullptr;
  const BundleAdjustmentResult* result = nullptr;
  const TiePointReport* tie_points = nullptr;  // optional
  const CheckPointAccuracy* check_points = nullptr;
};

// Writes the GeoPackage `path` (atomically: the previous file stays until
// the new one is complete). Throws std::runtime_error naming `path` when
// GDAL cannot build it.
void WriteGeoPackage(const std::string& path,
                     const Project& project,
                     const std::vector<GisColumn>& columns,
                     double ground_z);

}  // namespace aat

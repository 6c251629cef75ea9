// SPDX-License-Identifier: BSD-3-Clause
#include "io/csv_position.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace aat {

bool ReadCsvPosition(const CsvTable& csv,
                     size_t row,
                     bool geodetic_columns,
                     const CrsTransformer* crs,
                     PendingPosition* position) {
  const char* const names[3] = {geodetic_columns ? "lat" : "X",
                                geodetic_columns ? "lon" : "Y",
                                geodetic_columns ? "h" : "Z"};
  int empty = 0;
  for (const char* name : names) empty += csv.IsEmpty(row, name) ? 1 : 0;
  if (empty == 3) return false;
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = csv.GetDouble(row, names[i]);
  if (geodetic_columns) {
    if (std::abs(v.x()) > 90.0) csv.Fail(row, "lat", "|lat| must be <= 90");
    if (std::abs(v.y()) > 360.0) csv.Fail(row, "lon", "|lon| must be <= 360");
    position->lat_lon_h = v;
    try {
      position->in_crs = crs->CrsFromGeodetic(v);
    } catch (const std::invalid_argument& e) {
      csv.Fail(row, "lat", e.what());
    }
    return true;
  }
  position->in_crs = v;
  if (crs) {
    try {
      position->lat_lon_h = crs->GeodeticFromCrs(v);
    } catch (const std::invalid_argument& e) {
      csv.Fail(row, "X", e.what());
    }
  }
  return true;
}

bool CsvPositionForm(const CsvTable& csv,
                     bool required,
                     const CrsTransformer* crs) {
  const bool xyz =
      csv.HasColumn("X") || csv.HasColumn("Y") || csv.HasColumn("Z");
  const bool geo =
      csv.HasColumn("lat") || csv.HasColumn("lon") || csv.HasColumn("h");
  if (xyz && geo) {
    csv.FailHeader(csv.HasColumn("lat") ? "lat" : "lon",
                   "give either X, Y, Z or lat, lon, h, not both");
  }
  if (!xyz && !geo) {
    if (required)
      csv.FailHeader("X",
                     "position columns X, Y, Z (or lat, lon, h) are missing");
    return false;
  }
  for (const char* name : geo ? std::vector<const char*>{"lat", "lon", "h"}
                              : std::vector<const char*>{"X", "Y", "Z"}) {
    if (!csv.HasColumn(name))
      csv.FailHeader(name, "required column is missing");
  }
  if (geo && !crs) {
    csv.FailHeader("lat", "lat, lon, h need a geodetic project CRS, not local");
  }
  return geo;
}

}  // namespace aat

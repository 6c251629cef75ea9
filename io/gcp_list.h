// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The OpenSfM/ODM ground control file `gcp_list.txt`
// (https://docs.opendronemap.org/gcp/): the first line names the CRS, then
// one image measurement per line, whitespace separated:
//   geo_x geo_y geo_z px py image_name [gcp_name [extra ...]]
// geo_x/geo_y are in the CRS's visualisation order (easting, northing; or
// longitude, latitude for EPSG:4326), geo_z is the (ellipsoidal) height;
// px, py are pixel column and row with the centre of the top-left pixel at
// (0, 0), the convention of OpenSfM's normalized_image_coordinates and of
// DESIGN.md. Lines starting with `#` and empty lines are skipped.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace aat {

struct GcpListEntry {
  int line = 0;  // 1-based file line
  Eigen::Vector3d position_in_crs = Eigen::Vector3d::Zero();  // geo_x/y/z
  Eigen::Vector2d col_row_px = Eigen::Vector2d::Zero();       // px, py
  std::string image;                                          // image file name
  std::string name;                                           // may be empty
};

struct GcpList {
  std::string path;
  std::string crs;  // as normalised by CrsFromGcpListHeader
  int crs_line = 0;
  std::vector<GcpListEntry> entries;
};

// "EPSG:xxxx" (or the text unchanged, for PROJ to judge) from the header
// line: "EPSG:32632", "WGS84 UTM 32N" -> "EPSG:32632", "WGS84 UTM 32S" ->
// "EPSG:32732", "+proj=utm +zone=32 ..." unchanged. "WGS84" alone (and
// "EPSG:4326") means geographic longitude, latitude, ellipsoidal height and
// maps to "EPSG:4979". std::nullopt for a malformed UTM header.
std::optional<std::string> CrsFromGcpListHeader(const std::string& header);

// Reads and syntax-checks the file (numbers finite, 6 or more fields). The
// CRS is not validated here. Throws InputError "path:line: field 'x': ...".
GcpList ReadGcpList(const std::string& path);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The OpenDroneMap image geolocation file `geo.txt`
// (https://docs.opendronemap.org/geo/, read by ODM's opendm/geo.py GeoFile):
// positions, camera angles and GNSS accuracies that override the images' own
// EXIF/XMP values (docs/project-file.md, "Image geolocation file").
//
// Format: the first non-comment line names the CRS, then one image per
// line, whitespace separated:
//   image_name x y [z] [yaw pitch roll] [horz_accuracy vert_accuracy]
//   [extras ...]
// x, y in the CRS's visualisation order (longitude, latitude for a
// geographic CRS; easting, northing for a projected one), z the height in
// the CRS (taken as ellipsoidal, as everywhere in aat; no geoid is applied).
// Angles in degrees, accuracies in metres. Lines starting with `#` and empty
// lines are skipped; a UTF-8 byte-order mark is ignored.
//
// Camera angles. Since ODM 2.8.7 (commit 9fd42959, 2022) fields 5-7 are
// yaw, pitch, roll in the convention of Pix4D's Camera:Yaw/Pitch/Roll (yaw 0
// and pitch 0: nadir view with the top of the image to the north; yaw 90:
// top of the image to the east; pitch 90: looking forward), turned into
// omega, phi, kappa by ODM's ODM_Photo.compute_opk as
//   R_c^n = Rz(yaw) Ry(pitch) Rx(roll) * C,  C = [0 1 0; 1 0 0; 0 0 -1]
// (Baeumker's order; C maps photogrammetric image axes x' right, y' up,
// z' back to a body whose x is the top of the image). C is exactly
// DefaultBodyFromCameraMounting (DESIGN.md section 2: image y' along body x,
// x' along body y, z' along body -z), so (roll, pitch, yaw) are our IMU
// attitude R_b^n = Rz(yaw) Ry(pitch) Rx(roll) for the aerial mounting,
// unchanged (RollPitchYawFromGeoFile). ODM 2.0 to 2.8.6 read the same fields
// as omega, phi, kappa; such files are not told apart and would be misread.
// As in ODM, NaN angles mean "not given" (the image keeps its EXIF/XMP
// attitude); so do three exact zeros, which ODM's documentation suggests as
// the placeholder when the angles are unknown.
//
// Accuracies: the receiver's 1-sigma estimates, horizontal and vertical;
// both or neither.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace aat {

struct GeoFileEntry {
  int line = 0;       // 1-based file line
  std::string image;  // image file name (no folder)
  // x, y, z in the file's CRS (z = 0 when !has_z).
  Eigen::Vector3d position_in_crs = Eigen::Vector3d::Zero();
  bool has_z = false;
  // Fields 5-7 as written, degrees; unset when absent, NaN or all zero.
  std::optional<Eigen::Vector3d> yaw_pitch_roll_deg;
  // Fields 8-9, metres, > 0; both or neither.
  std::optional<double> horizontal_accuracy_m;
  std::optional<double> vertical_accuracy_m;
  std::string extras;  // fields 10 and up, joined by one blank
};

struct GeoFile {
  std::string path;
  std::string crs;  // normalised by CrsFromGeoFileHeader
  int crs_line = 0;
  std::vector<GeoFileEntry> entries;  // file order, image names unique
  // Lines whose angles were three zeros (taken as "not given").
  int num_zero_angle_placeholders = 0;
};

// The CRS of a geo.txt header line, in the three forms ODM accepts
// (opendm/location.py parse_srs_header): "EPSG:nnnn" (any case) ->
// "EPSG:nnnn", with EPSG:4326 promoted to its 3D form EPSG:4979 (longitude,
// latitude, ellipsoidal height); "WGS84 UTM <zone><N|S>" -> "EPSG:326zz" /
// "EPSG:327zz"; a PROJ string containing "+proj" (surrounding single quotes
// removed) unchanged, for PROJ to judge. std::nullopt for anything else.
std::optional<std::string> CrsFromGeoFileHeader(const std::string& header);

// Reads and checks the file: CRS header form, field counts, numbers finite
// (NaN allowed for the angles), |angles| <= 360 deg, accuracies > 0, image
// names unique. The CRS itself is not checked against PROJ here. Throws
// InputError "path:line: field 'name': reason" with the fields crs, image,
// x, y, z, yaw, pitch, roll, horz_accuracy, vert_accuracy.
GeoFile ReadGeoFile(const std::string& path);

// The IMU attitude (roll, pitch, yaw), rad, of the aerial mounting that a
// geo.txt (yaw, pitch, roll) in degrees describes: (roll, pitch, yaw)
// converted to radians, yaw wrapped to (-pi, pi] (see the file comment).
Eigen::Vector3d RollPitchYawFromGeoFile(
    const Eigen::Vector3d& yaw_pitch_roll_deg);

}  // namespace aat

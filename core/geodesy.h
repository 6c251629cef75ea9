// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Geodesy at the edge of the system (DESIGN.md section 2, STYLE.md "Geodesy
// happens once"): input CRS -> geodetic (WGS84 ellipsoidal) -> ECEF -> a local
// ENU tangent-plane mapping frame `m`. All adjustment runs in `m`.
//
// Coordinate triples in a CRS use PROJ's "visualization" axis order: for a
// projected CRS (easting, northing, ellipsoidal height in m), for a geographic
// CRS (longitude_deg, latitude_deg, ellipsoidal height in m). A 2D CRS is
// promoted to 3D, its third coordinate being the ellipsoidal height.
// Geodetic triples are (latitude_deg, longitude_deg, height_m) on WGS84.

#include <Eigen/Core>

#include <memory>
#include <string>

namespace aat {

// Converts between one input CRS and WGS84 geodetic coordinates with PROJ.
// Not thread-safe (one PROJ context per object).
class CrsTransformer {
 public:
  // `crs` is an "EPSG:xxxx" code (or any PROJ CRS string). Throws
  // std::invalid_argument naming the CRS when PROJ does not know it.
  explicit CrsTransformer(const std::string& crs);
  ~CrsTransformer();
  CrsTransformer(const CrsTransformer&) = delete;
  CrsTransformer& operator=(const CrsTransformer&) = delete;

  // (lat_deg, lon_deg, h_m) from CRS coordinates (visualization order).
  Eigen::Vector3d GeodeticFromCrs(const Eigen::Vector3d& crs_coords) const;
  // Inverse of GeodeticFromCrs.
  Eigen::Vector3d CrsFromGeodetic(const Eigen::Vector3d& lat_lon_h) const;

  const std::string& crs() const { return crs_; }
  bool is_geographic() const { return is_geographic_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string crs_;
  bool is_geographic_ = false;
};

// WGS84 ECEF from geodetic and back (GeographicLib::Geocentric).
Eigen::Vector3d EcefFromGeodetic(const Eigen::Vector3d& lat_lon_h);
Eigen::Vector3d GeodeticFromEcef(const Eigen::Vector3d& ecef);

// Rotation ENU_from_ECEF at a geodetic position (rows: east, north, up).
Eigen::Matrix3d EnuFromEcefRotation(double lat_deg, double lon_deg);
// Rotation ECEF_from_NED at a geodetic position (columns: north, east, down).
Eigen::Matrix3d EcefFromNedRotation(double lat_deg, double lon_deg);

// The mapping frame of a block: either a local ENU tangent plane at an origin
// (for EPSG CRSs), or the CRS itself when it is `local` (data already in an
// orthogonal, metric, z-up frame).
class MappingFrame {
 public:
  // Tangent-plane frame at `origin_lat_lon_h` for the input CRS `crs`.
  MappingFrame(const std::string& crs, const Eigen::Vector3d& origin_lat_lon_h);
  // The `local` frame: mapping coordinates equal CRS coordinates.
  static std::shared_ptr<MappingFrame> Local();
  // A `local` frame known to be the ENU tangent plane at `origin_lat_lon_h`
  // (project `origin:` with `crs: local`): coordinates stay as given, but
  // R_n^m is computed per position (MappingFromNavAt) instead of the fixed
  // axis swap.
  static std::shared_ptr<MappingFrame> LocalTangentPlane(
      const Eigen::Vector3d& origin_lat_lon_h);
  bool has_tangent_origin() const { return has_tangent_origin_; }
  static bool IsLocalCrs(const std::string& crs) { return crs == "local"; }

  bool is_local() const { return transformer_ == nullptr; }
  const std::string& crs() const { return crs_; }
  const Eigen::Vector3d& origin_lat_lon_h() const { return origin_; }

  // CRS <-> mapping frame (for `local`, the identity).
  Eigen::Vector3d MappingFromCrs(const Eigen::Vector3d& crs_coords) const;
  Eigen::Vector3d CrsFromMapping(const Eigen::Vector3d& in_mapping) const;
  // Geodetic <-> mapping frame (not available for `local`: throws).
  Eigen::Vector3d MappingFromGeodetic(const Eigen::Vector3d& lat_lon_h) const;
  Eigen::Vector3d GeodeticFromMapping(const Eigen::Vector3d& in_mapping) const;
  Eigen::Vector3d GeodeticFromCrs(const Eigen::Vector3d& crs_coords) const;
  Eigen::Vector3d CrsFromGeodetic(const Eigen::Vector3d& lat_lon_h) const;

  // R_n^m: mapping_from_nav for the local-level NED frame at a geodetic
  // position: ENU_from_ECEF(origin) * ECEF_from_NED(lat, lon). It differs per
  // exposure by meridian convergence and earth curvature (DESIGN.md section
  // 2). For `local` frames it is the fixed NED -> ENU axis swap.
  Eigen::Matrix3d MappingFromNav(const Eigen::Vector3d& lat_lon_h) const;
  // R_n^m at a point given in mapping coordinates (for a `local` frame
  // without a tangent origin: the fixed axis swap).
  Eigen::Matrix3d MappingFromNavAt(const Eigen::Vector3d& in_mapping) const;

 private:
  MappingFrame() = default;
  std::string crs_ = "local";
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d origin_ecef_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d enu_from_ecef_ = Eigen::Matrix3d::Identity();
  std::shared_ptr<CrsTransformer> transformer_;
  bool has_tangent_origin_ = false;
};

// The fixed axis swap NED -> ENU.
Eigen::Matrix3d EnuFromNedAxes();

}  // namespace aat

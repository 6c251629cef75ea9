// SPDX-License-Identifier: BSD-3-Clause
#include "core/geodesy.h"

#include "core/logging.h"
#include "core/units.h"

#include <GeographicLib/Geocentric.hpp>
#include <proj.h>
#include <proj_experimental.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

namespace aat {

namespace {

// The forms of a CRS that PROJ resolves without searching its database by
// name (a free name such as "WGS 84 / UTM zone 32N", or a typo, took PROJ
// 2.5 s to refuse: found by fuzz/fuzz_project_yaml): AUTHORITY:CODE, an OGC
// URN, a PROJ string, WKT or PROJJSON.
bool HasACrsForm(const std::string& crs) {
  auto is_word = [](const std::string& s, const char* extra) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [extra](unsigned char c) {
             return std::isalnum(c) || std::strchr(extra, c) != nullptr;
           });
  };
  const size_t colon = crs.find(':');
  if (colon != std::string::npos && is_word(crs.substr(0, colon), "_") &&
      is_word(crs.substr(colon + 1), "._-")) {
    return true;  // EPSG:32632, IGNF:LAMB93, ESRI:102100
  }
  if (crs.rfind("urn:ogc:def:", 0) == 0) return true;
  if (crs.find("+proj=") != std::string::npos) return true;
  const size_t bracket = crs.find('[');
  if (bracket != std::string::npos && bracket > 0 &&
      is_word(crs.substr(0, bracket), "_")) {
    return true;  // WKT: PROJCRS[...], GEOGCS[...]
  }
  const size_t first = crs.find_first_not_of(" \t\r\n");
  return first != std::string::npos && crs[first] == '{';  // PROJJSON
}

}  // namespace

struct CrsTransformer::Impl {
  PJ_CONTEXT* ctx = nullptr;
  PJ* to_geodetic = nullptr;  // CRS -> EPSG:4979, normalized axis order.
  ~Impl() {
    if (to_geodetic) proj_destroy(to_geodetic);
    if (ctx) proj_context_destroy(ctx);
  }
};

CrsTransformer::CrsTransformer(const std::string& crs)
    : impl_(std::make_unique<Impl>()), crs_(crs) {
  impl_->ctx = proj_context_create();
  proj_log_level(impl_->ctx, PJ_LOG_NONE);
  if (!HasACrsForm(crs)) {
    throw std::invalid_argument("unknown CRS '" + crs +
                                "' (give AUTHORITY:CODE such as EPSG:32632, "
                                "a PROJ string or WKT)");
  }
  PJ* source = proj_create(impl_->ctx, crs.c_str());
  if (source == nullptr || !proj_is_crs(source)) {
    if (source) proj_destroy(source);
    throw std::invalid_argument("unknown CRS '" + crs + "'");
  }
  const PJ_TYPE type = proj_get_type(source);
  is_geographic_ =
      type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS;
  // Heights in our files are ellipsoidal: a 2D CRS becomes 3D with its
  // ellipsoidal height, so the vertical coordinate is carried through.
  if (type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_PROJECTED_CRS) {
    PJ* promoted = proj_crs_promote_to_3D(impl_->ctx, nullptr, source);
    if (promoted != nullptr) {
      proj_destroy(source);
      source = promoted;
    }
  }
  PJ* target = proj_create(impl_->ctx, "EPSG:4979");
  PJ* op = proj_create_crs_to_crs_from_pj(
      impl_->ctx, source, target, nullptr, nullptr);
  proj_destroy(source);
  proj_destroy(target);
  if (op == nullptr) {
    throw std::invalid_argument("no PROJ transformation from CRS '" + crs +
                                "' to WGS84 (EPSG:4979)");
  }
  impl_->to_geodetic = proj_normalize_for_visualization(impl_->ctx, op);
  proj_destroy(op);
  THROW_CHECK_MSG(impl_->to_geodetic != nullptr, "for CRS " << crs);
}

CrsTransformer::~CrsTransformer() = default;

Eigen::Vector3d CrsTransformer::GeodeticFromCrs(
    const Eigen::Vector3d& crs_coords) const {
  PJ_COORD in = proj_coord(crs_coords.x(), crs_coords.y(), crs_coords.z(), 0);
  PJ_COORD out = proj_trans(impl_->to_geodetic, PJ_FWD, in);
  if (!std::isfinite(out.v[0]) || !std::isfinite(out.v[1])) {
    throw std::invalid_argument("coordinates outside the domain of CRS " +
                                crs_);
  }
  return Eigen::Vector3d(out.v[1], out.v[0], out.v[2]);
}

Eigen::Vector3d CrsTransformer::CrsFromGeodetic(
    const Eigen::Vector3d& lat_lon_h) const {
  PJ_COORD in = proj_coord(lat_lon_h.y(), lat_lon_h.x(), lat_lon_h.z(), 0);
  PJ_COORD out = proj_trans(impl_->to_geodetic, PJ_INV, in);
  if (!std::isfinite(out.v[0]) || !std::isfinite(out.v[1])) {
    throw std::invalid_argument("coordinates outside the domain of CRS " +
                                crs_);
  }
  return Eigen::Vector3d(out.v[0], out.v[1], out.v[2]);
}

Eigen::Vector3d EcefFromGeodetic(const Eigen::Vector3d& lat_lon_h) {
  Eigen::Vector3d ecef;
  GeographicLib::Geocentric::WGS84().Forward(lat_lon_h.x(),
                                             lat_lon_h.y(),
                                             lat_lon_h.z(),
                                             ecef.x(),
                                             ecef.y(),
                                             ecef.z());
  return ecef;
}

Eigen::Vector3d GeodeticFromEcef(const Eigen::Vector3d& ecef) {
  Eigen::Vector3d lat_lon_h;
  GeographicLib::Geocentric::WGS84().Reverse(ecef.x(),
                                             ecef.y(),
                                             ecef.z(),
                                             lat_lon_h.x(),
                                             lat_lon_h.y(),
                                             lat_lon_h.z());
  return lat_lon_h;
}

Eigen::Matrix3d EnuFromEcefRotation(double lat_deg, double lon_deg) {
  const double sp = std::sin(DegToRad(lat_deg)),
               cp = std::cos(DegToRad(lat_deg));
  const double sl = std::sin(DegToRad(lon_deg)),
               cl = std::cos(DegToRad(lon_deg));
  Eigen::Matrix3d r;
  r << -sl, cl, 0.0,           //
      -sp * cl, -sp * sl, cp,  //
      cp * cl, cp * sl, sp;
  return r;
}

Eigen::Matrix3d EcefFromNedRotation(double lat_deg, double lon_deg) {
  // NED axes are (north, east, -up) of the ENU basis at the same point.
  const Eigen::Matrix3d ecef_from_enu =
      EnuFromEcefRotation(lat_deg, lon_deg).transpose();
  return ecef_from_enu * EnuFromNedAxes();
}

Eigen::Matrix3d EnuFromNedAxes() {
  Eigen::Matrix3d r;
  r << 0, 1, 0,  //
      1, 0, 0,   //
      0, 0, -1;
  return r;
}

MappingFrame::MappingFrame(const std::string& crs,
                           const Eigen::Vector3d& origin_lat_lon_h)
    : crs_(crs),
      origin_(origin_lat_lon_h),
      origin_ecef_(EcefFromGeodetic(origin_lat_lon_h)),
      enu_from_ecef_(
          EnuFromEcefRotation(origin_lat_lon_h.x(), origin_lat_lon_h.y())),
      transformer_(std::make_shared<CrsTransformer>(crs)) {}

std::shared_ptr<MappingFrame> MappingFrame::Local() {
  return std::shared_ptr<MappingFrame>(new MappingFrame());
}

std::shared_ptr<MappingFrame> MappingFrame::LocalTangentPlane(
    const Eigen::Vector3d& origin_lat_lon_h) {
  std::shared_ptr<MappingFrame> frame(new MappingFrame());
  frame->origin_ = origin_lat_lon_h;
  frame->origin_ecef_ = EcefFromGeodetic(origin_lat_lon_h);
  frame->enu_from_ecef_ =
      EnuFromEcefRotation(origin_lat_lon_h.x(), origin_lat_lon_h.y());
  frame->has_tangent_origin_ = true;
  return frame;
}

Eigen::Vector3d MappingFrame::MappingFromGeodetic(
    const Eigen::Vector3d& lat_lon_h) const {
  THROW_CHECK_MSG(!is_local(), "a local mapping frame has no geodetic datum");
  return enu_from_ecef_ * (EcefFromGeodetic(lat_lon_h) - origin_ecef_);
}

Eigen::Vector3d MappingFrame::GeodeticFromMapping(
    const Eigen::Vector3d& in_mapping) const {
  THROW_CHECK_MSG(!is_local(), "a local mapping frame has no geodetic datum");
  return GeodeticFromEcef(origin_ecef_ +
                          enu_from_ecef_.transpose() * in_mapping);
}

Eigen::Vector3d MappingFrame::GeodeticFromCrs(
    const Eigen::Vector3d& crs_coords) const {
  THROW_CHECK_MSG(!is_local(), "a local mapping frame has no geodetic datum");
  return transformer_->GeodeticFromCrs(crs_coords);
}

Eigen::Vector3d MappingFrame::CrsFromGeodetic(
    const Eigen::Vector3d& lat_lon_h) const {
  THROW_CHECK_MSG(!is_local(), "a local mapping frame has no geodetic datum");
  return transformer_->CrsFromGeodetic(lat_lon_h);
}

Eigen::Vector3d MappingFrame::MappingFromCrs(
    const Eigen::Vector3d& crs_coords) const {
  if (is_local()) return crs_coords;
  return MappingFromGeodetic(transformer_->GeodeticFromCrs(crs_coords));
}

Eigen::Vector3d MappingFrame::CrsFromMapping(
    const Eigen::Vector3d& in_mapping) const {
  if (is_local()) return in_mapping;
  return transformer_->CrsFromGeodetic(GeodeticFromMapping(in_mapping));
}

Eigen::Matrix3d MappingFrame::MappingFromNav(
    const Eigen::Vector3d& lat_lon_h) const {
  if (is_local()) return EnuFromNedAxes();
  return enu_from_ecef_ * EcefFromNedRotation(lat_lon_h.x(), lat_lon_h.y());
}

Eigen::Matrix3d MappingFrame::MappingFromNavAt(
    const Eigen::Vector3d& in_mapping) const {
  if (is_local() && has_tangent_origin_) {
    const Eigen::Vector3d lat_lon_h = GeodeticFromEcef(
        origin_ecef_ + enu_from_ecef_.transpose() * in_mapping);
    return enu_from_ecef_ * EcefFromNedRotation(lat_lon_h.x(), lat_lon_h.y());
  }
  if (is_local()) return EnuFromNedAxes();
  return MappingFromNav(GeodeticFromMapping(in_mapping));
}

}  // namespace aat

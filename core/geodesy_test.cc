// SPDX-License-Identifier: BSD-3-Clause
#include "core/geodesy.h"

#include "core/rotation.h"
#include "core/units.h"

#include <Eigen/Geometry>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>
#include <proj.h>

#include <cmath>
#include <string>

namespace aat {
namespace {

// WGS84 defining constants.
constexpr double kA = 6378137.0;
constexpr double kF = 1.0 / 298.257223563;
const double kE2 = kF * (2 - kF);

TEST(Geodesy, EcefClosedForms) {
  // On the equator at the prime meridian: (a, 0, 0); at the north pole:
  // (0, 0, b) with b = a (1 - f); at (0, 90E, h): (0, a + h, 0).
  EXPECT_TRUE(
      EcefFromGeodetic({0, 0, 0}).isApprox(Eigen::Vector3d(kA, 0, 0), 1e-15));
  const Eigen::Vector3d pole = EcefFromGeodetic({90, 0, 0});
  EXPECT_NEAR(pole.x(), 0, 1e-6);
  EXPECT_NEAR(pole.z(), kA * (1 - kF), 1e-6);
  const Eigen::Vector3d east = EcefFromGeodetic({0, 90, 100});
  EXPECT_NEAR(east.y(), kA + 100, 1e-6);
  // General latitude: X = (N + h) cos(lat) cos(lon), Z = (N (1 - e2) + h) sin(lat).
  const double lat = DegToRad(59.2), lon = DegToRad(10.95), h = 812.5;
  const double n = kA / std::sqrt(1 - kE2 * std::sin(lat) * std::sin(lat));
  const Eigen::Vector3d ecef = EcefFromGeodetic({59.2, 10.95, h});
  EXPECT_NEAR(ecef.x(), (n + h) * std::cos(lat) * std::cos(lon), 1e-6);
  EXPECT_NEAR(ecef.y(), (n + h) * std::cos(lat) * std::sin(lon), 1e-6);
  EXPECT_NEAR(ecef.z(), (n * (1 - kE2) + h) * std::sin(lat), 1e-6);
  const Eigen::Vector3d back = GeodeticFromEcef(ecef);
  EXPECT_NEAR(back.x(), 59.2, 1e-11);
  EXPECT_NEAR(back.z(), h, 1e-6);
}

TEST(Geodesy, UtmAgainstGeographicLib) {
  // PROJ's transverse Mercator (used by CrsTransformer) against
  // GeographicLib's UTMUPS, a second independent implementation.
  CrsTransformer utm32("EPSG:32632");
  for (const auto& [lat, lon] :
       {std::pair{59.2, 10.95}, {47.5, 7.6}, {10.0, 6.1}}) {
    int zone;
    bool northp;
    double x, y;
    GeographicLib::UTMUPS::Forward(lat, lon, zone, northp, x, y, 32);
    const Eigen::Vector3d geodetic = utm32.GeodeticFromCrs({x, y, 123.4});
    EXPECT_NEAR(geodetic.x(), lat, 1e-10);
    EXPECT_NEAR(geodetic.y(), lon, 1e-10);
    EXPECT_NEAR(
        geodetic.z(), 123.4, 1e-9);  // ellipsoidal height passes through
    const Eigen::Vector3d crs = utm32.CrsFromGeodetic({lat, lon, 5.0});
    EXPECT_NEAR(crs.x(), x, 1e-6);
    EXPECT_NEAR(crs.y(), y, 1e-6);
  }
}

TEST(Geodesy, GeographicCrsUsesLonLatOrder) {
  CrsTransformer wgs84("EPSG:4326");
  EXPECT_TRUE(wgs84.is_geographic());
  const Eigen::Vector3d geodetic = wgs84.GeodeticFromCrs({10.95, 59.2, 50.0});
  EXPECT_NEAR(geodetic.x(), 59.2, 1e-12);
  EXPECT_NEAR(geodetic.y(), 10.95, 1e-12);
  EXPECT_NEAR(geodetic.z(), 50.0, 1e-9);
}

TEST(Geodesy, UnknownCrsThrows) {
  EXPECT_THROW(CrsTransformer("EPSG:999999"), std::invalid_argument);
  EXPECT_THROW(CrsTransformer("not a crs"), std::invalid_argument);
}

// Every form PROJ resolves directly is taken, and the same CRS comes out;
// free text (PROJ's slow search by name) is refused with the forms to use.
TEST(Geodesy, CrsFormsAndFreeTextRefused) {
  const Eigen::Vector3d utm(500000.0, 5316309.0, 612.0);
  const Eigen::Vector3d expected =
      CrsTransformer("EPSG:32632").GeodeticFromCrs(utm);
  PJ_CONTEXT* ctx = proj_context_create();
  PJ* crs = proj_create(ctx, "EPSG:32632");
  const std::string wkt = proj_as_wkt(ctx, crs, PJ_WKT2_2019, nullptr);
  const std::string json = proj_as_projjson(ctx, crs, nullptr);
  proj_destroy(crs);
  proj_context_destroy(ctx);
  for (const std::string& form :
       {std::string("epsg:32632"),
        std::string("urn:ogc:def:crs:EPSG::32632"),
        std::string(
            "+proj=utm +zone=32 +datum=WGS84 +units=m +no_defs +type=crs"),
        wkt,
        json}) {
    const Eigen::Vector3d geodetic = CrsTransformer(form).GeodeticFromCrs(utm);
    EXPECT_NEAR((geodetic - expected).head<2>().norm(), 0.0, 1e-10)
        << form.substr(0, 40);
    EXPECT_NEAR(geodetic.z(), expected.z(), 1e-6) << form.substr(0, 40);
  }
  for (const char* text : {"WGS 84 / UTM zone 32N", "EPSG:32 EPSG:32632"}) {
    try {
      CrsTransformer transformer(text);
      ADD_FAILURE() << "taken: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                "unknown CRS '" + std::string(text) +
                    "' (give AUTHORITY:CODE such as EPSG:32632, a PROJ "
                    "string or WKT)");
    }
  }
}

TEST(Geodesy, PointDueNorthAtSameHeight) {
  // Closed form: a point on the origin's meridian at the same ellipsoidal
  // height lies in the E = 0 plane; its north component is the chord of the
  // meridian arc (arc length from GeographicLib::Geodesic minus the chord
  // correction s^3 / (24 M^2)), its up component -s^2 / (2 M), with M the
  // meridian radius of curvature.
  const double lat0 = 59.2, lon0 = 10.95;
  MappingFrame frame("EPSG:4979", {lat0, lon0, 0.0});
  const double lat1 = lat0 + 0.045;  // about 5 km north
  const Eigen::Vector3d p = frame.MappingFromGeodetic({lat1, lon0, 0.0});
  double s;
  GeographicLib::Geodesic::WGS84().Inverse(lat0, lon0, lat1, lon0, s);
  const double mid = DegToRad(0.5 * (lat0 + lat1));
  const double m =
      kA * (1 - kE2) / std::pow(1 - kE2 * std::sin(mid) * std::sin(mid), 1.5);
  EXPECT_NEAR(p.x(), 0.0, 1e-9);
  EXPECT_NEAR(p.y(), s - s * s * s / (24 * m * m), 2e-3);
  EXPECT_NEAR(p.z(), -s * s / (2 * m), 2e-3);
  EXPECT_LT(p.z(), -1.9);  // earth curvature: about 2 m at 5 km
}

TEST(Geodesy, MappingFrameAgainstLocalCartesian) {
  // GeographicLib::LocalCartesian is an independent ENU implementation.
  const Eigen::Vector3d origin(59.2, 10.95, 0.0);
  MappingFrame frame("EPSG:32632", origin);
  GeographicLib::LocalCartesian lc(origin.x(), origin.y(), origin.z());
  CrsTransformer utm("EPSG:32632");
  const Eigen::Vector3d crs_point = utm.CrsFromGeodetic({59.23, 10.99, 850.0});
  const Eigen::Vector3d in_mapping = frame.MappingFromCrs(crs_point);
  double x, y, z;
  lc.Forward(59.23, 10.99, 850.0, x, y, z);
  EXPECT_NEAR(in_mapping.x(), x, 1e-6);
  EXPECT_NEAR(in_mapping.y(), y, 1e-6);
  EXPECT_NEAR(in_mapping.z(), z, 1e-6);
  EXPECT_TRUE(frame.CrsFromMapping(in_mapping).isApprox(crs_point, 1e-12));
}

TEST(Geodesy, MeridianConvergenceBetweenExposures) {
  // Two exposures 5 km apart in longitude at latitude 59.2 deg: the north
  // axes of their navigation frames, expressed in the mapping frame, differ
  // by the meridian convergence gamma ~ dlambda * sin(phi).
  const double lat = 59.2, lon0 = 10.95;
  MappingFrame frame("EPSG:4979", {lat, lon0, 0.0});
  const double n =
      kA / std::sqrt(1 - kE2 * std::pow(std::sin(DegToRad(lat)), 2));
  const double dlambda = 5000.0 / (n * std::cos(DegToRad(lat)));  // rad
  const Eigen::Matrix3d r0 = frame.MappingFromNav({lat, lon0, 0.0});
  const Eigen::Matrix3d r1 =
      frame.MappingFromNav({lat, lon0 + RadToDeg(dlambda), 0.0});
  // At the origin R_n^m is the NED -> ENU axis swap.
  EXPECT_TRUE(r0.isApprox(EnuFromNedAxes(), 1e-15));
  const Eigen::Vector3d north1 = r1.col(0);
  const double heading_of_north = std::atan2(north1.x(), north1.y());
  const double gamma = dlambda * std::sin(DegToRad(lat));
  EXPECT_GT(gamma, 1e-3);  // about 84 mgon: far above the IMU noise
  EXPECT_NEAR(
      heading_of_north, -gamma, 1e-3 * gamma);  // east: north leans west
  // The two navigation frames differ by a rotation of exactly dlambda about
  // the earth's axis: its vertical component is the convergence above, its
  // horizontal component (dlambda cos(phi)) the tilt from earth curvature.
  const Eigen::AngleAxisd relative(r0.transpose() * r1);
  EXPECT_NEAR(relative.angle(), dlambda, 1e-12);
  const Eigen::Vector3d axis_in_nav = relative.axis();  // NED of exposure 0
  EXPECT_NEAR(std::abs(axis_in_nav.z()) * dlambda, gamma, 1e-9 * gamma);
}

TEST(Geodesy, LocalFrameIsIdentity) {
  auto frame = MappingFrame::Local();
  EXPECT_TRUE(frame->is_local());
  const Eigen::Vector3d p(100.5, -3.25, 800.0);
  EXPECT_EQ(frame->MappingFromCrs(p), p);
  EXPECT_EQ(frame->CrsFromMapping(p), p);
  EXPECT_TRUE(frame->MappingFromNavAt(p).isApprox(EnuFromNedAxes()));
  EXPECT_THROW(frame->MappingFromGeodetic(p), std::invalid_argument);
}

// `crs: local` with an origin: coordinates unchanged, R_n^m per position.
// 10 km east of an origin on the equator the local vertical is tilted about
// the north axis by 10 km / a (a = 6378137 m, the equatorial radius, which
// is also the prime vertical radius there): hand-derived, 1.568 mrad.
TEST(Geodesy, LocalTangentPlaneRotatesNavPerPosition) {
  auto frame = MappingFrame::LocalTangentPlane(Eigen::Vector3d(0.0, 20.0, 0.0));
  EXPECT_TRUE(frame->is_local());
  const Eigen::Vector3d p(10000.0, 0.0, 0.0);
  EXPECT_EQ(frame->MappingFromCrs(p), p);
  EXPECT_TRUE(frame->MappingFromNavAt(Eigen::Vector3d::Zero())
                  .isApprox(EnuFromNedAxes(), 1e-12));
  const Eigen::Matrix3d r = frame->MappingFromNavAt(p);
  const double expected = 10000.0 / 6378137.0;
  EXPECT_NEAR(
      RotationAngleBetween(r, EnuFromNedAxes()), expected, 1e-3 * expected);
  // About north (mapping Y): the rotation axis of R (R_0)^T.
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(r * EnuFromNedAxes().transpose()));
  EXPECT_NEAR(std::abs(aa.axis().y()), 1.0, 1e-6);
}

}  // namespace
}  // namespace aat

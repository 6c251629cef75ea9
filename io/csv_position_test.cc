// SPDX-License-Identifier: BSD-3-Clause
// CsvPositionForm and ReadCsvPosition (io/csv_position.cc), the position
// columns the GNSS/IMU and ground points CSVs share.
#include "io/csv_position.h"

#include "core/logging.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace aat {
namespace {

using ::testing::HasSubstr;

CsvTable Csv(const testing::TempDir& dir, const std::string& text) {
  testing::WriteTextFile(dir / "p.csv", text);
  return CsvTable::Read(dir / "p.csv", {});
}

TEST(CsvPositionForm, FormsAndHeaderErrors) {
  testing::TempDir dir;
  const CrsTransformer utm("EPSG:32632");
  EXPECT_FALSE(CsvPositionForm(Csv(dir, "id,X,Y,Z\n"), true, &utm));
  EXPECT_TRUE(CsvPositionForm(Csv(dir, "id,lat,lon,h\n"), true, &utm));
  EXPECT_FALSE(CsvPositionForm(Csv(dir, "id\n"), false, nullptr));
  const std::string path = dir / "p.csv";
  EXPECT_THAT(testing::InputErrorOf(
                  [&] { CsvPositionForm(Csv(dir, "id\n"), true, &utm); }),
              HasSubstr(path + ":1: field 'X': position columns X, Y, Z (or "
                               "lat, lon, h) are missing"));
  EXPECT_THAT(
      testing::InputErrorOf(
          [&] { CsvPositionForm(Csv(dir, "X,Y,Z,lat\n"), true, &utm); }),
      HasSubstr("field 'lat': give either X, Y, Z or lat, lon, h, not both"));
  EXPECT_THAT(testing::InputErrorOf(
                  [&] { CsvPositionForm(Csv(dir, "lat,lon\n"), true, &utm); }),
              HasSubstr("field 'h': required column is missing"));
  EXPECT_THAT(
      testing::InputErrorOf(
          [&] { CsvPositionForm(Csv(dir, "lat,lon,h\n"), true, nullptr); }),
      HasSubstr("field 'lat': lat, lon, h need a geodetic project CRS, not "
                "local"));
}

TEST(ReadCsvPosition, ProjectedGeodeticLocalAndEmpty) {
  testing::TempDir dir;
  const CrsTransformer utm("EPSG:32632");
  // Easting 500000 m is UTM zone 32's central meridian, 9 deg E.
  const CsvTable xyz = Csv(dir, "X,Y,Z\n500000,5316000,100\n,,\n");
  PendingPosition p;
  ASSERT_TRUE(ReadCsvPosition(xyz, 0, false, &utm, &p));
  EXPECT_EQ(p.in_crs, Eigen::Vector3d(500000.0, 5316000.0, 100.0));
  EXPECT_NEAR(p.lat_lon_h.y(), 9.0, 1e-12);
  EXPECT_NEAR(p.lat_lon_h.z(), 100.0, 1e-9);
  EXPECT_LT((utm.CrsFromGeodetic(p.lat_lon_h) - p.in_crs).norm(), 1e-6);
  EXPECT_FALSE(ReadCsvPosition(xyz, 1, false, &utm, &p));  // all empty
  // `crs: local`: the coordinates as they are, no geodetic ones.
  PendingPosition local;
  ASSERT_TRUE(ReadCsvPosition(xyz, 0, false, nullptr, &local));
  EXPECT_EQ(local.in_crs, Eigen::Vector3d(500000.0, 5316000.0, 100.0));
  EXPECT_EQ(local.lat_lon_h, Eigen::Vector3d::Zero());
  // lat, lon, h: kept, and converted into the CRS.
  const CsvTable geo = Csv(dir, "lat,lon,h\n48,9,100\n91,9,100\n");
  PendingPosition g;
  ASSERT_TRUE(ReadCsvPosition(geo, 0, true, &utm, &g));
  EXPECT_EQ(g.lat_lon_h, Eigen::Vector3d(48.0, 9.0, 100.0));
  EXPECT_NEAR(g.in_crs.x(), 500000.0, 1e-6);
  EXPECT_THAT(
      testing::InputErrorOf([&] { ReadCsvPosition(geo, 1, true, &utm, &g); }),
      HasSubstr(dir / "p.csv" + ":3: field 'lat': |lat| must be <= 90"));
}

}  // namespace
}  // namespace aat

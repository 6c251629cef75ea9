// SPDX-License-Identifier: BSD-3-Clause
#include "io/gcp_list.h"

#include "core/logging.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aat {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& path, const std::string& text) {
  testing::WriteTextFile(path, text);
  try {
    ReadGcpList(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << text;
  return "";
}

TEST(GcpListHeader, Nominal) {
  EXPECT_EQ(CrsFromGcpListHeader("WGS84 UTM 32N"), "EPSG:32632");
  EXPECT_EQ(CrsFromGcpListHeader("WGS84 UTM 5S "), "EPSG:32705");
  EXPECT_EQ(CrsFromGcpListHeader("EPSG:25832"), "EPSG:25832");
  EXPECT_EQ(CrsFromGcpListHeader("WGS84"), "EPSG:4979");
  EXPECT_EQ(CrsFromGcpListHeader("EPSG:4326"), "EPSG:4979");
  EXPECT_EQ(CrsFromGcpListHeader("+proj=utm +zone=32 +datum=WGS84"),
            "+proj=utm +zone=32 +datum=WGS84");
  EXPECT_FALSE(CrsFromGcpListHeader("WGS84 UTM 61N").has_value());
  EXPECT_FALSE(CrsFromGcpListHeader("WGS84 UTM 32X").has_value());
  EXPECT_FALSE(CrsFromGcpListHeader("WGS84 GK").has_value());
}

TEST(GcpList, Nominal) {
  testing::TempDir dir;
  const std::string path = dir / "gcp_list.txt";
  // ODM's example layout: header, then "x y z px py image [name]"; extra
  // trailing columns are ignored.
  testing::WriteTextFile(path,
                         "# exported\n"
                         "WGS84 UTM 32N\n"
                         "500200.5 5316100.25 300.1 100 50.5 a.jpg G1\n"
                         "\n"
                         "500200.5\t5316100.25 300.1  12 13 b.jpg G1 extra\n"
                         "500300 5316200 301 1 2 c.jpg\n");
  const GcpList list = ReadGcpList(path);
  EXPECT_EQ(list.crs, "EPSG:32632");
  EXPECT_EQ(list.crs_line, 2);
  ASSERT_EQ(list.entries.size(), 3u);
  EXPECT_EQ(list.entries[0].line, 3);
  EXPECT_EQ(list.entries[0].position_in_crs,
            Eigen::Vector3d(500200.5, 5316100.25, 300.1));
  EXPECT_EQ(list.entries[0].col_row_px, Eigen::Vector2d(100, 50.5));
  EXPECT_EQ(list.entries[0].image, "a.jpg");
  EXPECT_EQ(list.entries[0].name, "G1");
  EXPECT_EQ(list.entries[1].line, 5);
  EXPECT_EQ(list.entries[1].name, "G1");
  EXPECT_EQ(list.entries[2].name, "");
}

TEST(GcpList, Errors) {
  testing::TempDir dir;
  const std::string path = dir / "gcp_list.txt";
  EXPECT_THAT(ErrorOf(path, "EPSG:32632\n1 2 3 4 5\n"),
              HasSubstr(path + ":2: wrong number of fields: 5"));
  EXPECT_THAT(ErrorOf(path, "EPSG:32632\n1 2 3 4 5 a.jpg\n1 2 x 4 5 a.jpg\n"),
              HasSubstr(path + ":3: field 'geo_z': 'x' is not a finite"));
  EXPECT_THAT(ErrorOf(path, "EPSG:32632\n1 2 3 nan 5 a.jpg\n"),
              HasSubstr(path + ":2: field 'px': 'nan' is not a finite"));
  EXPECT_THAT(ErrorOf(path, "WGS84 UTM 99N\n"),
              HasSubstr(path + ":1: field 'crs'"));
  EXPECT_THAT(ErrorOf(path, "# nothing\n"), HasSubstr(path + ": field 'crs'"));
}

}  // namespace
}  // namespace aat

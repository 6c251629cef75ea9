// SPDX-License-Identifier: BSD-3-Clause
// ReadGroundPointsCsv and ReadGcpListFile (io/ground_points_reader.cc) on
// their own: default sigmas, roles, points shared by gcp_list.txt lines
// (the conversions and the errors through LoadProject in
// project_reader_test.cc).
#include "io/ground_points_reader.h"

#include "core/logging.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace aat {
namespace {

using ::testing::HasSubstr;

TEST(ReadGroundPointsCsv, DefaultsAndRoles) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "gcp.csv",
                         "id,X,Y,Z,sigma_z,role\n"
                         "P1,1,2,3,,check\n"
                         "P2,4,5,6,0.2,\n");
  Project project;
  project.stochastic.gcp_sigma_xy_m = 0.05;
  project.stochastic.gcp_sigma_z_m = 0.07;
  std::vector<PendingPosition> positions;
  ReadGroundPointsCsv(dir / "gcp.csv", nullptr, &project, &positions);
  ASSERT_EQ(project.ground_points.size(), 2u);
  ASSERT_EQ(positions.size(), 2u);
  const GroundPoint& p1 = project.ground_points[0];
  const GroundPoint& p2 = project.ground_points[1];
  EXPECT_EQ(p1.point_id, 1u);
  EXPECT_EQ(p2.point_id, 2u);
  EXPECT_EQ(p1.name, "P1");
  EXPECT_EQ(p1.role, GroundPointRole::CHECK);
  EXPECT_EQ(p2.role, GroundPointRole::CONTROL);  // empty role
  EXPECT_EQ(p1.sigma_xy_m, 0.05);                // the project's model
  EXPECT_EQ(p1.sigma_z_m, 0.07);
  EXPECT_EQ(p2.sigma_z_m, 0.2);
  EXPECT_EQ(p2.position_in_crs, Eigen::Vector3d(4.0, 5.0, 6.0));
  EXPECT_EQ(positions[1].in_crs, Eigen::Vector3d(4.0, 5.0, 6.0));
}

// A gcp_list.txt in UTM 32N, read into testing::TwoImageProject.
class GcpListTest : public ::testing::Test {
 protected:
  GcpListTest() : utm_("EPSG:32632"), project_(testing::TwoImageProject()) {
    project_.crs = "EPSG:32632";
  }

  void Read(const std::string& text) {
    testing::WriteTextFile(path_, "EPSG:32632\n" + text);
    ReadGcpListFile(path_, &utm_, &project_, &positions_);
  }

  testing::TempDir dir_;
  const std::string path_ = dir_ / "gcp_list.txt";
  const CrsTransformer utm_;
  Project project_;
  std::vector<PendingPosition> positions_;
};

TEST_F(GcpListTest, PointsSharedByLines) {
  Read(
      "500100 5316100 300 10 20 a.jpg\n"
      "500100 5316100 300 30 40 b.jpg\n"
      "500200 5316000 310 1 2 a.jpg G7\n");
  // The unnamed point (same coordinates twice) is one point, gcp<id>.
  ASSERT_EQ(project_.ground_points.size(), 2u);
  EXPECT_EQ(project_.ground_points[0].name, "gcp1");
  EXPECT_EQ(project_.ground_points[1].name, "G7");
  EXPECT_EQ(project_.ground_points[1].position_in_crs,
            Eigen::Vector3d(500200.0, 5316000.0, 310.0));
  ASSERT_EQ(positions_.size(), 2u);
  EXPECT_NEAR(positions_[0].lat_lon_h.z(), 300.0, 1e-6);
  ASSERT_EQ(project_.measurements.size(), 3u);
  EXPECT_EQ(project_.measurements[1].image_id, 2u);
  EXPECT_EQ(project_.measurements[1].point_id, 1u);
  EXPECT_EQ(project_.measurements[2].point_id, 2u);
  // Pixel (10, 20): x = (10 - 499.5) * 0.01, y = (399.5 - 20) * 0.01 mm.
  EXPECT_NEAR(project_.measurements[0].xy_mm.x(), -4.895, 1e-12);
  EXPECT_NEAR(project_.measurements[0].xy_mm.y(), 3.795, 1e-12);
}

TEST_F(GcpListTest, SameNameOtherCoordinates) {
  EXPECT_THAT(testing::InputErrorOf([&] {
                Read(
                    "500200 5316000 310 1 2 a.jpg G7\n"
                    "500200 5316000 311 1 2 b.jpg G7\n");
              }),
              HasSubstr(path_ + ":3: field 'geo_x': point 'G7' has other "
                                "coordinates than on an earlier line"));
}

}  // namespace
}  // namespace aat

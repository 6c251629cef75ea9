// SPDX-License-Identifier: BSD-3-Clause
// Orientation table writer/reader (orientation_io.cc); the atomic write in
// core/atomic_file_test.cc.
#include "core/logging.h"
#include "core/rotation.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aat {
namespace {

using ::testing::HasSubstr;

Project TwoImageProject(const std::string& crs, AngleUnit unit) {
  Project project;
  project.crs = crs;
  project.angle_unit = unit;
  project.frame = MappingFrame::IsLocalCrs(crs)
                      ? MappingFrame::Local()
                      : std::make_shared<MappingFrame>(
                            crs, Eigen::Vector3d(48.0, 9.0, 0.0));
  for (int i = 0; i < 2; ++i) {
    Image image;
    image.image_id = i + 1;
    image.name = i == 0 ? "a.jpg" : "b, c.jpg";  // a name that needs quotes
    project.images.push_back(image);
  }
  return project;
}

std::vector<OrientationRow> Rows() {
  std::vector<OrientationRow> rows(2);
  rows[0].image_id = 1;
  rows[0].eo.center_in_mapping =
      Eigen::Vector3d(123.456789012345, -987.6, 1500.25);
  rows[0].eo.mapping_from_camera = RotationFromOpk(0.01, -0.02, 1.2345678901);
  rows[1].image_id = 2;
  rows[1].eo.center_in_mapping = Eigen::Vector3d(-1.0 / 3.0, 2.0 / 7.0, 999.0);
  rows[1].eo.mapping_from_camera = RotationFromOpk(-0.3, 0.4, -2.9);
  Eigen::Matrix<double, 6, 1> sigma;
  sigma << 0.01, 0.02, 0.03, 1e-5, 2e-5, 3e-5;
  rows[1].sigma = sigma;
  return rows;
}

TEST(OrientationTable, WriteAndReadRoundTrip) {
  for (const AngleUnit unit :
       {AngleUnit::DEG, AngleUnit::GON, AngleUnit::RAD}) {
    testing::TempDir dir;
    const Project project = TwoImageProject("EPSG:32632", unit);
    const std::string path = dir / "orientation.csv";
    WriteOrientationTable(path, project, Rows());
    const std::vector<OrientationRow> back =
        ReadOrientationTable(path, project);
    ASSERT_EQ(back.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(back[i].image_id, Rows()[i].image_id);
      EXPECT_LT((back[i].eo.center_in_mapping - Rows()[i].eo.center_in_mapping)
                    .norm(),
                1e-9);
      EXPECT_LT(
          (back[i].eo.mapping_from_camera - Rows()[i].eo.mapping_from_camera)
              .norm(),
          1e-12);
    }
    EXPECT_FALSE(back[0].sigma.has_value());
    ASSERT_TRUE(back[1].sigma.has_value());
    EXPECT_LT((*back[1].sigma - *Rows()[1].sigma).norm(), 1e-15);
  }
}

// The written values are the hand-derivable ones: omega, phi, kappa in the
// project's unit; CRS columns = frame->CrsFromMapping; empty sigma columns.
TEST(OrientationTable, ColumnsAndUnits) {
  testing::TempDir dir;
  const Project project = TwoImageProject("EPSG:32632", AngleUnit::GON);
  const std::string path = dir / "orientation.csv";
  std::vector<OrientationRow> rows = Rows();
  rows[0].eo.mapping_from_camera = RotationFromOpk(0.0, 0.0, kPi / 2);
  WriteOrientationTable(path, project, rows);
  const CsvTable table = CsvTable::Read(path, {});
  EXPECT_EQ(table.columns(),
            (std::vector<std::string>{"image",
                                      "X0",
                                      "Y0",
                                      "Z0",
                                      "X0_m",
                                      "Y0_m",
                                      "Z0_m",
                                      "omega",
                                      "phi",
                                      "kappa",
                                      "sigma_X0",
                                      "sigma_Y0",
                                      "sigma_Z0",
                                      "sigma_omega",
                                      "sigma_phi",
                                      "sigma_kappa"}));
  EXPECT_EQ(table.GetString(1, "image"), "b, c.jpg");
  EXPECT_NEAR(table.GetDouble(0, "kappa"), 100.0, 1e-12);  // pi/2 = 100 gon
  EXPECT_EQ(table.GetDouble(0, "X0_m"), 123.456789012345);
  const Eigen::Vector3d in_crs =
      project.frame->CrsFromMapping(rows[0].eo.center_in_mapping);
  EXPECT_EQ(table.GetDouble(0, "X0"), in_crs.x());
  EXPECT_EQ(table.GetDouble(0, "Z0"), in_crs.z());
  EXPECT_TRUE(table.IsEmpty(0, "sigma_kappa"));
  // sigma_omega 1e-5 rad in gon.
  EXPECT_NEAR(table.GetDouble(1, "sigma_omega"), 1e-5 * 200 / kPi, 1e-18);
}

TEST(OrientationTable, ReadErrors) {
  testing::TempDir dir;
  const Project project = TwoImageProject("local", AngleUnit::DEG);
  const std::string path = dir / "orientation.csv";
  const auto error_of = [&](const std::string& text) -> std::string {
    testing::WriteTextFile(path, text);
    try {
      ReadOrientationTable(path, project);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string header = "image,X0_m,Y0_m,Z0_m,omega,phi,kappa\n";
  EXPECT_THAT(error_of(header + "x.jpg,1,2,3,0,0,0\n"),
              HasSubstr(path + ":2: field 'image': unknown image 'x.jpg'"));
  EXPECT_THAT(error_of(header + "a.jpg,1,2,3,0,0,0\na.jpg,1,2,3,0,0,0\n"),
              HasSubstr(path + ":3: field 'image': duplicate image name"));
  EXPECT_THAT(error_of(header + "a.jpg,1,2,3,0,nan,0\n"),
              HasSubstr(path + ":2: field 'phi'"));
  EXPECT_THAT(error_of(header + "a.jpg,1,2,3,0,0\n"),
              HasSubstr(path + ":2: field 'kappa': wrong number of fields"));
  EXPECT_THAT(error_of("image,X0_m,Y0_m,omega,phi,kappa\n"),
              HasSubstr(path + ":1: field 'Z0_m'"));
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// MeasurementFromPixel and ReadImageMeasurementsCsv
// (io/image_measurements_reader.cc) on their own: the pixel to image
// conversion by hand, sigmas, tie-point ids (the errors through LoadProject
// in project_reader_test.cc).
#include "io/image_measurements_reader.h"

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

// testing::TwoImageProject with ground point P1.
Project SmallProject() {
  Project project = testing::TwoImageProject();
  GroundPoint point;
  point.point_id = 1;
  point.name = "P1";
  project.ground_points.push_back(point);
  return project;
}

TEST(MeasurementFromPixel, HandDerivedImageCoordinates) {
  const Project project = SmallProject();
  std::string failed;
  const MeasurementFailFn fail = [&](const std::string& field,
                                     const std::string& what) {
    failed += field + ": " + what + ";";
  };
  // The image centre, (W-1)/2 and (H-1)/2, is x' = y' = 0.
  const ImageMeasurement centre = MeasurementFromPixel(
      project, project.images[1], 4, Eigen::Vector2d(499.5, 399.5), 0.5, fail);
  EXPECT_EQ(centre.image_id, 2u);
  EXPECT_EQ(centre.point_id, 4u);
  EXPECT_NEAR(centre.xy_mm.norm(), 0.0, 1e-15);
  EXPECT_NEAR(centre.sigma_mm, 0.005, 1e-15);  // 0.5 px of 0.01 mm
  // The top-left pixel: x' = -499.5 p, y' = +399.5 p; no sigma: 0.
  const ImageMeasurement corner = MeasurementFromPixel(
      project, project.images[0], 1, Eigen::Vector2d(0.0, 0.0), {}, fail);
  EXPECT_NEAR(corner.xy_mm.x(), -4.995, 1e-12);
  EXPECT_NEAR(corner.xy_mm.y(), 3.995, 1e-12);
  EXPECT_EQ(corner.sigma_mm, 0.0);
  EXPECT_EQ(failed, "");
  // Outside the image by more than half a pixel.
  MeasurementFromPixel(
      project, project.images[0], 1, Eigen::Vector2d(999.6, 0.0), {}, fail);
  EXPECT_EQ(failed, "col: outside the image (width 1000 px);");
  failed.clear();
  MeasurementFromPixel(
      project, project.images[0], 1, Eigen::Vector2d(0.0, -0.6), {}, fail);
  EXPECT_EQ(failed, "row: outside the image (height 800 px);");
}

TEST(ReadImageMeasurementsCsv, TiePointIdsInOrderOfFirstAppearance) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "ties.csv",
                         "image,point,col,row\n"
                         "a.jpg,t9,1,1\n"
                         "b.jpg,t3,2,2\n"
                         "b.jpg,t9,3,3\n");
  const Project project = SmallProject();
  std::vector<ImageMeasurement> ties;
  ReadImageMeasurementsCsv(dir / "ties.csv", true, project, &ties);
  ASSERT_EQ(ties.size(), 3u);
  EXPECT_EQ(ties[0].point_id, 1u);
  EXPECT_EQ(ties[1].point_id, 2u);
  EXPECT_EQ(ties[2].point_id, 1u);
  EXPECT_EQ(ties[2].image_id, 2u);
}

TEST(ReadImageMeasurementsCsv, GroundPointsMustBeKnown) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "meas.csv",
                         "image,point,col,row,sigma_px\n"
                         "a.jpg,P1,100,50,0.25\n");
  const Project project = SmallProject();
  std::vector<ImageMeasurement> measurements;
  ReadImageMeasurementsCsv(dir / "meas.csv", false, project, &measurements);
  ASSERT_EQ(measurements.size(), 1u);
  EXPECT_EQ(measurements[0].point_id, 1u);
  EXPECT_NEAR(measurements[0].sigma_mm, 0.0025, 1e-15);
  testing::WriteTextFile(dir / "bad.csv",
                         "image,point,col,row\n"
                         "a.jpg,Q,100,50\n");
  EXPECT_THAT(
      testing::InputErrorOf([&] {
        ReadImageMeasurementsCsv(
            dir / "bad.csv", false, project, &measurements);
      }),
      HasSubstr(dir / "bad.csv" + ":2: field 'point': unknown point 'Q'"));
}

}  // namespace
}  // namespace aat

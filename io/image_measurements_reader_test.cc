// SPDX-License-Identifier: BSD-3-Clause
// MeasurementFromPixel, ReadImageMeasurementsCsv and ReadTieMeasurements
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

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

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

// Two images of a 101 x 81 px camera with 0.01 mm pixels: pixel (50, 40) is
// the image centre.
Project TwoImages() {
  Project project = testing::TwoImageProject();
  project.cameras[1].width_px = 101;
  project.cameras[1].height_px = 81;
  return project;
}

constexpr char kHeader[] = "image,point,col,row,sigma_px\n";

TEST(ReadTieMeasurements, IdsInOrderOfFirstAppearanceAndMillimetres) {
  testing::TempDir dir;
  const std::string path = dir / "tiepoints_image.csv";
  testing::WriteTextFile(path,
                         std::string("# comment\n") + kHeader +
                             "a.jpg,p7,50,40,\n"
                             "b.jpg,p7,60,30,0.5\n"
                             "b.jpg,p2,0,0,\n");
  const Project project = TwoImages();
  std::vector<std::string> names;
  const std::vector<ImageMeasurement> m =
      ReadTieMeasurements(path, project, &names);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(names, (std::vector<std::string>{"p7", "p2"}));
  EXPECT_EQ(m[0].image_id, 1u);
  EXPECT_EQ(m[0].point_id, 1u);
  EXPECT_EQ(m[1].image_id, 2u);
  EXPECT_EQ(m[1].point_id, 1u);
  EXPECT_EQ(m[2].point_id, 2u);
  EXPECT_EQ(m[0].xy_mm, Eigen::Vector2d(0.0, 0.0));
  EXPECT_NEAR(m[1].xy_mm.x(), 0.1, 1e-12);
  EXPECT_NEAR(m[1].xy_mm.y(), 0.1, 1e-12);
  EXPECT_NEAR(m[2].xy_mm.x(), -0.5, 1e-12);
  EXPECT_NEAR(m[2].xy_mm.y(), 0.4, 1e-12);
  // No sigma_px: the project's image sigma (0); else pixels times pitch.
  EXPECT_EQ(m[0].sigma_mm, 0.0);
  EXPECT_NEAR(m[1].sigma_mm, 0.005, 1e-15);
}

TEST(ReadTieMeasurements, WithoutSigmaColumnAndAfterNamesGiven) {
  testing::TempDir dir;
  const std::string path = dir / "tie_measurements.csv";
  testing::WriteTextFile(path, "point,image,row,col\nq,b.jpg,1,2\n");
  std::vector<std::string> names = {"earlier"};
  const std::vector<ImageMeasurement> m =
      ReadTieMeasurements(path, TwoImages(), &names);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].point_id, 2u);
  EXPECT_EQ(names, (std::vector<std::string>{"earlier", "q"}));
}

TEST(ReadTieMeasurements, EachBadLineNamedByFileLineAndField) {
  testing::TempDir dir;
  const std::string path = dir / "ties.csv";
  const Project project = TwoImages();
  struct Case {
    std::string body;
    std::string where;  // "path:line: field 'x'"
    std::string why;
  };
  const std::vector<Case> cases = {
      {"c.jpg,p,1,2,\n", ":2: field 'image'", "unknown image 'c.jpg'"},
      {"a.jpg,p,1,2,\nb.jpg,p,x,2,\n", ":3: field 'col'", ""},
      {"a.jpg,p,1,,\n", ":2: field 'row'", "empty"},
      {"a.jpg,,1,2,\n", ":2: field 'point'", "empty"},
      {"a.jpg,p,1,2,nan\n", ":2: field 'sigma_px'", ""},
      {"a.jpg,p,1,2\n", ":2", ""},
      // The checks every image measurement gets (ReadImageMeasurementsCsv).
      {"a.jpg,p,1,2,\nb.jpg,p,1,2,\na.jpg,p,3,4,\n",
       ":4: field 'point'",
       "point 'p' measured twice in image 'a.jpg' (first on line 2)"},
      {"a.jpg,p,1,2,0\n", ":2: field 'sigma_px'", "must be > 0"},
      {"a.jpg,p,1,2,-1\n", ":2: field 'sigma_px'", "must be > 0"},
      {"a.jpg,p,100.6,2,\n", ":2: field 'col'", "outside the image"},
      {"a.jpg,p,1,-0.6,\n", ":2: field 'row'", "outside the image"},
  };
  for (const Case& c : cases) {
    testing::WriteTextFile(path, kHeader + c.body);
    std::vector<std::string> names;
    EXPECT_THAT([&] { ReadTieMeasurements(path, project, &names); },
                ThrowsMessage<InputError>(
                    AllOf(HasSubstr(path + c.where), HasSubstr(c.why))))
        << c.body;
  }
  testing::WriteTextFile(path, "image,point,col,row,extra\n");
  std::vector<std::string> names;
  EXPECT_THAT([&] { ReadTieMeasurements(path, project, &names); },
              ThrowsMessage<InputError>(HasSubstr(path + ":1: field 'extra'")));
  testing::WriteTextFile(path, "image,point,col\na.jpg,p,1\n");
  EXPECT_THAT([&] { ReadTieMeasurements(path, project, &names); },
              ThrowsMessage<InputError>(HasSubstr(
                  path + ":1: field 'row': required column is missing")));
  EXPECT_THAT(
      [&] { ReadTieMeasurements(dir / "missing.csv", project, &names); },
      ThrowsMessage<InputError>(HasSubstr(dir / "missing.csv")));
}

}  // namespace
}  // namespace aat

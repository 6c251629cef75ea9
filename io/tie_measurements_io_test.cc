// SPDX-License-Identifier: BSD-3-Clause
#include "io/tie_measurements_io.h"

#include "core/logging.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aat {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Two images of a 101 x 81 px camera with 0.01 mm pixels: pixel (50, 40) is
// the image centre.
Project TwoImages() {
  Project project;
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = 10.0;
  camera.pixel_pitch_mm = 0.01;
  camera.width_px = 101;
  camera.height_px = 81;
  project.cameras[1] = camera;
  for (const char* name : {"a.jpg", "b.jpg"}) {
    Image image;
    image.image_id = static_cast<ImageId>(project.images.size() + 1);
    image.camera_id = 1;
    image.name = name;
    project.images.push_back(image);
  }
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
      {"c.jpg,p,1,2,\n", ":2: field 'image'", "unknown image c.jpg"},
      {"a.jpg,p,1,2,\nb.jpg,p,x,2,\n", ":3: field 'col'", ""},
      {"a.jpg,p,1,,\n", ":2: field 'row'", "empty"},
      {"a.jpg,,1,2,\n", ":2: field 'point'", "empty"},
      {"a.jpg,p,1,2,nan\n", ":2: field 'sigma_px'", ""},
      {"a.jpg,p,1,2\n", ":2", ""},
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

TEST(ReadTiePointObjectCsv, PointsByLabel) {
  testing::TempDir dir;
  const std::string path = dir / "tiepoints_object.csv";
  testing::WriteTextFile(path,
                         "point,X_m,Y_m,Z_m,rays,max_angle_deg,rms_px\n"
                         "1,10.5,20.25,3.0,2,12.0,0.4\n"
                         "7,1,2,3,4,5,6\n");
  const auto points = ReadTiePointObjectCsv(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points.at("1").position_in_mapping,
            Eigen::Vector3d(10.5, 20.25, 3.0));
  EXPECT_DOUBLE_EQ(points.at("1").rms_px, 0.4);
  EXPECT_DOUBLE_EQ(points.at("7").rms_px, 6.0);
}

TEST(ReadTiePointObjectCsv, EachBadLineNamedByFileLineAndField) {
  testing::TempDir dir;
  const std::string path = dir / "tiepoints_object.csv";
  const std::string header = "point,X_m,Y_m,Z_m,rays,max_angle_deg,rms_px\n";
  testing::WriteTextFile(path, header + "1,10.5,x,3.0,2,12.0,0.4\n");
  EXPECT_THAT([&] { ReadTiePointObjectCsv(path); },
              ThrowsMessage<InputError>(HasSubstr(path + ":2: field 'Y_m'")));
  testing::WriteTextFile(path, header + "1,1,2,3,2,12.0,\n");
  EXPECT_THAT(
      [&] { ReadTiePointObjectCsv(path); },
      ThrowsMessage<InputError>(HasSubstr(path + ":2: field 'rms_px'")));
  testing::WriteTextFile(path,
                         header + "1,1,2,3,2,12.0,0.4\n\n1,1,2,3,2,12.0,0.4\n");
  EXPECT_THAT([&] { ReadTiePointObjectCsv(path); },
              ThrowsMessage<InputError>(
                  HasSubstr(path + ":4: field 'point': repeated point 1")));
}

}  // namespace
}  // namespace aat

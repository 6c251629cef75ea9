// SPDX-License-Identifier: BSD-3-Clause
// ReadProjectYaml and ApplyCheckPoints (io/project_yaml.cc): what
// project.yaml hands to the readers of the files it names, beyond the
// Project's own fields (those and every error are checked through
// LoadProject in project_reader_test.cc).
#include "io/project_yaml.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "io/exif_reader.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace aat {
namespace {

using ::testing::HasSubstr;

constexpr char kCameras[] =
    "cameras:\n"
    "  - {id: 3, camera_constant_mm: 10, pixel_pitch_mm: 0.005,\n"
    "     image_size_px: [100, 80]}\n"
    "  - {id: 2, camera_constant_mm: 12, pixel_pitch_mm: 0.005,\n"
    "     image_size_px: [100, 80]}\n";

TEST(ReadProjectYaml, LocalProjectSettings) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "gnss.csv", "image,time\n");
  testing::WriteTextFile(dir / "project.yaml",
                         std::string("crs: local\n"
                                     "gnss_imu: gnss.csv\n"
                                     "geo: none\n"
                                     "mounting: {preset: dji_gimbal}\n"
                                     "stochastic_model:\n"
                                     "  gnss_sigma_m: [0.1, 0.1, 0.2]\n") +
                             kCameras);
  Project project;
  const ProjectYaml settings = ReadProjectYaml(dir / "project.yaml", &project);
  EXPECT_EQ(settings.crs, nullptr);
  EXPECT_FALSE(settings.origin.has_value());
  EXPECT_TRUE(settings.geo_disabled);
  EXPECT_TRUE(settings.geo_path.empty());
  EXPECT_TRUE(settings.calibration_path.empty());
  // The first camera of the list, not the smallest id.
  EXPECT_EQ(settings.first_camera_id, 3u);
  EXPECT_TRUE(settings.mounting_given);
  EXPECT_TRUE(settings.gnss_sigma_given);
  EXPECT_FALSE(settings.imu_sigma_given);
  EXPECT_FALSE(settings.image_sigma_given);
  EXPECT_EQ(settings.yaml.path(), dir / "project.yaml");
  // The Project's own fields.
  EXPECT_EQ(project.path, dir / "project.yaml");
  EXPECT_EQ(project.base_dir, dir.path());
  EXPECT_EQ(project.gnss_imu_path, dir / "gnss.csv");
  EXPECT_EQ(project.cameras.size(), 2u);
  EXPECT_EQ(project.nominal_body_from_camera, DjiGimbalFromCamera());
}

TEST(ReadProjectYaml, GeodeticProjectSettings) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "images/readme.txt", "");
  testing::WriteTextFile(dir / "geo.txt", "EPSG:4326\n");
  testing::WriteTextFile(dir / "calibration.yaml", "");
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:32632\n"
                         "origin: [48.0, 9.0, 100.0]\n"
                         "images: images\n"
                         "geo: geo.txt\n"
                         "calibration: calibration.yaml\n"
                         "stochastic_model:\n"
                         "  imu_sigma_deg: [1, 1, 2]\n"
                         "  image_sigma_um: 2\n");
  Project project;
  const ProjectYaml settings = ReadProjectYaml(dir / "project.yaml", &project);
  ASSERT_NE(settings.crs, nullptr);
  EXPECT_EQ(settings.crs->crs(), "EPSG:32632");
  ASSERT_TRUE(settings.origin.has_value());
  EXPECT_EQ(*settings.origin, Eigen::Vector3d(48.0, 9.0, 100.0));
  EXPECT_EQ(settings.geo_path, dir / "geo.txt");
  EXPECT_FALSE(settings.geo_disabled);
  EXPECT_EQ(settings.calibration_path, dir / "calibration.yaml");
  EXPECT_EQ(settings.first_camera_id, kInvalidCameraId);  // no `cameras`
  EXPECT_FALSE(settings.mounting_given);
  EXPECT_FALSE(settings.gnss_sigma_given);
  EXPECT_TRUE(settings.imu_sigma_given);
  EXPECT_TRUE(settings.image_sigma_given);
  EXPECT_EQ(project.images_dir, dir / "images");
}

TEST(ApplyCheckPoints, RolesAndUnknownNames) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "gnss.csv", "image,time\n");
  testing::WriteTextFile(dir / "project.yaml",
                         std::string("crs: local\n"
                                     "gnss_imu: gnss.csv\n"
                                     "check_points: [P2]\n") +
                             kCameras);
  Project project;
  const ProjectYaml settings = ReadProjectYaml(dir / "project.yaml", &project);
  project.ground_points.resize(2);
  project.ground_points[0].name = "P1";
  project.ground_points[1].name = "P2";
  ApplyCheckPoints(settings, &project);
  EXPECT_EQ(project.ground_points[0].role, GroundPointRole::CONTROL);
  EXPECT_EQ(project.ground_points[1].role, GroundPointRole::CHECK);
  // A name that is no ground point: at its line of project.yaml.
  project.ground_points[1].name = "P3";
  EXPECT_THAT(
      testing::InputErrorOf([&] { ApplyCheckPoints(settings, &project); }),
      HasSubstr(dir / "project.yaml" +
                ":3: field 'check_points[0]': unknown ground point "
                "'P2'"));
}

}  // namespace
}  // namespace aat

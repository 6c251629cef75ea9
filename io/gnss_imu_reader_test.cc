// SPDX-License-Identifier: BSD-3-Clause
// ReadGnssImuCsv (io/gnss_imu_reader.cc) on its own: default camera, angle
// unit, per-row sigmas and empty fields (the rest, and the errors, through
// LoadProject in project_reader_test.cc).
#include "io/gnss_imu_reader.h"

#include "core/logging.h"
#include "core/units.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace aat {
namespace {

using ::testing::HasSubstr;

Project TwoCameraProject() {
  Project project;
  project.angle_unit = AngleUnit::GON;
  for (CameraId id : {5u, 7u}) {
    Camera camera;
    camera.camera_id = id;
    project.cameras[id] = camera;
  }
  return project;
}

TEST(ReadGnssImuCsv, RowsCamerasAnglesAndSigmas) {
  testing::TempDir dir;
  testing::WriteTextFile(
      dir / "gnss.csv",
      "image,time,X,Y,Z,roll,pitch,yaw,camera,sigma_roll,sigma_pitch,"
      "sigma_yaw\n"
      "a.jpg,1.5,10,20,30,100,0,-50,,,,\n"
      "b.jpg,2,,,,,,,7,1,2,4\n");
  Project project = TwoCameraProject();
  std::vector<PendingPosition> positions;
  ReadGnssImuCsv(dir / "gnss.csv", nullptr, 5, &project, &positions);
  ASSERT_EQ(project.images.size(), 2u);
  ASSERT_EQ(positions.size(), 2u);
  const Image& a = project.images[0];
  const Image& b = project.images[1];
  EXPECT_EQ(a.image_id, 1u);
  EXPECT_EQ(b.image_id, 2u);
  EXPECT_EQ(a.name, "a.jpg");
  EXPECT_EQ(a.time_s, 1.5);
  EXPECT_EQ(a.camera_id, 5u);  // no camera given: the default
  EXPECT_EQ(b.camera_id, 7u);
  EXPECT_TRUE(a.gnss_imu.has_position && a.gnss_imu.has_attitude);
  EXPECT_EQ(positions[0].in_crs, Eigen::Vector3d(10.0, 20.0, 30.0));
  EXPECT_EQ(a.gnss_imu.position_in_crs, Eigen::Vector3d(10.0, 20.0, 30.0));
  // gon: 100 gon = pi/2, -50 gon = -pi/4.
  EXPECT_NEAR(a.gnss_imu.roll_pitch_yaw_rad.x(), kPi / 2, 1e-15);
  EXPECT_NEAR(a.gnss_imu.roll_pitch_yaw_rad.z(), -kPi / 4, 1e-15);
  EXPECT_FALSE(a.gnss_imu.attitude_sigma_rad.has_value());
  // Empty position and angles: neither observed.
  EXPECT_FALSE(b.gnss_imu.has_position || b.gnss_imu.has_attitude);
  ASSERT_TRUE(b.gnss_imu.attitude_sigma_rad.has_value());
  EXPECT_LT((*b.gnss_imu.attitude_sigma_rad -
             Eigen::Vector3d(1.0, 2.0, 4.0) * kPi / 200.0)
                .norm(),
            1e-15);
  EXPECT_FALSE(project.strip_options.from_column);
}

TEST(ReadGnssImuCsv, StripColumnAndUnknownCamera) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "gnss.csv",
                         "image,time,X,Y,Z,roll,pitch,yaw,strip\n"
                         "a.jpg,0,1,2,3,0,0,0,4\n");
  Project project = TwoCameraProject();
  std::vector<PendingPosition> positions;
  ReadGnssImuCsv(dir / "gnss.csv", nullptr, 5, &project, &positions);
  EXPECT_TRUE(project.strip_options.from_column);
  EXPECT_EQ(project.images[0].strip_id, 4u);
  testing::WriteTextFile(dir / "bad.csv",
                         "image,time,X,Y,Z,roll,pitch,yaw,camera\n"
                         "a.jpg,0,1,2,3,0,0,0,9\n");
  Project other = TwoCameraProject();
  EXPECT_THAT(testing::InputErrorOf([&] {
                ReadGnssImuCsv(dir / "bad.csv", nullptr, 5, &other, &positions);
              }),
              HasSubstr(dir / "bad.csv" +
                        ":2: field 'camera': unknown camera id 9 (not in "
                        "the project's cameras)"));
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// EXIF/XMP of drone JPEGs (exif_reader.cc): synthetic JPEGs with hand-chosen
// tags, the real DJI images of ../shared/data/brighton_beach (skipped when
// absent), and LoadProject on an image folder without a GNSS/IMU file.
#include "io/exif_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <exiv2/exiv2.hpp>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/logging.h"
#include "core/rotation.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "tests/test_utils.h"

namespace aat {
namespace {

using ::testing::HasSubstr;

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // Exiv2 auto_ptr

// Writes a minimal JPEG (SOI, EOI) carrying the given EXIF and DJI XMP tags.
void WriteTaggedJpeg(const std::string& path,
                     const std::map<std::string, std::string>& exif_tags,
                     const std::map<std::string, std::string>& dji_tags) {
  std::filesystem::create_directories(
      std::filesystem::path(path).parent_path());
  {
    std::ofstream out(path, std::ios::binary);
    const char bytes[] = {'\xFF', '\xD8', '\xFF', '\xD9'};
    out.write(bytes, sizeof(bytes));
  }
  Exiv2::XmpParser::initialize();
  Exiv2::XmpProperties::registerNs("http://www.dji.com/drone-dji/1.0/",
                                   "drone-dji");
  Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path);
  image->readMetadata();
  for (const auto& [key, value] : exif_tags) {
    Exiv2::Exifdatum& datum = image->exifData()[key];
    datum.setValue(value);
  }
  for (const auto& [key, value] : dji_tags) {
    image->xmpData()["Xmp.drone-dji." + key] = value;
  }
  image->writeMetadata();
}

#pragma GCC diagnostic pop

std::map<std::string, std::string> DroneExif(const std::string& lat_dms,
                                             const std::string& time) {
  return {{"Exif.Image.Make", "DJI"},
          {"Exif.Image.Model", "FC300S"},
          {"Exif.Photo.PixelXDimension", "4000"},
          {"Exif.Photo.PixelYDimension", "2250"},
          {"Exif.Photo.FocalLength", "361/100"},
          {"Exif.Photo.FocalLengthIn35mmFilm", "20"},
          {"Exif.Photo.DateTimeOriginal", time},
          {"Exif.GPSInfo.GPSLatitudeRef", "S"},
          {"Exif.GPSInfo.GPSLatitude", lat_dms},
          {"Exif.GPSInfo.GPSLongitudeRef", "W"},
          {"Exif.GPSInfo.GPSLongitude", "91/1 59/1 404156/10000"},
          {"Exif.GPSInfo.GPSAltitudeRef", "0"},
          {"Exif.GPSInfo.GPSAltitude", "198309/1000"}};
}

std::map<std::string, std::string> DroneXmp(const std::string& yaw) {
  return {{"GimbalRollDegree", "+0.00"},
          {"GimbalPitchDegree", "-89.90"},
          {"GimbalYawDegree", yaw},
          {"FlightRollDegree", "+3.00"},
          {"FlightPitchDegree", "+1.80"},
          {"FlightYawDegree", "+46.00"},
          {"RelativeAltitude", "+39.80"}};
}

TEST(SecondsFromExifDateTime, Nominal) {
  // 1970-01-02 00:00:01 is 86401 s; 2016-06-23 is day 16975 since 1970
  // (46 years with 11 leap days: 46 * 365 + 11 = 16801, plus 174 days from
  // Jan 1 to Jun 23 in a leap year).
  EXPECT_EQ(SecondsFromExifDateTime("1970:01:02 00:00:01"), 86401.0);
  EXPECT_EQ(SecondsFromExifDateTime("2016:06:23 16:31:59"),
            16975.0 * 86400 + 16 * 3600 + 31 * 60 + 59);
  EXPECT_FALSE(SecondsFromExifDateTime("2016-06-23 16:31:59").has_value());
  EXPECT_FALSE(SecondsFromExifDateTime("2016:13:23 16:31:59").has_value());
}

TEST(ReadImageMetadata, SyntheticDroneJpeg) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  WriteTaggedJpeg(path,
                  DroneExif("46/1 50/1 333855/10000", "2016:06:23 16:31:59"),
                  DroneXmp("+45.00"));
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_EQ(m.make, "DJI");
  EXPECT_EQ(m.model, "FC300S");
  EXPECT_EQ(m.width_px, 4000);
  EXPECT_EQ(m.height_px, 2250);
  ASSERT_TRUE(m.focal_length_mm && m.focal_length_35mm_mm);
  EXPECT_DOUBLE_EQ(*m.focal_length_mm, 3.61);
  EXPECT_EQ(*m.focal_length_35mm_mm, 20.0);
  ASSERT_TRUE(m.lat_lon_h.has_value());
  // 46 deg 50' 33.3855" S, 91 deg 59' 40.4156" W, by hand.
  EXPECT_NEAR(m.lat_lon_h->x(), -(46 + 50 / 60.0 + 33.3855 / 3600), 1e-12);
  EXPECT_NEAR(m.lat_lon_h->y(), -(91 + 59 / 60.0 + 40.4156 / 3600), 1e-12);
  EXPECT_NEAR(m.lat_lon_h->z(), 198.309, 1e-12);
  ASSERT_TRUE(m.gimbal_roll_pitch_yaw_deg && m.flight_roll_pitch_yaw_deg);
  EXPECT_EQ(*m.gimbal_roll_pitch_yaw_deg, Eigen::Vector3d(0.0, -89.9, 45.0));
  EXPECT_EQ(*m.flight_roll_pitch_yaw_deg, Eigen::Vector3d(3.0, 1.8, 46.0));
  EXPECT_EQ(m.relative_altitude_m, 39.8);
  EXPECT_EQ(m.time_s, SecondsFromExifDateTime("2016:06:23 16:31:59"));
  // Camera: sensor width 36 mm * 3.61 / 20 = 6.498 mm over 4000 px.
  const std::optional<Camera> camera = CameraFromMetadata(m);
  ASSERT_TRUE(camera.has_value());
  EXPECT_DOUBLE_EQ(camera->camera_constant_mm, 3.61);
  EXPECT_NEAR(camera->pixel_pitch_mm, 6.498 / 4000, 1e-15);
  EXPECT_EQ(camera->width_px, 4000);
  EXPECT_EQ(camera->name, "FC300S");
}

TEST(ReadImageMetadata, NotAnImage) {
  testing::TempDir dir;
  const std::string path = dir / "broken.JPG";
  testing::WriteTextFile(path, "image,time\nthis is a CSV, not a JPEG\n");
  try {
    ReadImageMetadata(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": field 'image': cannot read"));
  }
}

TEST(ReadImageMetadata, MalformedTag) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  std::map<std::string, std::string> xmp = DroneXmp("abc");
  WriteTaggedJpeg(path, DroneExif("46/1 50/1 0/1", "2016:06:23 16:31:59"), xmp);
  try {
    ReadImageMetadata(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr(path + ": field 'Xmp.drone-dji.GimbalYawDegree'"));
  }
}

// A drone folder runs without any CSV: cameras, positions, attitudes and
// strips come from the images.
TEST(LoadProjectFromExif, SyntheticFolder) {
  testing::TempDir dir;
  const char* lats[3] = {"46/1 50/1 0/1", "46/1 50/1 1/1", "46/1 50/1 2/1"};
  const char* times[3] = {
      "2016:06:23 16:31:59", "2016:06:23 16:32:06", "2016:06:23 16:32:13"};
  const char* yaws[3] = {"+45.00", "+44.00", "-135.00"};  // turn before the 3rd
  for (int i = 0; i < 3; ++i) {
    WriteTaggedJpeg(dir / ("imgs/DJI_000" + std::to_string(3 - i) + ".JPG"),
                    DroneExif(lats[i], times[i]),
                    DroneXmp(yaws[i]));
  }
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: imgs\n");
  const Project project = LoadProject(dir / "project.yaml");
  ASSERT_EQ(project.images.size(), 3u);
  // File-name order: DJI_0001 (the third written, latitude 46 50' 2" S).
  EXPECT_EQ(project.images[0].name, "DJI_0001.JPG");
  EXPECT_EQ(project.images[0].image_id, 1u);
  ASSERT_EQ(project.cameras.size(), 1u);
  EXPECT_EQ(project.cameras.begin()->second.width_px, 4000);
  for (const Image& image : project.images) {
    EXPECT_TRUE(image.gnss_imu.has_position && image.gnss_imu.has_attitude);
  }
  EXPECT_NEAR(project.images[0].gnss_imu.position_in_crs.y(),
              -(46 + 50 / 60.0 + 2 / 3600.0),
              1e-12);  // EPSG:4979: lon, lat
  EXPECT_NEAR(project.images[0].gnss_imu.roll_pitch_yaw_rad.z(),
              DegToRad(-135.0),
              1e-15);
  // Gimbal angles are converted to a level body with the aerial mounting
  // (no gimbal lock at pitch -90 deg): a nadir view has roll and pitch near
  // 0 and the gimbal yaw.
  EXPECT_EQ(project.nominal_body_from_camera, DefaultBodyFromCameraMounting());
  const Eigen::Vector3d rpy = project.images[2].gnss_imu.roll_pitch_yaw_rad;
  EXPECT_NEAR(rpy.x(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(rpy.y()), DegToRad(0.1), 1e-12);
  EXPECT_NEAR(rpy.z(), DegToRad(45.0), 1e-12);
  // Consumer-grade default sigmas (docs/project-file.md): GNSS 1.5 / 0.5 m,
  // tilt 1 deg, heading 3 deg, half a pixel.
  EXPECT_EQ(project.stochastic.gnss_sigma_m, Eigen::Vector3d(1.5, 1.5, 0.5));
  EXPECT_NEAR(project.stochastic.imu_sigma_rad.x(), DegToRad(1.0), 1e-15);
  EXPECT_NEAR(project.stochastic.imu_sigma_rad.z(), DegToRad(3.0), 1e-15);
  EXPECT_NEAR(project.stochastic.image_sigma_mm,
              0.5 * project.cameras.begin()->second.pixel_pitch_mm,
              1e-15);
  EXPECT_TRUE(project.cameras.begin()->second.nominal);
  // Take-off height: GNSS height minus RelativeAltitude (198.309 - 39.8 m;
  // the mapping frame's Z is the ellipsoidal height to < 1 mm here).
  ASSERT_TRUE(project.images[0].height_above_takeoff_m.has_value());
  EXPECT_EQ(*project.images[0].height_above_takeoff_m, 39.8);
  EXPECT_NEAR(MeanTerrainHeight(project), 198.309 - 39.8, 1e-3);
  // Strips: DJI_0001 (t = 16:32:13, yaw -135) differs from the others.
  EXPECT_EQ(project.images[1].strip_id, project.images[2].strip_id);
  EXPECT_NE(project.images[0].strip_id, project.images[1].strip_id);
  // Nadir gimbal at yaw 45: the camera looks down, image y' points NE; the
  // same rotation as the raw gimbal angles with the dji_gimbal mounting.
  const Eigen::Matrix3d r = project.images[2].gnss_imu.mapping_from_nav *
                            RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()) *
                            project.nominal_body_from_camera;
  Eigen::Matrix3d dji_gimbal;
  dji_gimbal << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  EXPECT_LT((r - project.images[2].gnss_imu.mapping_from_nav *
                     RotationFromRollPitchYaw(
                         0.0, DegToRad(-89.9), DegToRad(45.0)) *
                     dji_gimbal)
                .norm(),
            1e-12);
  EXPECT_GT(r(2, 2), 0.99);  // z' nearly up, i.e. looking down
  EXPECT_NEAR(r(0, 1), std::sin(kPi / 4), 0.01);  // y' east component
  EXPECT_NEAR(r(1, 1), std::cos(kPi / 4), 0.01);  // y' north component
}

TEST(LoadProjectFromExif, UnreadableImage) {
  testing::TempDir dir;
  WriteTaggedJpeg(dir / "imgs/DJI_0001.JPG",
                  DroneExif("46/1 50/1 0/1", "2016:06:23 16:31:59"),
                  DroneXmp("+45.00"));
  testing::WriteTextFile(dir / "imgs/DJI_0002.JPG", "not a JPEG");
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: imgs\n");
  try {
    LoadProject(dir / "project.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(
        e.what(),
        HasSubstr(dir / "imgs/DJI_0002.JPG" + ": field 'image': cannot read"));
  }
}

// The real DJI images against the values exiftool extracted
// (exif_pose_metadata.csv, README there).
TEST(ReadImageMetadata, BrightonBeach) {
  const std::string data = testing::SharedDataDir();
  const std::string folder = data + "/brighton_beach";
  if (data.empty() || !std::filesystem::is_directory(folder + "/images")) {
    GTEST_SKIP() << "../shared/data/brighton_beach is absent";
  }
  const CsvTable table = CsvTable::Read(folder + "/exif_pose_metadata.csv", {});
  ASSERT_EQ(table.NumRows(), 18u);
  for (size_t row = 0; row < table.NumRows(); ++row) {
    const std::string file = table.GetString(row, "file");
    SCOPED_TRACE(file);
    const ImageMetadata m = ReadImageMetadata(folder + "/images/" + file);
    EXPECT_EQ(m.width_px, table.GetInteger(row, "width"));
    EXPECT_EQ(m.height_px, table.GetInteger(row, "height"));
    ASSERT_TRUE(m.lat_lon_h.has_value());
    // exiftool prints 15 significant digits.
    EXPECT_NEAR(m.lat_lon_h->x(), table.GetDouble(row, "lat"), 1e-12);
    EXPECT_NEAR(m.lat_lon_h->y(), table.GetDouble(row, "lon"), 1e-12);
    EXPECT_NEAR(m.lat_lon_h->z(), table.GetDouble(row, "gps_alt_m"), 1e-9);
    ASSERT_TRUE(m.gimbal_roll_pitch_yaw_deg && m.flight_roll_pitch_yaw_deg);
    EXPECT_EQ(m.gimbal_roll_pitch_yaw_deg->x(),
              table.GetDouble(row, "gimbal_roll"));
    EXPECT_EQ(m.gimbal_roll_pitch_yaw_deg->y(),
              table.GetDouble(row, "gimbal_pitch"));
    EXPECT_EQ(m.gimbal_roll_pitch_yaw_deg->z(),
              table.GetDouble(row, "gimbal_yaw"));
    EXPECT_EQ(m.flight_roll_pitch_yaw_deg->x(),
              table.GetDouble(row, "flight_roll"));
    EXPECT_EQ(m.flight_roll_pitch_yaw_deg->y(),
              table.GetDouble(row, "flight_pitch"));
    EXPECT_EQ(m.flight_roll_pitch_yaw_deg->z(),
              table.GetDouble(row, "flight_yaw"));
    EXPECT_EQ(m.relative_altitude_m, table.GetDouble(row, "rel_alt_m"));
    EXPECT_EQ(
        m.time_s,
        SecondsFromExifDateTime(table.GetString(row, "datetime_original")));
    ASSERT_TRUE(m.focal_length_mm.has_value());
    EXPECT_DOUBLE_EQ(*m.focal_length_mm, 3.61);
  }
}

// The whole folder as a project: 18 images, one camera, three strips of six
// (README: three parallel strips, alternate headings, 7 s interval).
TEST(LoadProjectFromExif, BrightonBeach) {
  const std::string data = testing::SharedDataDir();
  const std::string images = data + "/brighton_beach/images";
  if (data.empty() || !std::filesystem::is_directory(images)) {
    GTEST_SKIP() << "../shared/data/brighton_beach is absent";
  }
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:32615\nimages: " + images + "\n");
  const Project project = LoadProject(dir / "project.yaml");
  ASSERT_EQ(project.images.size(), 18u);
  ASSERT_EQ(project.cameras.size(), 1u);
  std::map<StripId, int> per_strip;
  for (const Image& image : project.images) ++per_strip[image.strip_id];
  EXPECT_EQ(per_strip.size(), 3u);
  for (const auto& [strip, count] : per_strip) EXPECT_EQ(count, 6) << strip;
  // UTM 15N eastings of the site (README: x 576662-576768 for the model).
  for (const Image& image : project.images) {
    EXPECT_NEAR(image.gnss_imu.position_in_crs.x(), 576715, 200);
    EXPECT_LT(image.gnss_imu.position_in_mapping.head<2>().norm(), 200.0);
  }
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// ODM's geo.txt (geo_file.cc) and its use by LoadProject: synthetic JPEGs
// written by OpenCV and tagged with Exiv2, and the real Sequoia folder of
// ../shared/data/garfield_sequoia (skipped when absent).
#include "io/geo_file.h"

#include "core/geodesy.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/exif_reader.h"
#include "io/project_io.h"
#include "tests/test_utils.h"

#include <exiv2/exiv2.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>

namespace aat {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& path, const std::string& text) {
  testing::WriteTextFile(path, text);
  try {
    ReadGeoFile(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << text;
  return "";
}

std::string LoadError(const std::string& yaml_path) {
  try {
    LoadProject(yaml_path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << yaml_path;
  return "";
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // Exiv2 auto_ptr

// A real 64 x 48 JPEG (OpenCV), then EXIF tags written with Exiv2.
void WriteJpeg(const std::string& path,
               const std::map<std::string, std::string>& exif_tags) {
  std::filesystem::create_directories(
      std::filesystem::path(path).parent_path());
  cv::Mat pixels(48, 64, CV_8UC1);
  cv::randu(pixels, 0, 255);
  THROW_CHECK(cv::imwrite(path, pixels));
  Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path);
  image->readMetadata();
  for (const auto& [key, value] : exif_tags) {
    image->exifData()[key].setValue(value);
  }
  image->writeMetadata();
}

#pragma GCC diagnostic pop

// Camera tags of a 64 x 48 image with 0.1 mm pixels (10 px/mm).
std::map<std::string, std::string> CameraExif() {
  return {{"Exif.Image.Make", "Test"},
          {"Exif.Image.Model", "Cam"},
          {"Exif.Photo.FocalLength", "5/1"},
          {"Exif.Photo.FocalPlaneXResolution", "10/1"},
          {"Exif.Photo.FocalPlaneResolutionUnit", "4"}};
}

// Camera tags plus EXIF GPS at 46 deg N, 7 deg E, height h.
std::map<std::string, std::string> GpsExif(const std::string& lat_seconds,
                                           const std::string& height) {
  std::map<std::string, std::string> tags = CameraExif();
  tags["Exif.GPSInfo.GPSLatitudeRef"] = "N";
  tags["Exif.GPSInfo.GPSLatitude"] = "46/1 0/1 " + lat_seconds + "/1";
  tags["Exif.GPSInfo.GPSLongitudeRef"] = "E";
  tags["Exif.GPSInfo.GPSLongitude"] = "7/1 0/1 0/1";
  tags["Exif.GPSInfo.GPSAltitude"] = height + "/1";
  return tags;
}

TEST(GeoFileHeader, Nominal) {
  EXPECT_EQ(CrsFromGeoFileHeader("EPSG:32632"), "EPSG:32632");
  EXPECT_EQ(CrsFromGeoFileHeader(" epsg:25832 "), "EPSG:25832");
  EXPECT_EQ(CrsFromGeoFileHeader("EPSG:4326"), "EPSG:4979");  // 3D form
  EXPECT_EQ(CrsFromGeoFileHeader("WGS84 UTM 32N"), "EPSG:32632");
  EXPECT_EQ(CrsFromGeoFileHeader("WGS84 UTM 16s"), "EPSG:32716");
  EXPECT_EQ(CrsFromGeoFileHeader("'+proj=utm +zone=10 +datum=WGS84'"),
            "+proj=utm +zone=10 +datum=WGS84");
  EXPECT_FALSE(CrsFromGeoFileHeader("EPSG:").has_value());
  EXPECT_FALSE(CrsFromGeoFileHeader("EPSG:43x6").has_value());
  EXPECT_FALSE(CrsFromGeoFileHeader("WGS84").has_value());
  EXPECT_FALSE(CrsFromGeoFileHeader("WGS84 UTM 61N").has_value());
  EXPECT_FALSE(CrsFromGeoFileHeader("ETRS89 / UTM 32N").has_value());
  EXPECT_FALSE(CrsFromGeoFileHeader("DJI_0001.JPG 7.0 46.0").has_value());
}

TEST(GeoFile, Nominal) {
  testing::TempDir dir;
  const std::string path = dir / "geo.txt";
  // BOM, comments, every field count ODM reads.
  testing::WriteTextFile(path,
                         "\xEF\xBB\xBF# exported by hand\n"
                         "EPSG:4326\n"
                         "a.jpg -91.99 46.84\n"
                         "\n"
                         "b.jpg -91.99 46.84 198.6\n"
                         "c.jpg -91.99 46.84 198.6 label\n"
                         "d.jpg\t-91.99 46.84 198.6 45 1.5 -2\n"
                         "e.jpg -91.99 46.84 198.6 45 1.5 -2 0.02 0.05 x y\n"
                         "f.jpg -91.99 46.84 198.6 nan NaN nan 0.02 0.05\n"
                         "g.jpg -91.99 46.84 198.6 0 0 0 0.02 0.05\n"
                         "# end\n");
  const GeoFile file = ReadGeoFile(path);
  EXPECT_EQ(file.crs, "EPSG:4979");
  EXPECT_EQ(file.crs_line, 2);
  ASSERT_EQ(file.entries.size(), 7u);
  const GeoFileEntry& a = file.entries[0];
  EXPECT_EQ(a.line, 3);
  EXPECT_EQ(a.image, "a.jpg");
  EXPECT_EQ(a.position_in_crs, Eigen::Vector3d(-91.99, 46.84, 0.0));
  EXPECT_FALSE(a.has_z);
  EXPECT_FALSE(a.yaw_pitch_roll_deg || a.horizontal_accuracy_m);
  const GeoFileEntry& b = file.entries[1];
  EXPECT_EQ(b.line, 5);
  EXPECT_TRUE(b.has_z);
  EXPECT_EQ(b.position_in_crs.z(), 198.6);
  EXPECT_EQ(file.entries[2].extras, "label");  // 5 fields: ODM's extras
  EXPECT_FALSE(file.entries[2].yaw_pitch_roll_deg);
  ASSERT_TRUE(file.entries[3].yaw_pitch_roll_deg);
  EXPECT_EQ(*file.entries[3].yaw_pitch_roll_deg,
            Eigen::Vector3d(45.0, 1.5, -2.0));
  EXPECT_FALSE(file.entries[3].horizontal_accuracy_m);
  const GeoFileEntry& e = file.entries[4];
  EXPECT_EQ(e.horizontal_accuracy_m, 0.02);
  EXPECT_EQ(e.vertical_accuracy_m, 0.05);
  EXPECT_EQ(e.extras, "x y");
  // NaN angles and the documented all-zero placeholder: not given.
  EXPECT_FALSE(file.entries[5].yaw_pitch_roll_deg);
  EXPECT_EQ(file.entries[5].horizontal_accuracy_m, 0.02);
  EXPECT_FALSE(file.entries[6].yaw_pitch_roll_deg);
  EXPECT_EQ(file.num_zero_angle_placeholders, 1);
}

TEST(GeoFileErrors, EveryField) {
  testing::TempDir dir;
  const std::string path = dir / "geo.txt";
  struct Case {
    std::string text;
    std::string expected;
  };
  std::vector<Case> cases;
  cases.push_back({"", ": field 'crs': the file is empty"});
  cases.push_back({"ETRS89\n", ":1: field 'crs': 'ETRS89' is not a CRS"});
  cases.push_back({"EPSG:4326\na.jpg 1\n", ":2: wrong number of fields: 2"});
  cases.push_back({"EPSG:4326\na.jpg x 1\n", ":2: field 'x': 'x' is not"});
  cases.push_back({"EPSG:4326\na.jpg 1 nan\n", ":2: field 'y': 'nan'"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 z\n", ":2: field 'z':"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 3 45\n",
                   ":2: field 'yaw': the camera angles yaw pitch roll are "
                   "three fields (5 to 7), 1 given"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 3 45 1 p\n", ":2: field 'roll':"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 3 45 400 0\n",
                   ":2: field 'pitch': angle outside [-360, 360] deg"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 3 45 1 2 0.1\n",
                   ":2: field 'vert_accuracy': horz_accuracy is given"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 3 45 1 2 0 0.1\n",
                   ":2: field 'horz_accuracy': must be > 0"});
  cases.push_back({"EPSG:4326\na.jpg 1 2 3 45 1 2 0.1 nan\n",
                   ":2: field 'vert_accuracy': 'nan' is not"});
  cases.push_back({"EPSG:4326\n# c\na.jpg 1 2\na.jpg 1 2\n",
                   ":4: field 'image': image 'a.jpg' listed twice (first on "
                   "line 3)"});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_THAT(ErrorOf(path, c.text), HasSubstr(path + c.expected));
  }
  try {
    ReadGeoFile(dir / "absent.txt");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("absent.txt: cannot open the file"));
  }
}

// ODM's ODM_Photo.compute_opk: R = cen * cnb(yaw, pitch, roll) * cbb, then
// omega, phi, kappa with its own formulas; with cen the ENU-from-NED axes
// they must be our OpkFromRotation of R_n^m R_b^n R_c^b0 for the angles
// RollPitchYawFromGeoFile returns.
TEST(RollPitchYawFromGeoFile, MatchesOdmComputeOpk) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw_deg(-180.0, 360.0);
  std::uniform_real_distribution<double> tilt_deg(-30.0, 30.0);
  for (int i = 0; i < 50; ++i) {
    const double y = yaw_deg(rng), p = tilt_deg(rng), r = tilt_deg(rng);
    const double yr = DegToRad(y), pr = DegToRad(p), rr = DegToRad(r);
    Eigen::Matrix3d cnb;  // ODM's matrix, written out as there
    cnb << std::cos(yr) * std::cos(pr),
        std::cos(yr) * std::sin(pr) * std::sin(rr) -
            std::sin(yr) * std::cos(rr),
        std::cos(yr) * std::sin(pr) * std::cos(rr) +
            std::sin(yr) * std::sin(rr),
        std::sin(yr) * std::cos(pr),
        std::sin(yr) * std::sin(pr) * std::sin(rr) +
            std::cos(yr) * std::cos(rr),
        std::sin(yr) * std::sin(pr) * std::cos(rr) -
            std::cos(yr) * std::sin(rr),
        -std::sin(pr), std::cos(pr) * std::sin(rr), std::cos(pr) * std::cos(rr);
    Eigen::Matrix3d cbb;
    cbb << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    const Eigen::Matrix3d ceb = EnuFromNedAxes() * cnb * cbb;
    const Eigen::Vector3d odm_opk(std::atan2(-ceb(1, 2), ceb(2, 2)),
                                  std::asin(ceb(0, 2)),
                                  std::atan2(-ceb(0, 1), ceb(0, 0)));
    const Eigen::Vector3d rpy =
        RollPitchYawFromGeoFile(Eigen::Vector3d(y, p, r));
    EXPECT_LE(rpy.z(), kPi);
    EXPECT_GT(rpy.z(), -kPi);
    const Eigen::Matrix3d ours =
        EnuFromNedAxes() * RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()) *
        DefaultBodyFromCameraMounting();
    EXPECT_LT((OpkFromRotation(ours) - odm_opk).norm(), 1e-12);
  }
  // By hand: yaw 0 = nadir, top of the image north; yaw 90 = top east;
  // pitch 90 = looking forward (north at yaw 0). Columns of R_c^n (NED)
  // are the image axes x', y', z'.
  const auto nav_from_camera = [](double y, double p, double r) {
    const Eigen::Vector3d rpy =
        RollPitchYawFromGeoFile(Eigen::Vector3d(y, p, r));
    return Eigen::Matrix3d(RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()) *
                           DefaultBodyFromCameraMounting());
  };
  EXPECT_LT((nav_from_camera(0, 0, 0).col(1) - Eigen::Vector3d(1, 0, 0)).norm(),
            1e-15);
  EXPECT_LT(
      (nav_from_camera(0, 0, 0).col(2) - Eigen::Vector3d(0, 0, -1)).norm(),
      1e-15);
  EXPECT_LT(
      (nav_from_camera(90, 0, 0).col(1) - Eigen::Vector3d(0, 1, 0)).norm(),
      1e-15);
  // Looking forward: the viewing direction -z' is north.
  EXPECT_LT(
      (-nav_from_camera(0, 90, 0).col(2) - Eigen::Vector3d(1, 0, 0)).norm(),
      1e-15);
}

// An ODM project: project/images and project/geo.txt, found without a `geo`
// key. geo.txt positions (UTM 32N, another CRS than the project's) replace
// the EXIF GPS of the images it lists; its accuracies become the images'
// GNSS sigmas; its angles the attitude; other images keep their EXIF.
TEST(LoadProjectWithGeoFile, OdmLayoutAutoDetected) {
  testing::TempDir dir;
  WriteJpeg(dir / "images/a.jpg", GpsExif("0", "500"));
  WriteJpeg(dir / "images/b.jpg", CameraExif());  // no GPS
  WriteJpeg(dir / "images/c.jpg", GpsExif("10", "510"));
  const CrsTransformer utm("EPSG:32632");
  const Eigen::Vector3d a_lat_lon_h(46.001, 7.002, 600.0);
  const Eigen::Vector3d a_utm = utm.CrsFromGeodetic(a_lat_lon_h);
  const Eigen::Vector3d b_utm =
      utm.CrsFromGeodetic(Eigen::Vector3d(46.0005, 7.001, 601.0));
  testing::WriteTextFile(
      dir / "geo.txt",
      "WGS84 UTM 32N\n"
      "a.jpg " +
          FormatDouble(a_utm.x()) + " " + FormatDouble(a_utm.y()) +
          " 600 30 2 -1 0.02 0.04 extra\n"
          "b.jpg " +
          FormatDouble(b_utm.x()) + " " + FormatDouble(b_utm.y()) +
          " 601\n"
          "missing.jpg 500000 5100000 600\n");
  testing::WriteTextFile(dir / "image_groups.txt", "a.jpg 1\nb.jpg 2\n");
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: images\n");
  const Project project = LoadProject(dir / "project.yaml");
  ASSERT_EQ(project.images.size(), 3u);
  // One camera: image_groups.txt is not a camera grouping. Its size is the
  // decoded 64 x 48.
  ASSERT_EQ(project.cameras.size(), 1u);
  EXPECT_EQ(project.cameras.begin()->second.width_px, 64);
  EXPECT_EQ(project.cameras.begin()->second.height_px, 48);
  const GnssImuObservation& a = project.images[0].gnss_imu;
  ASSERT_TRUE(a.has_position && a.has_attitude);
  // EPSG:4979 is (lon, lat, h).
  EXPECT_NEAR(a.position_in_crs.x(), 7.002, 1e-9);
  EXPECT_NEAR(a.position_in_crs.y(), 46.001, 1e-9);
  EXPECT_NEAR(a.position_in_crs.z(), 600.0, 1e-6);
  ASSERT_TRUE(a.position_sigma_m.has_value());
  EXPECT_EQ(*a.position_sigma_m, Eigen::Vector3d(0.02, 0.02, 0.04));
  EXPECT_LT((a.roll_pitch_yaw_rad -
             Eigen::Vector3d(DegToRad(-1), DegToRad(2), DegToRad(30)))
                .norm(),
            1e-15);
  const GnssImuObservation& b = project.images[1].gnss_imu;
  ASSERT_TRUE(b.has_position);
  EXPECT_FALSE(b.has_attitude);
  EXPECT_FALSE(b.position_sigma_m.has_value());  // the project's model
  EXPECT_NEAR(b.position_in_crs.y(), 46.0005, 1e-9);
  const GnssImuObservation& c = project.images[2].gnss_imu;
  ASSERT_TRUE(c.has_position);  // EXIF: 46 deg 0' 10" N, 7 E, 510 m
  EXPECT_NEAR(c.position_in_crs.y(), 46 + 10 / 3600.0, 1e-12);
  EXPECT_NEAR(c.position_in_crs.z(), 510.0, 1e-12);
  // The mapping frame agrees: a's position in m from its geodetic one.
  EXPECT_LT(
      (a.position_in_mapping - project.frame->MappingFromGeodetic(a_lat_lon_h))
          .norm(),
      1e-6);

  // `geo: none`: the EXIF GPS of a, no position for b.
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: images\ngeo: none\n");
  const Project exif_only = LoadProject(dir / "project.yaml");
  EXPECT_NEAR(exif_only.images[0].gnss_imu.position_in_crs.z(), 500.0, 1e-12);
  EXPECT_FALSE(exif_only.images[1].gnss_imu.has_position);
}

// `geo: FILE`, a geo.txt without z (the height comes from EXIF), and with a
// `mounting`: the same camera rotation expressed for that mounting.
TEST(LoadProjectWithGeoFile, NamedFileNoHeightAndMounting) {
  testing::TempDir dir;
  WriteJpeg(dir / "imgs/a.jpg", GpsExif("0", "500"));
  testing::WriteTextFile(dir / "positions.txt",
                         "EPSG:4326\n# lon lat, no z\na.jpg 7.5 46.5\n");
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: imgs\ngeo: positions.txt\n");
  const Project project = LoadProject(dir / "project.yaml");
  const GnssImuObservation& a = project.images[0].gnss_imu;
  EXPECT_NEAR(a.position_in_crs.x(), 7.5, 1e-12);
  EXPECT_NEAR(a.position_in_crs.y(), 46.5, 1e-12);
  EXPECT_NEAR(a.position_in_crs.z(), 500.0, 1e-9);  // EXIF GPSAltitude

  testing::WriteTextFile(dir / "positions.txt",
                         "EPSG:4326\na.jpg 7.5 46.5 510 120 10 5\n");
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: imgs\ngeo: positions.txt\n"
                         "mounting: {preset: dji_gimbal}\n");
  const Project gimbal = LoadProject(dir / "project.yaml");
  const Eigen::Vector3d rpy = gimbal.images[0].gnss_imu.roll_pitch_yaw_rad;
  const Eigen::Vector3d aerial =
      RollPitchYawFromGeoFile(Eigen::Vector3d(120, 10, 5));
  const Eigen::Matrix3d expected =
      RotationFromRollPitchYaw(aerial.x(), aerial.y(), aerial.z()) *
      DefaultBodyFromCameraMounting();
  const Eigen::Matrix3d actual =
      RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()) *
      gimbal.nominal_body_from_camera;
  EXPECT_LT((actual - expected).norm(), 1e-12);
  EXPECT_GT((rpy - aerial).norm(), 0.1);  // other angles, same rotation
}

TEST(LoadProjectWithGeoFile, Errors) {
  testing::TempDir dir;
  WriteJpeg(dir / "imgs/a.jpg", CameraExif());
  testing::WriteTextFile(dir / "geo.txt", "EPSG:4326\na.jpg 7.5 46.5 500\n");
  testing::WriteTextFile(dir / "gnss.csv", "image,time,X,Y,Z,roll,pitch,yaw\n");
  const std::string yaml = dir / "project.yaml";
  testing::WriteTextFile(yaml,
                         "crs: EPSG:4979\nimages: imgs\ngnss_imu: gnss.csv\n"
                         "geo: geo.txt\n");
  EXPECT_THAT(LoadError(yaml),
              HasSubstr("field 'geo': give either gnss_imu or geo"));
  testing::WriteTextFile(yaml,
                         "crs: EPSG:4979\ngnss_imu: gnss.csv\ngeo: geo.txt\n");
  EXPECT_THAT(LoadError(yaml), HasSubstr("field 'geo':"));
  testing::WriteTextFile(yaml, "crs: EPSG:4979\nimages: imgs\ngeo: nope.txt\n");
  EXPECT_THAT(LoadError(yaml), HasSubstr("field 'geo': no such file"));
  // A local project CRS cannot take geodetic positions.
  testing::WriteTextFile(yaml,
                         "crs: local\nimages: imgs\ngeo: geo.txt\n"
                         "cameras:\n  - {id: 1, camera_constant_mm: 5, "
                         "pixel_pitch_mm: 0.1, image_size_px: [64, 48]}\n");
  EXPECT_THAT(LoadError(yaml),
              HasSubstr(dir / "geo.txt" +
                        ":1: field 'crs': image positions from a geo file "
                        "need a geodetic project CRS"));
  testing::WriteTextFile(yaml, "crs: EPSG:4979\nimages: imgs\ngeo: geo.txt\n");
  // PROJ does not know the CRS; a latitude out of range; no z and no EXIF.
  testing::WriteTextFile(dir / "geo.txt", "EPSG:999999\na.jpg 7.5 46.5 500\n");
  EXPECT_THAT(LoadError(yaml), HasSubstr(dir / "geo.txt" + ":1: field 'crs':"));
  testing::WriteTextFile(dir / "geo.txt", "EPSG:4326\na.jpg 46.5 97.5 500\n");
  EXPECT_THAT(LoadError(yaml),
              HasSubstr(dir / "geo.txt" + ":2: field 'y': |latitude|"));
  testing::WriteTextFile(dir / "geo.txt", "EPSG:4326\n\na.jpg 7.5 46.5\n");
  EXPECT_THAT(LoadError(yaml),
              HasSubstr(dir / "geo.txt" +
                        ":3: field 'z': no z, and the image has no EXIF GPS"));
  testing::WriteTextFile(dir / "geo.txt",
                         "EPSG:4326\na.jpg 7.5 46.5 1 2 3 4 5\n");
  EXPECT_THAT(LoadError(yaml), HasSubstr(":2: field 'vert_accuracy':"));
}

// The Sequoia folder with its own EXIF positions and Camera: angles written
// to a geo.txt in UTM 17N: the project reads the same positions (to the
// PROJ round trip) and attitudes.
TEST(LoadProjectWithGeoFile, GarfieldSequoiaRoundTrip) {
  const std::string data = testing::SharedDataDir();
  const std::string images = data + "/garfield_sequoia/images";
  if (data.empty() || !std::filesystem::is_directory(images)) {
    GTEST_SKIP() << "../shared/data/garfield_sequoia is absent";
  }
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: " + images + "\n");
  const Project exif = LoadProject(dir / "project.yaml");
  ASSERT_EQ(exif.images.size(), 10u);
  const CrsTransformer utm("EPSG:32617");
  std::string text = "WGS84 UTM 17N\n";
  for (const Image& image : exif.images) {
    const ImageMetadata m = ReadImageMetadata(images + "/" + image.name);
    ASSERT_TRUE(m.lat_lon_h && m.camera_roll_pitch_yaw_deg);
    const Eigen::Vector3d e = utm.CrsFromGeodetic(*m.lat_lon_h);
    const Eigen::Vector3d& rpy = *m.camera_roll_pitch_yaw_deg;
    text += image.name + " " + FormatDouble(e.x()) + " " + FormatDouble(e.y()) +
            " " + FormatDouble(e.z()) + " " + FormatDouble(rpy.z()) + " " +
            FormatDouble(rpy.y()) + " " + FormatDouble(rpy.x()) + " " +
            FormatDouble(*m.gnss_sigma_xy_m) + " " +
            FormatDouble(*m.gnss_sigma_z_m) + "\n";
  }
  testing::WriteTextFile(dir / "geo.txt", text);
  testing::WriteTextFile(
      dir / "project.yaml",
      "crs: EPSG:4979\nimages: " + images + "\ngeo: geo.txt\n");
  const Project geo = LoadProject(dir / "project.yaml");
  ASSERT_EQ(geo.images.size(), 10u);
  for (size_t i = 0; i < geo.images.size(); ++i) {
    SCOPED_TRACE(geo.images[i].name);
    const GnssImuObservation& g = geo.images[i].gnss_imu;
    const GnssImuObservation& x = exif.images[i].gnss_imu;
    EXPECT_LT((g.position_in_mapping - x.position_in_mapping).norm(), 1e-6);
    EXPECT_LT((g.roll_pitch_yaw_rad - x.roll_pitch_yaw_rad).norm(), 1e-12);
    ASSERT_TRUE(g.position_sigma_m && x.position_sigma_m);
    EXPECT_EQ(*g.position_sigma_m, *x.position_sigma_m);
  }
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// EXIF/XMP of drone JPEGs (exif_reader.cc): synthetic JPEGs with hand-chosen
// tags, the real DJI images of ../shared/data/brighton_beach (skipped when
// absent), and LoadProject on an image folder without a GNSS/IMU file.
#include "io/exif_reader.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "tests/test_utils.h"

#include <exiv2/exiv2.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <utility>
#include <vector>

namespace aat {
namespace {

using ::testing::HasSubstr;

constexpr char kDjiNs[] = "http://www.dji.com/drone-dji/1.0/";
constexpr char kPix4dNs[] = "http://pix4d.com/camera/1.0/";
constexpr char kSenseflyCameraNs[] = "http://ns.sensefly.com/Camera/1.0/";
constexpr char kSenseflyNs[] = "http://ns.sensefly.com/sensefly/1.0/";

using Properties = std::vector<std::pair<std::string, std::string>>;

// An XMP packet with one rdf:Description: `namespaces` maps prefix to URI,
// `properties` are ("prefix:Name", value) attributes, as DJI and Sequoia
// write them.
std::string XmpPacket(const std::map<std::string, std::string>& namespaces,
                      const Properties& properties) {
  std::string packet =
      "<?xpacket begin=\"\xEF\xBB\xBF\" id=\"W5M0MpCehiHzreSzNTczkc9d\"?>"
      "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\"><rdf:RDF "
      "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">"
      "<rdf:Description rdf:about=\"\"";
  for (const auto& [prefix, uri] : namespaces) {
    packet += "\n xmlns:" + prefix + "=\"" + uri + "\"";
  }
  for (const auto& [name, value] : properties) {
    packet += "\n " + name + "=\"" + value + "\"";
  }
  packet += "/></rdf:RDF></x:xmpmeta><?xpacket end=\"w\"?>";
  return packet;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // Exiv2 auto_ptr

// Writes a minimal JPEG (SOI, EOI: no pixels, so no decoded size) or, when
// `pixels` is not empty, a real one of that size written by OpenCV, carrying
// the given EXIF tags (written with Exiv2) and, when not empty, the XMP
// packet as an APP1 segment inserted by hand, byte for byte: the test
// process never registers a namespace with Exiv2 (which would hide a reader
// that builds keys of unregistered prefixes), and a packet Exiv2 cannot
// parse stays as it is.
void WriteJpeg(const std::string& path,
               const std::map<std::string, std::string>& exif_tags,
               const std::string& xmp_packet,
               const cv::Size& pixels = cv::Size()) {
  std::filesystem::create_directories(
      std::filesystem::path(path).parent_path());
  if (pixels.empty()) {
    std::ofstream out(path, std::ios::binary);
    const char bytes[] = {'\xFF', '\xD8', '\xFF', '\xD9'};
    out.write(bytes, sizeof(bytes));
  } else {
    cv::Mat gray(pixels, CV_8UC1);
    cv::randu(gray, 0, 255);
    THROW_CHECK(cv::imwrite(path, gray));
  }
  if (!exif_tags.empty()) {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path);
    image->readMetadata();
    for (const auto& [key, value] : exif_tags) {
      Exiv2::Exifdatum& datum = image->exifData()[key];
      datum.setValue(value);
    }
    image->writeMetadata();
  }
  if (xmp_packet.empty()) return;
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string signature("http://ns.adobe.com/xap/1.0/\0", 29);
  const size_t length = 2 + signature.size() + xmp_packet.size();
  std::string segment = "\xFF\xE1";
  segment += static_cast<char>(length >> 8);
  segment += static_cast<char>(length & 0xFF);
  segment += signature + xmp_packet;
  bytes.insert(2, segment);  // after SOI
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

#pragma GCC diagnostic pop

// A JPEG with EXIF tags and DJI XMP tags (drone-dji:Name="value").
void WriteTaggedJpeg(const std::string& path,
                     const std::map<std::string, std::string>& exif_tags,
                     const std::map<std::string, std::string>& dji_tags) {
  Properties properties;
  for (const auto& [name, value] : dji_tags) {
    properties.emplace_back("drone-dji:" + name, value);
  }
  WriteJpeg(path, exif_tags, XmpPacket({{"drone-dji", kDjiNs}}, properties));
}

// Exiv2 keeps the namespaces that earlier images registered for the whole
// process; forget ours so that a test sees what a fresh process reading
// this one image sees.
void ForgetCustomNamespaces() {
  for (const char* ns : {kDjiNs, kPix4dNs, kSenseflyCameraNs, kSenseflyNs}) {
    Exiv2::XmpProperties::unregisterNs(ns);
  }
}

// R_c^n of an image: R_b^n(roll, pitch, yaw) R_c^b0 with the aerial
// mounting (the frame AttitudeFromMetadata's aerial angles refer to).
Eigen::Matrix3d NavFromCamera(const Eigen::Vector3d& aerial_rpy_rad) {
  return RotationFromRollPitchYaw(
             aerial_rpy_rad.x(), aerial_rpy_rad.y(), aerial_rpy_rad.z()) *
         DefaultBodyFromCameraMounting();
}

// Matrix from its columns (the image axes x', y', z' in NED).
Eigen::Matrix3d FromColumns(const Eigen::Vector3d& x,
                            const Eigen::Vector3d& y,
                            const Eigen::Vector3d& z) {
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

// Reads a synthetic image with the given XMP and returns its attitude.
MetadataAttitude AttitudeOfXmp(const std::string& path,
                               const std::map<std::string, std::string>& ns,
                               const Properties& properties,
                               const std::string& make = "Parrot") {
  WriteJpeg(path, {{"Exif.Image.Make", make}}, XmpPacket(ns, properties));
  const std::optional<MetadataAttitude> attitude =
      AttitudeFromMetadata(ReadImageMetadata(path));
  THROW_CHECK(attitude.has_value());
  return *attitude;
}

// Expects ReadImageMetadata(path) to throw an InputError naming the file and
// `field`.
void ExpectInputError(const std::string& path, const std::string& field) {
  try {
    ReadImageMetadata(path);
    ADD_FAILURE() << "no error for " << field;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": field '" + field + "'"));
  }
}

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

// A JPEG without any XMP (and without GPS) reads without error, in a process
// that has no custom namespace registered: the reader builds no XmpKey.
TEST(ReadImageMetadata, NoXmpNoGps) {
  testing::TempDir dir;
  const std::string path = dir / "canon.jpg";
  WriteJpeg(path,
            {{"Exif.Image.Make", "Canon"},
             {"Exif.Image.Model", "Canon PowerShot A3300 IS"},
             {"Exif.Photo.FocalLength", "5000/1000"}},
            "");
  ForgetCustomNamespaces();
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_EQ(m.make, "Canon");
  EXPECT_FALSE(m.lat_lon_h.has_value());
  EXPECT_EQ(m.position_source, PositionSource::NONE);
  EXPECT_FALSE(m.gimbal_roll_pitch_yaw_deg || m.flight_roll_pitch_yaw_deg ||
               m.camera_roll_pitch_yaw_deg ||
               m.sensefly_roll_pitch_heading_deg);
  EXPECT_FALSE(m.relative_altitude_m || m.gnss_sigma_xy_m ||
               m.pix4d_calibration || m.dji_dewarp || m.gps_img_direction_deg ||
               m.line_readout_time_ns);
  EXPECT_FALSE(AttitudeFromMetadata(m).has_value());
  // XMP of another kind only (xmp:Rating, as the Canon images carry).
  WriteJpeg(path,
            {{"Exif.Image.Make", "Canon"}},
            XmpPacket({{"xmp", "http://ns.adobe.com/xap/1.0/"}},
                      {{"xmp:Rating", "0"}}));
  ForgetCustomNamespaces();
  EXPECT_FALSE(AttitudeFromMetadata(ReadImageMetadata(path)).has_value());
}

TEST(ReadImageMetadata, GpsOnly) {
  testing::TempDir dir;
  const std::string path = dir / "gps.jpg";
  WriteJpeg(path,
            {{"Exif.GPSInfo.GPSLatitudeRef", "N"},
             {"Exif.GPSInfo.GPSLatitude", "41/1 25/1 4563/100"},
             {"Exif.GPSInfo.GPSLongitudeRef", "E"},
             {"Exif.GPSInfo.GPSLongitude", "16/1 39/1 0/1"},
             {"Exif.GPSInfo.GPSAltitude", "3505/10"}},
            "");
  ForgetCustomNamespaces();
  const ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.lat_lon_h.has_value());
  EXPECT_EQ(m.position_source, PositionSource::EXIF_GPS);
  EXPECT_NEAR(m.lat_lon_h->x(), 41 + 25 / 60.0 + 45.63 / 3600, 1e-12);
  EXPECT_NEAR(m.lat_lon_h->y(), 16 + 39 / 60.0, 1e-12);
  EXPECT_EQ(m.lat_lon_h->z(), 350.5);
  EXPECT_FALSE(AttitudeFromMetadata(m).has_value());
}

// DJI's XMP position where EXIF GPS is missing, with the GpsLongtitude typo
// of some firmwares; EXIF GPS wins where both exist.
TEST(ReadImageMetadata, DjiXmpPosition) {
  testing::TempDir dir;
  const std::string path = dir / "dji.jpg";
  WriteJpeg(path,
            {{"Exif.Image.Make", "DJI"}},
            XmpPacket({{"drone-dji", kDjiNs}},
                      {{"drone-dji:GpsLatitude", "-46.8426071"},
                       {"drone-dji:GpsLongtitude", "+91.9945599"},
                       {"drone-dji:AbsoluteAltitude", "+198.31"}}));
  ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.lat_lon_h.has_value());
  EXPECT_EQ(m.position_source, PositionSource::DJI_XMP);
  EXPECT_EQ(*m.lat_lon_h, Eigen::Vector3d(-46.8426071, 91.9945599, 198.31));
  WriteJpeg(path,
            {{"Exif.GPSInfo.GPSLatitudeRef", "N"},
             {"Exif.GPSInfo.GPSLatitude", "10/1 0/1 0/1"},
             {"Exif.GPSInfo.GPSLongitudeRef", "E"},
             {"Exif.GPSInfo.GPSLongitude", "20/1 0/1 0/1"}},
            XmpPacket({{"drone-dji", kDjiNs}},
                      {{"drone-dji:GpsLatitude", "-46.8"},
                       {"drone-dji:GpsLongitude", "91.9"},
                       {"drone-dji:AbsoluteAltitude", "198.5"}}));
  m = ReadImageMetadata(path);
  EXPECT_EQ(m.position_source, PositionSource::EXIF_GPS);
  // No EXIF altitude: DJI's AbsoluteAltitude.
  EXPECT_EQ(*m.lat_lon_h, Eigen::Vector3d(10.0, 20.0, 198.5));
}

// The Parrot Sequoia's Pix4D Camera: record (values of
// ../shared/data/garfield_sequoia IMG_..._0092): angles, GPS accuracy and
// the factory calibration, converted to core/camera.h by hand.
TEST(ReadImageMetadata, Pix4dCameraNamespace) {
  testing::TempDir dir;
  const std::string path = dir / "sequoia.jpg";
  WriteJpeg(path,
            {{"Exif.Image.Make", "Parrot"},
             {"Exif.Image.Model", "Sequoia"},
             {"Exif.Photo.PixelXDimension", "4608"},
             {"Exif.Photo.PixelYDimension", "3456"},
             {"Exif.Photo.FocalLength", "49/10"},
             {"Exif.Photo.FocalPlaneXResolution", "746268679/1000000"},
             {"Exif.Photo.FocalPlaneResolutionUnit", "4"}},
            XmpPacket({{"Camera", kPix4dNs}},
                      {{"Camera:Yaw", "330.819"},
                       {"Camera:Pitch", "3.51518"},
                       {"Camera:Roll", "-4.35538"},
                       {"Camera:GPSXYAccuracy", "2.067"},
                       {"Camera:GPSZAccuracy", "2.699"},
                       {"Camera:ModelType", "perspective"},
                       {"Camera:PrincipalPoint", "3.042001,2.280612"},
                       {"Camera:PerspectiveFocalLength", "4.812073"},
                       {"Camera:LineReadoutTime", "47500"},
                       {"Camera:PerspectiveDistortion",
                        "0.178441961,-0.4745818,0.402026402,-0.000900784,"
                        "-0.000653429"}}));
  ForgetCustomNamespaces();
  const ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.camera_roll_pitch_yaw_deg.has_value());
  EXPECT_EQ(m.camera_namespace, AttitudeSource::PIX4D_CAMERA);
  EXPECT_EQ(*m.camera_roll_pitch_yaw_deg,
            Eigen::Vector3d(-4.35538, 3.51518, 330.819));
  EXPECT_EQ(m.gnss_sigma_xy_m, 2.067);
  EXPECT_EQ(m.gnss_sigma_z_m, 2.699);
  // Pix4D angles are the aerial body's as written; yaw 330.819 wrapped to
  // -29.181 deg.
  const std::optional<MetadataAttitude> a = AttitudeFromMetadata(m);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->source, AttitudeSource::PIX4D_CAMERA);
  EXPECT_NEAR(a->aerial_roll_pitch_yaw_rad.x(), DegToRad(-4.35538), 1e-15);
  EXPECT_NEAR(a->aerial_roll_pitch_yaw_rad.y(), DegToRad(3.51518), 1e-15);
  EXPECT_NEAR(a->aerial_roll_pitch_yaw_rad.z(), DegToRad(-29.181), 1e-14);
  EXPECT_EQ(a->vendor_roll_pitch_yaw_rad, a->aerial_roll_pitch_yaw_rad);

  ASSERT_TRUE(m.pix4d_calibration.has_value());
  EXPECT_EQ(CalibrationSourceOf(m), "Pix4D Camera:Perspective*");
  const std::optional<Camera> camera = CameraFromMetadata(m);
  ASSERT_TRUE(camera.has_value());
  EXPECT_TRUE(camera->nominal);
  // p = 1 / 746.268679 mm; W p / 2 = 4608 / 746.268679 / 2 = 3.0873600 mm,
  // H p / 2 = 3456 / 746.268679 / 2 = 2.3155200 mm.
  const double p = 1.0 / 746.268679;
  EXPECT_NEAR(camera->pixel_pitch_mm, p, 1e-15);
  EXPECT_EQ(camera->camera_constant_mm, 4.812073);
  EXPECT_NEAR(camera->principal_point_mm.x(), 3.042001 - 3.0873600, 1e-6);
  EXPECT_NEAR(camera->principal_point_mm.y(), 2.3155200 - 2.280612, 1e-6);
  EXPECT_EQ(camera->k1, 0.178441961);
  EXPECT_EQ(camera->k2, -0.4745818);
  EXPECT_EQ(camera->k3, 0.402026402);
  // OpenCV (p1, p2) = (T1, T2) -> ours p1 = T2, p2 = -T1.
  EXPECT_EQ(camera->p1, -0.000653429);
  EXPECT_EQ(camera->p2, 0.000900784);
  // 47500 ns per row x 3456 rows = 0.16416 s.
  EXPECT_EQ(m.line_readout_time_ns, 47500.0);
  EXPECT_NEAR(camera->rolling_shutter_readout_s, 0.16416, 1e-12);
}

// Hand-derived camera rotations R_c^n (columns: image x', y', z' in NED).
TEST(AttitudeFromMetadata, HandDerivedRotations) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  const std::map<std::string, std::string> pix4d = {{"Camera", kPix4dNs}};
  const double c10 = std::cos(DegToRad(10.0)), s10 = std::sin(DegToRad(10.0));

  // Pure heading 90 deg, nadir: image top (y') east, x' (body right wing)
  // south, z' up.
  const Eigen::Matrix3d heading90 = FromColumns(Eigen::Vector3d(-1, 0, 0),
                                                Eigen::Vector3d(0, 1, 0),
                                                Eigen::Vector3d(0, 0, -1));
  MetadataAttitude a = AttitudeOfXmp(
      path,
      pix4d,
      {{"Camera:Roll", "0"}, {"Camera:Pitch", "0"}, {"Camera:Yaw", "90"}});
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - heading90).norm(),
            1e-15);

  // Roll 10 deg (right wing down), heading north: the right wing points
  // east and 10 deg down, (0, c, s); y' north; z' = -body z = (0, s, -c):
  // the camera looks 10 deg to the left (west) of nadir.
  const Eigen::Matrix3d roll10 = FromColumns(Eigen::Vector3d(0, c10, s10),
                                             Eigen::Vector3d(1, 0, 0),
                                             Eigen::Vector3d(0, s10, -c10));
  a = AttitudeOfXmp(
      path,
      pix4d,
      {{"Camera:Roll", "10"}, {"Camera:Pitch", "0"}, {"Camera:Yaw", "0"}});
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - roll10).norm(),
            1e-15);

  // 30 deg crab on a northbound line, nose 5 deg up: body x =
  // (cos30 cos5, sin30 cos5, -sin5), body y = (-sin30, cos30, 0),
  // body z = (cos30 sin5, sin30 sin5, cos5); x' = y_b, y' = x_b, z' = -z_b.
  const double c30 = std::cos(DegToRad(30.0)), s30 = 0.5;
  const double c5 = std::cos(DegToRad(5.0)), s5 = std::sin(DegToRad(5.0));
  const Eigen::Matrix3d crab30 =
      FromColumns(Eigen::Vector3d(-s30, c30, 0),
                  Eigen::Vector3d(c30 * c5, s30 * c5, -s5),
                  Eigen::Vector3d(-c30 * s5, -s30 * s5, -c5));
  a = AttitudeOfXmp(
      path,
      pix4d,
      {{"Camera:Roll", "0"}, {"Camera:Pitch", "5"}, {"Camera:Yaw", "30"}});
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - crab30).norm(),
            1e-15);

  // senseFly Camera namespace, same prefix "Camera" in the same process:
  // roll negated (ODM), so Roll 10 is the roll -10 rotation.
  const Eigen::Matrix3d roll_minus10 =
      FromColumns(Eigen::Vector3d(0, c10, -s10),
                  Eigen::Vector3d(1, 0, 0),
                  Eigen::Vector3d(0, -s10, -c10));
  a = AttitudeOfXmp(
      path,
      {{"Camera", kSenseflyCameraNs}},
      {{"Camera:Roll", "10"}, {"Camera:Pitch", "0"}, {"Camera:Yaw", "0"}});
  EXPECT_EQ(a.source, AttitudeSource::SENSEFLY_CAMERA);
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - roll_minus10).norm(),
            1e-15);
  // A Pix4D record again, then one written by a senseFly camera (by make).
  a = AttitudeOfXmp(
      path,
      pix4d,
      {{"Camera:Roll", "10"}, {"Camera:Pitch", "0"}, {"Camera:Yaw", "0"}});
  EXPECT_EQ(a.source, AttitudeSource::PIX4D_CAMERA);
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - roll10).norm(),
            1e-15);
  a = AttitudeOfXmp(
      path,
      pix4d,
      {{"Camera:Roll", "10"}, {"Camera:Pitch", "0"}, {"Camera:Yaw", "0"}},
      "senseFly");
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - roll_minus10).norm(),
            1e-15);

  // senseFly platform angles: aviation angles of the airframe.
  a = AttitudeOfXmp(path,
                    {{"sensefly", kSenseflyNs}},
                    {{"sensefly:RollAngle", "0"},
                     {"sensefly:PitchAngle", "0"},
                     {"sensefly:Heading", "90"}});
  EXPECT_EQ(a.source, AttitudeSource::SENSEFLY_PLATFORM);
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - heading90).norm(),
            1e-15);

  // DJI gimbal at nadir, yaw 90: gimbal x (the view axis) down; x' = gimbal
  // y = Rz(90) Ry(-90) (0, 1, 0) = (-1, 0, 0) (south), y' = -gimbal z = east,
  // z' = -gimbal x = up: the heading-90 rotation. Its aerial angles are
  // (0, 0, 90 deg), away from the gimbal lock; the vendor angles are the
  // gimbal's.
  a = AttitudeOfXmp(path,
                    {{"drone-dji", kDjiNs}},
                    {{"drone-dji:GimbalRollDegree", "+0.00"},
                     {"drone-dji:GimbalPitchDegree", "-90.00"},
                     {"drone-dji:GimbalYawDegree", "+90.00"}},
                    "DJI");
  EXPECT_EQ(a.source, AttitudeSource::DJI_GIMBAL);
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) - heading90).norm(),
            1e-15);
  EXPECT_LT(
      (a.aerial_roll_pitch_yaw_rad - Eigen::Vector3d(0.0, 0.0, DegToRad(90.0)))
          .norm(),
      1e-15);
  const Eigen::Vector3d& g = a.vendor_roll_pitch_yaw_rad;
  EXPECT_LT(
      (RotationFromRollPitchYaw(g.x(), g.y(), g.z()) * DjiGimbalFromCamera() -
       heading90)
          .norm(),
      1e-15);
  // A DJI gimbal 10 deg forward of nadir (pitch -80) heading north: the view
  // axis -z' = (sin10, 0, cos10) (north of nadir), y' = (c, 0, -s), x' east.
  a = AttitudeOfXmp(path,
                    {{"drone-dji", kDjiNs}},
                    {{"drone-dji:GimbalRollDegree", "0"},
                     {"drone-dji:GimbalPitchDegree", "-80"},
                     {"drone-dji:GimbalYawDegree", "0"}},
                    "DJI");
  EXPECT_LT((NavFromCamera(a.aerial_roll_pitch_yaw_rad) -
             FromColumns(Eigen::Vector3d(0, 1, 0),
                         Eigen::Vector3d(c10, 0, -s10),
                         Eigen::Vector3d(-s10, 0, -c10)))
                .norm(),
            1e-15);
}

// A packet Exiv2 cannot parse (an unclosed element) still yields its DJI
// attributes from the packet text.
TEST(ReadImageMetadata, UnparsablePacketFallback) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  std::string packet = XmpPacket({{"drone-dji", kDjiNs}},
                                 {{"drone-dji:GimbalRollDegree", "+0.00"},
                                  {"drone-dji:GimbalPitchDegree", "-89.90"},
                                  {"drone-dji:GimbalYawDegree", "+45.00"}});
  packet.replace(packet.find("/></rdf:RDF>"), 12, "><broken></rdf:RDF>");
  WriteJpeg(path, {{"Exif.Image.Make", "DJI"}}, packet);
  const ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.gimbal_roll_pitch_yaw_deg.has_value());
  EXPECT_EQ(*m.gimbal_roll_pitch_yaw_deg, Eigen::Vector3d(0.0, -89.9, 45.0));
}

TEST(ReadImageMetadata, HeadingOnlyGpsImgDirection) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  WriteJpeg(path,
            {{"Exif.GPSInfo.GPSImgDirectionRef", "M"},
             {"Exif.GPSInfo.GPSImgDirection", "2715/10"}},
            "");
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_EQ(m.gps_img_direction_deg, 271.5);
  EXPECT_TRUE(m.gps_img_direction_magnetic);
  EXPECT_FALSE(AttitudeFromMetadata(m).has_value());  // no invented tilt
}

TEST(ReadImageMetadata, DjiDewarpData) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  WriteJpeg(path,
            {{"Exif.Image.Make", "DJI"},
             {"Exif.Photo.PixelXDimension", "5472"},
             {"Exif.Photo.PixelYDimension", "3648"},
             {"Exif.Photo.FocalLength", "88/10"},
             {"Exif.Photo.FocalPlaneXResolution", "5472/13"},
             {"Exif.Photo.FocalPlaneResolutionUnit", "4"}},
            XmpPacket({{"drone-dji", kDjiNs}},
                      {{"drone-dji:DewarpData",
                        "2018-09-04;3678.87,3671.84,10.69,-27.61,-0.268652,"
                        "0.114663,0.0000152459,-0.000266688,-0.0356468"}}));
  const ImageMetadata m = ReadImageMetadata(path);
  ASSERT_TRUE(m.dji_dewarp.has_value());
  EXPECT_EQ(m.dji_dewarp->focal_length_px, Eigen::Vector2d(3678.87, 3671.84));
  EXPECT_EQ(CalibrationSourceOf(m), "DJI DewarpData");
  const std::optional<Camera> camera = CameraFromMetadata(m);
  ASSERT_TRUE(camera.has_value());
  // p = 13 / 5472 mm; c = (3678.87 + 3671.84) / 2 p = 3675.355 p = 8.7317 mm
  // (EXIF 8.8 mm); x0 = 10.69 p, y0 = +27.61 p (y' up).
  const double p = 13.0 / 5472;
  EXPECT_NEAR(camera->camera_constant_mm, 3675.355 * p, 1e-12);
  EXPECT_NEAR(camera->principal_point_mm.x(), 10.69 * p, 1e-15);
  EXPECT_NEAR(camera->principal_point_mm.y(), 27.61 * p, 1e-15);
  EXPECT_EQ(camera->k1, -0.268652);
  EXPECT_EQ(camera->k2, 0.114663);
  EXPECT_EQ(camera->k3, -0.0356468);
  EXPECT_EQ(camera->p1, -0.000266688);   // p2 of OpenCV
  EXPECT_EQ(camera->p2, -0.0000152459);  // -p1 of OpenCV
  EXPECT_TRUE(camera->nominal);
}

// A JPEG resized by software that kept the camera's EXIF: the stored grid
// (64 x 48, from the SOF marker) is the camera's size, and the pitch of
// FocalPlaneXResolution (250 px/mm = 0.004 mm on the EXIF 4000 x 3000) is
// scaled to it: 4000 / 64 = 62.5 EXIF pixels per pixel, p = 0.25 mm. The
// Orientation tag (6) changes nothing: the camera is the stored grid.
TEST(ReadImageMetadata, DecodedSizeOverridesExifSize) {
  testing::TempDir dir;
  const std::string path = dir / "resized.jpg";
  WriteJpeg(path,
            {{"Exif.Image.Model", "X"},
             {"Exif.Image.Orientation", "6"},
             {"Exif.Photo.PixelXDimension", "4000"},
             {"Exif.Photo.PixelYDimension", "3000"},
             {"Exif.Photo.FocalLength", "8/1"},
             {"Exif.Photo.FocalPlaneXResolution", "250/1"},
             {"Exif.Photo.FocalPlaneResolutionUnit", "4"}},
            "",
            cv::Size(64, 48));
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_EQ(m.width_px, 64);
  EXPECT_EQ(m.height_px, 48);
  EXPECT_EQ(m.exif_width_px, 4000);
  EXPECT_EQ(m.exif_height_px, 3000);
  EXPECT_EQ(m.orientation, 6);
  EXPECT_EQ(ExifPixelsPerImagePixel(m), 62.5);
  EXPECT_THAT(ImageSizeNote(m),
              HasSubstr("EXIF PixelX/YDimension 4000x3000 differs from the "
                        "stored grid 64x48; FocalPlaneXResolution pixel "
                        "pitch x 62.5"));
  std::optional<Camera> camera = CameraFromMetadata(m);
  ASSERT_TRUE(camera.has_value());
  EXPECT_EQ(camera->width_px, 64);
  EXPECT_EQ(camera->height_px, 48);
  EXPECT_NEAR(camera->pixel_pitch_mm, 0.25, 1e-15);
  EXPECT_EQ(camera->camera_constant_mm, 8.0);

  // Pixels rotated by software (stored 48 x 64, EXIF still 4000 x 3000):
  // the axes match crosswise, 3000 / 48 = 62.5 again.
  WriteJpeg(path,
            {{"Exif.Photo.PixelXDimension", "4000"},
             {"Exif.Photo.PixelYDimension", "3000"},
             {"Exif.Photo.FocalLength", "8/1"},
             {"Exif.Photo.FocalPlaneXResolution", "250/1"},
             {"Exif.Photo.FocalPlaneResolutionUnit", "4"}},
            "",
            cv::Size(48, 64));
  const ImageMetadata rotated = ReadImageMetadata(path);
  EXPECT_EQ(rotated.orientation, 1);  // absent
  EXPECT_EQ(ExifPixelsPerImagePixel(rotated), 62.5);
  EXPECT_THAT(ImageSizeNote(rotated), HasSubstr("(transposed"));
  camera = CameraFromMetadata(rotated);
  ASSERT_TRUE(camera.has_value());
  EXPECT_EQ(camera->width_px, 48);
  EXPECT_NEAR(camera->pixel_pitch_mm, 0.25, 1e-15);

  // No focal-plane resolution: the 35 mm equivalent on the long side of the
  // stored grid, 36 mm * 3.61 / 20 = 6.498 mm over 64 px.
  WriteJpeg(path,
            {{"Exif.Photo.PixelXDimension", "4000"},
             {"Exif.Photo.PixelYDimension", "2250"},
             {"Exif.Photo.FocalLength", "361/100"},
             {"Exif.Photo.FocalLengthIn35mmFilm", "20"}},
            "",
            cv::Size(64, 36));
  const ImageMetadata small = ReadImageMetadata(path);
  EXPECT_THAT(ImageSizeNote(small), HasSubstr("4000x2250 differs"));
  camera = CameraFromMetadata(small);
  ASSERT_TRUE(camera.has_value());
  EXPECT_NEAR(camera->pixel_pitch_mm, 6.498 / 64, 1e-15);

  // The same size in EXIF and in the grid: no note, factor 1.
  WriteJpeg(path,
            {{"Exif.Photo.PixelXDimension", "64"},
             {"Exif.Photo.PixelYDimension", "48"}},
            "",
            cv::Size(64, 48));
  const ImageMetadata same = ReadImageMetadata(path);
  EXPECT_EQ(ImageSizeNote(same), "");
  EXPECT_EQ(ExifPixelsPerImagePixel(same), 1.0);
}

// DewarpData is in pixels of the EXIF size: after a resize to 96 x 64
// (5472 / 96 = 57 EXIF pixels per pixel) c and the principal point stay the
// same in mm (p_exif = 13 / 5472 mm), the pitch grows 57 times.
TEST(ReadImageMetadata, DjiDewarpDataResized) {
  testing::TempDir dir;
  const std::string path = dir / "a.jpg";
  WriteJpeg(path,
            {{"Exif.Image.Make", "DJI"},
             {"Exif.Photo.PixelXDimension", "5472"},
             {"Exif.Photo.PixelYDimension", "3648"},
             {"Exif.Photo.FocalLength", "88/10"},
             {"Exif.Photo.FocalPlaneXResolution", "5472/13"},
             {"Exif.Photo.FocalPlaneResolutionUnit", "4"}},
            XmpPacket({{"drone-dji", kDjiNs}},
                      {{"drone-dji:DewarpData",
                        "2018-09-04;3678.87,3671.84,10.69,-27.61,-0.268652,"
                        "0.114663,0.0000152459,-0.000266688,-0.0356468"}}),
            cv::Size(96, 64));
  const ImageMetadata m = ReadImageMetadata(path);
  EXPECT_EQ(m.width_px, 96);
  EXPECT_EQ(CalibrationSourceOf(m), "DJI DewarpData");
  const std::optional<Camera> camera = CameraFromMetadata(m);
  ASSERT_TRUE(camera.has_value());
  const double p_exif = 13.0 / 5472;
  EXPECT_NEAR(camera->pixel_pitch_mm, 57 * p_exif, 1e-15);
  EXPECT_NEAR(camera->camera_constant_mm, 3675.355 * p_exif, 1e-12);
  EXPECT_NEAR(camera->principal_point_mm.x(), 10.69 * p_exif, 1e-15);
  EXPECT_NEAR(camera->principal_point_mm.y(), 27.61 * p_exif, 1e-15);
}

// A folder of resized JPEGs: the nominal camera is the stored grid; a
// project camera of the EXIF size is an error naming the decoded size.
TEST(LoadProjectFromExif, ResizedImages) {
  testing::TempDir dir;
  for (const char* name : {"a.jpg", "b.jpg"}) {
    WriteJpeg(dir / (std::string("imgs/") + name),
              {{"Exif.Image.Model", "X"},
               {"Exif.Image.Orientation", "8"},
               {"Exif.Photo.PixelXDimension", "4000"},
               {"Exif.Photo.PixelYDimension", "3000"},
               {"Exif.Photo.FocalLength", "8/1"},
               {"Exif.Photo.FocalPlaneXResolution", "250/1"},
               {"Exif.Photo.FocalPlaneResolutionUnit", "4"}},
              "",
              cv::Size(64, 48));
  }
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: imgs\n"
                         "origin: [46, 7, 0]\n");
  const Project project = LoadProject(dir / "project.yaml");
  ASSERT_EQ(project.cameras.size(), 1u);
  const Camera& camera = project.cameras.begin()->second;
  EXPECT_EQ(camera.width_px, 64);
  EXPECT_EQ(camera.height_px, 48);
  EXPECT_NEAR(camera.pixel_pitch_mm, 0.25, 1e-15);

  testing::WriteTextFile(
      dir / "project.yaml",
      "crs: EPSG:4979\nimages: imgs\norigin: [46, 7, 0]\n"
      "cameras:\n  - {id: 1, camera_constant_mm: 8, "
      "pixel_pitch_mm: 0.004, image_size_px: [4000, 3000]}\n");
  try {
    LoadProject(dir / "project.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr(dir / "imgs/a.jpg" +
                          ": field 'image': image size 64x48 differs from "
                          "camera 1's 4000x3000"));
  }
}

// Each present but malformed tag: an InputError naming file and tag.
TEST(ReadImageMetadata, MalformedTags) {
  testing::TempDir dir;
  const std::string path = dir / "bad.jpg";
  const std::map<std::string, std::string> pix4d = {{"Camera", kPix4dNs}};
  const Properties angles = {
      {"Camera:Roll", "1"}, {"Camera:Pitch", "2"}, {"Camera:Yaw", "3"}};
  struct Case {
    std::map<std::string, std::string> ns;
    Properties properties;
    std::string field;
  };
  const std::vector<Case> cases = {
      {pix4d,
       {{"Camera:Roll", "1"}, {"Camera:Pitch", "2"}, {"Camera:Yaw", "abc"}},
       "Xmp.Camera.Yaw"},
      {pix4d, {{"Camera:Roll", "1"}, {"Camera:Pitch", "2"}}, "Xmp.Camera.Roll"},
      {pix4d,
       {{"Camera:Roll", "1"}, {"Camera:Pitch", "2"}, {"Camera:Yaw", "1e9"}},
       "Xmp.Camera.Yaw"},
      {pix4d, {{"Camera:GPSXYAccuracy", "-1"}}, "Xmp.Camera.GPSXYAccuracy"},
      {pix4d, {{"Camera:GPSZAccuracy", "n/a"}}, "Xmp.Camera.GPSZAccuracy"},
      {pix4d,
       {{"Camera:PerspectiveDistortion", "0.1,0.2,0.3,0.4"}},
       "Xmp.Camera.PerspectiveDistortion"},
      {pix4d,
       {{"Camera:PrincipalPoint", "3.0;2.2"}},
       "Xmp.Camera.PrincipalPoint"},
      {pix4d, {{"Camera:LineReadoutTime", "-1"}}, "Xmp.Camera.LineReadoutTime"},
      {pix4d,
       {{"Camera:LineReadoutTime", "fast"}},
       "Xmp.Camera.LineReadoutTime"},
      {pix4d,
       {{"Camera:PerspectiveFocalLength", "0"}},
       "Xmp.Camera.PerspectiveFocalLength"},
      {{{"sfc", kSenseflyCameraNs}},
       {{"sfc:Roll", "x"}, {"sfc:Pitch", "0"}, {"sfc:Yaw", "0"}},
       "Xmp.sfc.Roll"},
      {{{"sensefly", kSenseflyNs}},
       {{"sensefly:RollAngle", "1"}, {"sensefly:Heading", "2"}},
       "Xmp.sensefly.RollAngle"},
      {{{"sensefly", kSenseflyNs}},
       {{"sensefly:AltitudeWGS84", "high"}},
       "Xmp.sensefly.AltitudeWGS84"},
      {{{"drone-dji", kDjiNs}},
       {{"drone-dji:GpsLatitude", "north"}, {"drone-dji:GpsLongitude", "9"}},
       "Xmp.drone-dji.GpsLatitude"},
      {{{"drone-dji", kDjiNs}},
       {{"drone-dji:GpsLatitude", "91"}, {"drone-dji:GpsLongtitude", "9"}},
       "Xmp.drone-dji.GpsLatitude"},
      {{{"drone-dji", kDjiNs}},
       {{"drone-dji:GpsLongtitude", "9"}},
       "Xmp.drone-dji.GpsLongtitude"},
      {{{"drone-dji", kDjiNs}},
       {{"drone-dji:DewarpData", "2018-09-04;3678.87,3671.84"}},
       "Xmp.drone-dji.DewarpData"},
      {{{"drone-dji", kDjiNs}},
       {{"drone-dji:RelativeAltitude", "+39.8m"}},
       "Xmp.drone-dji.RelativeAltitude"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    WriteJpeg(path, {{"Exif.Image.Make", "X"}}, XmpPacket(c.ns, c.properties));
    ExpectInputError(path, c.field);
  }
  WriteJpeg(path, {{"Exif.GPSInfo.GPSImgDirection", "400/1"}}, "");
  ExpectInputError(path, "Exif.GPSInfo.GPSImgDirection");
  WriteJpeg(path,
            {{"Exif.GPSInfo.GPSImgDirectionRef", "X"},
             {"Exif.GPSInfo.GPSImgDirection", "40/1"}},
            "");
  ExpectInputError(path, "Exif.GPSInfo.GPSImgDirectionRef");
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
  const Eigen::Matrix3d r =
      project.images[2].gnss_imu.mapping_from_nav *
      RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()) *
      project.nominal_body_from_camera;
  Eigen::Matrix3d dji_gimbal;
  dji_gimbal << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  EXPECT_LT(
      (r - project.images[2].gnss_imu.mapping_from_nav *
               RotationFromRollPitchYaw(0.0, DegToRad(-89.9), DegToRad(45.0)) *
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
    // Unmodified files: the decoded grid is the EXIF size.
    EXPECT_EQ(m.exif_width_px, m.width_px);
    EXPECT_EQ(m.exif_height_px, m.height_px);
    EXPECT_EQ(ImageSizeNote(m), "");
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

// The Parrot Sequoia images of a fixed wing (README there): Pix4D Camera:
// angles equal to exiftool's, GPS accuracy, and the camera attitude against
// the flight lines: image y' (the top of the image, forward) must point
// along the line's ground track within the crab angle, and the view axis
// must be within 12 deg of nadir (roll -4.4..+7.0, pitch +2.2..+8.0 deg in
// this subset, so at most about sqrt(7^2 + 8^2) = 10.6 deg). The README
// gives the crab as "about 25-30 deg"; from its CSV by hand it reaches
// 30.5 deg (0092: yaw 330.819 = -29.181 deg, track from 0090 to 0092
// +1.34 deg), hence a 35 deg bound: a wrong image axis would be 90 deg off,
// a wrong direction 180 deg. The azimuth of y' = body x is the yaw itself
// (Rz(y) Ry(p) Rx(r) e_x does not depend on r, and p only tilts it).
TEST(ReadImageMetadata, GarfieldSequoia) {
  const std::string data = testing::SharedDataDir();
  const std::string folder = data + "/garfield_sequoia";
  if (data.empty() || !std::filesystem::is_directory(folder + "/images")) {
    GTEST_SKIP() << "../shared/data/garfield_sequoia is absent";
  }
  const CsvTable table = CsvTable::Read(folder + "/exif_pose_metadata.csv", {});
  ASSERT_EQ(table.NumRows(), 10u);
  std::map<std::string, Eigen::Vector2d> lat_lon;  // by frame number
  for (size_t row = 0; row < table.NumRows(); ++row) {
    const std::string file = table.GetString(row, "file");
    lat_lon[file.substr(18, 4)] = Eigen::Vector2d(table.GetDouble(row, "lat"),
                                                  table.GetDouble(row, "lon"));
  }
  // The README's four lines, first and last frame of each.
  const std::map<std::string, std::pair<std::string, std::string>> line_of = {
      {"0090", {"0090", "0092"}},
      {"0091", {"0090", "0092"}},
      {"0092", {"0090", "0092"}},
      {"0011", {"0011", "0013"}},
      {"0012", {"0011", "0013"}},
      {"0013", {"0011", "0013"}},
      {"0123", {"0123", "0124"}},
      {"0124", {"0123", "0124"}},
      {"0125", {"0125", "0126"}},
      {"0126", {"0125", "0126"}}};
  for (size_t row = 0; row < table.NumRows(); ++row) {
    const std::string file = table.GetString(row, "file");
    SCOPED_TRACE(file);
    const ImageMetadata m = ReadImageMetadata(folder + "/images/" + file);
    EXPECT_EQ(m.make, "Parrot");
    EXPECT_EQ(m.width_px, 4608);  // decoded; the EXIF size agrees
    EXPECT_EQ(m.height_px, 3456);
    EXPECT_EQ(ImageSizeNote(m), "");
    EXPECT_EQ(m.position_source, PositionSource::EXIF_GPS);
    ASSERT_TRUE(m.lat_lon_h.has_value());
    EXPECT_NEAR(m.lat_lon_h->x(), table.GetDouble(row, "lat"), 1e-12);
    EXPECT_NEAR(m.lat_lon_h->y(), table.GetDouble(row, "lon"), 1e-12);
    EXPECT_NEAR(m.lat_lon_h->z(), table.GetDouble(row, "gps_alt_m"), 1e-9);
    ASSERT_TRUE(m.camera_roll_pitch_yaw_deg.has_value());
    EXPECT_EQ(m.camera_namespace, AttitudeSource::PIX4D_CAMERA);
    EXPECT_EQ(*m.camera_roll_pitch_yaw_deg,
              Eigen::Vector3d(table.GetDouble(row, "roll"),
                              table.GetDouble(row, "pitch"),
                              table.GetDouble(row, "yaw")));
    EXPECT_EQ(m.gnss_sigma_xy_m, table.GetDouble(row, "gps_xy_acc_m"));
    EXPECT_EQ(m.gnss_sigma_z_m, table.GetDouble(row, "gps_z_acc_m"));
    EXPECT_EQ(CalibrationSourceOf(m), "Pix4D Camera:Perspective*");

    const std::optional<MetadataAttitude> a = AttitudeFromMetadata(m);
    ASSERT_TRUE(a.has_value());
    const Eigen::Matrix3d r = NavFromCamera(a->aerial_roll_pitch_yaw_rad);
    // Ground track of the line (flat earth over 150 m: north, east).
    const auto& [first, last] = line_of.at(file.substr(18, 4));
    const Eigen::Vector2d d = lat_lon.at(last) - lat_lon.at(first);
    const double track_deg = RadToDeg(
        std::atan2(d.y() * std::cos(DegToRad(lat_lon.at(first).x())), d.x()));
    const double top_deg = RadToDeg(std::atan2(r(1, 1), r(0, 1)));
    double crab_deg = top_deg - track_deg;
    crab_deg -= 360.0 * std::round(crab_deg / 360.0);
    const double off_nadir_deg = RadToDeg(std::acos(-r(2, 2)));
    std::cout << file.substr(18, 4) << ": track " << track_deg
              << " deg, image top " << top_deg << " deg, crab " << crab_deg
              << " deg, off nadir " << off_nadir_deg << " deg\n";
    EXPECT_LT(std::abs(crab_deg), 35.0);
    const double yaw_deg = table.GetDouble(row, "yaw");
    EXPECT_NEAR(top_deg, yaw_deg - 360.0 * std::round(yaw_deg / 360.0), 1e-9);
    EXPECT_LT(off_nadir_deg, 12.0);
  }
}

// The folder as a project: positions with the receiver's sigmas, Pix4D
// attitudes as they are, the factory calibration as the nominal camera,
// four strips (two N-S lines, then W and E lines at a 180 deg turn).
TEST(LoadProjectFromExif, GarfieldSequoia) {
  const std::string data = testing::SharedDataDir();
  const std::string images = data + "/garfield_sequoia/images";
  if (data.empty() || !std::filesystem::is_directory(images)) {
    GTEST_SKIP() << "../shared/data/garfield_sequoia is absent";
  }
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml",
                         "crs: EPSG:4979\nimages: " + images + "\n");
  const Project project = LoadProject(dir / "project.yaml");
  ASSERT_EQ(project.images.size(), 10u);
  ASSERT_EQ(project.cameras.size(), 1u);
  const Camera& camera = project.cameras.begin()->second;
  EXPECT_EQ(camera.camera_constant_mm, 4.812073);
  EXPECT_TRUE(camera.nominal);
  EXPECT_EQ(camera.k1, 0.178441961);
  EXPECT_EQ(project.nominal_body_from_camera, DefaultBodyFromCameraMounting());
  // IMG_161122_163338_0011 (first by name): sigma (1.782, 1.782, 2.468) m,
  // yaw 205.902 deg wrapped to -154.098.
  const Image& first = project.images[0];
  EXPECT_EQ(first.name, "IMG_161122_163338_0011_RGB.JPG");
  ASSERT_TRUE(first.gnss_imu.has_position && first.gnss_imu.has_attitude);
  ASSERT_TRUE(first.gnss_imu.position_sigma_m.has_value());
  EXPECT_EQ(*first.gnss_imu.position_sigma_m,
            Eigen::Vector3d(1.782, 1.782, 2.468));
  EXPECT_NEAR(first.gnss_imu.roll_pitch_yaw_rad.z(), DegToRad(-154.098), 1e-12);
  EXPECT_NEAR(first.gnss_imu.roll_pitch_yaw_rad.x(), DegToRad(-1.62239), 1e-12);
  std::map<StripId, int> per_strip;
  for (const Image& image : project.images) ++per_strip[image.strip_id];
  EXPECT_EQ(per_strip.size(), 4u);
}

// Kite photographs from a Canon compact: no GNSS, no attitude, XMP
// xmp:Rating only, EXIF Orientation 8. Read without error, nothing invented.
TEST(ReadImageMetadata, BoruszynKap) {
  const std::string data = testing::SharedDataDir();
  const std::string folder = data + "/boruszyn_kap_gcp/images";
  if (data.empty() || !std::filesystem::is_directory(folder)) {
    GTEST_SKIP() << "../shared/data/boruszyn_kap_gcp is absent";
  }
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    SCOPED_TRACE(entry.path().string());
    ForgetCustomNamespaces();
    const ImageMetadata m = ReadImageMetadata(entry.path().string());
    EXPECT_EQ(m.make, "Canon");
    EXPECT_EQ(m.width_px, 4608);
    EXPECT_EQ(m.height_px, 3456);
    EXPECT_EQ(m.exif_width_px, 4608);
    EXPECT_EQ(m.exif_height_px, 3456);
    EXPECT_EQ(m.orientation, 8);  // logged, not applied
    EXPECT_FALSE(m.lat_lon_h.has_value());
    EXPECT_FALSE(AttitudeFromMetadata(m).has_value());
    EXPECT_FALSE(m.gps_img_direction_deg.has_value());
    EXPECT_EQ(CalibrationSourceOf(m), "EXIF focal length");
    ++n;
  }
  EXPECT_EQ(n, 10);
}

}  // namespace
}  // namespace aat

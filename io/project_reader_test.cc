// SPDX-License-Identifier: BSD-3-Clause
// LoadProject (io/project_reader.cc): a hand-made project checked against
// hand-derived numbers and GeographicLib, and one test per kind of bad input.
#include "core/logging.h"
#include "core/rotation.h"
#include "io/project_io.h"
#include "tests/test_utils.h"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>

namespace aat {
namespace {

using ::testing::HasSubstr;

// A small UTM 32N project (origin given) with three images in one strip,
// two ground points and two image measurements. Tests replace single files.
class ProjectFiles {
 public:
  ProjectFiles() {
    files_["project.yaml"] =
        "crs: EPSG:32632\n"                // line 1
        "angle_unit: gon\n"                // line 2
        "origin: [48.0, 9.0, 0.0]\n"       // line 3
        "gnss_imu: gnss.csv\n"             // line 4
        "ground_points: gcp.csv\n"         // line 5
        "image_measurements: meas.csv\n"   // line 6
        "cameras:\n"                       // line 7
        "  - id: 1\n"                      // line 8
        "    name: test\n"                 // line 9
        "    camera_constant_mm: 100.0\n"  // line 10
        "    principal_point_mm: [0.01, -0.02]\n"
        "    pixel_pitch_mm: 0.01\n"        // line 12
        "    image_size_px: [1000, 800]\n"  // line 13
        "lever_arm:\n"                      // line 14
        "  offset_m: [0.1, 0.2, -0.3]\n"
        "  frame: camera\n"
        "stochastic_model:\n"
        "  image_sigma_um: 3\n"
        "  imu_sigma_mgon: [1, 2, 3]\n";
    files_["gnss.csv"] =
        "image,time,X,Y,Z,roll,pitch,yaw,strip,sigma_X,sigma_Y,sigma_Z\n"
        "a.jpg,0,500000,5316000,1000,0,0,100,1,,,\n"
        "b.jpg,10,500500,5316000,1000,0,0,100,1,0.05,0.05,0.1\n"
        "c.jpg,20,501000,5316100,1010,0.5,-0.5,100,2,,,\n";
    files_["gcp.csv"] =
        "id,X,Y,Z,sigma_xy,sigma_z,role\n"
        "P1,500200,5316100,300,0.02,0.03,control\n"
        "P2,500700,5315900,310,,,check\n";
    files_["meas.csv"] =
        "image,point,col,row,sigma_px\n"
        "a.jpg,P1,100,50,0.5\n"
        "b.jpg,P2,600.25,399.5,\n";
  }

  std::string& operator[](const std::string& name) { return files_[name]; }
  void Erase(const std::string& name) { files_.erase(name); }

  // Writes every file into `dir`, returns the project.yaml path.
  std::string Write(const testing::TempDir& dir) const {
    for (const auto& [name, text] : files_) {
      testing::WriteTextFile(dir / name, text);
    }
    return dir / "project.yaml";
  }

 private:
  std::map<std::string, std::string> files_;
};

// Loads the project and expects exactly one InputError whose message names
// `file:line:` and the field; returns the message.
std::string ExpectInputError(const ProjectFiles& files,
                             const std::string& file,
                             int line,
                             const std::string& field) {
  testing::TempDir dir;
  const std::string yaml = files.Write(dir);
  std::string message;
  int errors = 0;
  try {
    LoadProject(yaml);
  } catch (const InputError& e) {
    message = e.what();
    ++errors;
  }
  EXPECT_EQ(errors, 1) << "expected one InputError";
  const std::string where =
      dir / file + (line > 0 ? ":" + std::to_string(line) : "") + ":";
  EXPECT_THAT(message, HasSubstr(where)) << message;
  if (!field.empty()) {
    EXPECT_THAT(message, HasSubstr("field '" + field + "'")) << message;
  }
  // One line, shown as is by the CLI.
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  return message;
}

TEST(LoadProject, Nominal) {
  testing::TempDir dir;
  const Project project = LoadProject(ProjectFiles().Write(dir));
  EXPECT_EQ(project.crs, "EPSG:32632");
  EXPECT_EQ(project.angle_unit, AngleUnit::GON);
  ASSERT_EQ(project.cameras.size(), 1u);
  const Camera& camera = project.cameras.at(1);
  EXPECT_EQ(camera.camera_constant_mm, 100.0);
  EXPECT_EQ(camera.principal_point_mm, Eigen::Vector2d(0.01, -0.02));
  EXPECT_EQ(camera.width_px, 1000);
  EXPECT_EQ(camera.height_px, 800);
  EXPECT_EQ(project.lever_arm.frame, LeverArmFrame::CAMERA);
  EXPECT_EQ(project.lever_arm.offset_m, Eigen::Vector3d(0.1, 0.2, -0.3));
  EXPECT_DOUBLE_EQ(project.stochastic.image_sigma_mm, 0.003);
  // 1 mgon = pi / 200000 rad.
  EXPECT_NEAR(project.stochastic.imu_sigma_rad.z(), 3 * kPi / 200000, 1e-18);
  // No mounting given: the aerial default of DESIGN.md.
  EXPECT_EQ(project.nominal_body_from_camera, DefaultBodyFromCameraMounting());

  // Images: ids 1..3 in file order, camera 1, strips from the column.
  ASSERT_EQ(project.images.size(), 3u);
  EXPECT_TRUE(project.strip_options.from_column);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(project.images[i].image_id, i + 1);
    EXPECT_EQ(project.images[i].camera_id, 1u);
  }
  EXPECT_EQ(project.images[0].name, "a.jpg");
  EXPECT_EQ(project.images[2].strip_id, 2);
  EXPECT_EQ(project.images[2].time_s, 20.0);
  const GnssImuObservation& c = project.images[2].gnss_imu;
  EXPECT_TRUE(c.has_position && c.has_attitude);
  // roll 0.5 gon = 0.5 * pi / 200 rad; yaw 100 gon = pi / 2.
  EXPECT_NEAR(c.roll_pitch_yaw_rad.x(), 0.5 * kPi / 200, 1e-15);
  EXPECT_NEAR(c.roll_pitch_yaw_rad.y(), -0.5 * kPi / 200, 1e-15);
  EXPECT_NEAR(c.roll_pitch_yaw_rad.z(), kPi / 2, 1e-15);
  EXPECT_FALSE(project.images[0].gnss_imu.position_sigma_m.has_value());
  ASSERT_TRUE(project.images[1].gnss_imu.position_sigma_m.has_value());
  EXPECT_EQ(*project.images[1].gnss_imu.position_sigma_m,
            Eigen::Vector3d(0.05, 0.05, 0.1));

  // Ground points: ids 1, 2; the second takes the default sigma.
  ASSERT_EQ(project.ground_points.size(), 2u);
  EXPECT_EQ(project.ground_points[0].point_id, 1u);
  EXPECT_EQ(project.ground_points[0].sigma_xy_m, 0.02);
  EXPECT_EQ(project.ground_points[0].sigma_z_m, 0.03);
  EXPECT_EQ(project.ground_points[1].sigma_xy_m, 0.01);
  EXPECT_EQ(project.ground_points[1].role, GroundPointRole::CHECK);

  // Image measurements, pixel -> mm by hand (W = 1000, H = 800, p = 0.01):
  // x' = (100 - 499.5) * 0.01 = -3.995, y' = (399.5 - 50) * 0.01 = 3.495;
  // x' = (600.25 - 499.5) * 0.01 = 1.0075, y' = (399.5 - 399.5) * 0.01 = 0.
  ASSERT_EQ(project.measurements.size(), 2u);
  EXPECT_EQ(project.measurements[0].image_id, 1u);
  EXPECT_EQ(project.measurements[0].point_id, 1u);
  EXPECT_NEAR(project.measurements[0].xy_mm.x(), -3.995, 1e-12);
  EXPECT_NEAR(project.measurements[0].xy_mm.y(), 3.495, 1e-12);
  EXPECT_NEAR(project.measurements[0].sigma_mm, 0.005, 1e-15);  // 0.5 px
  EXPECT_EQ(project.measurements[1].point_id, 2u);
  EXPECT_NEAR(project.measurements[1].xy_mm.x(), 1.0075, 1e-12);
  EXPECT_NEAR(project.measurements[1].xy_mm.y(), 0.0, 1e-12);
  EXPECT_EQ(project.measurements[1].sigma_mm, 0.0);  // project default
}

// UTM -> mapping frame against GeographicLib (UTMUPS + LocalCartesian), a
// second library independent of PROJ and of core/geodesy.cc; R_n^m against
// LocalCartesian's rotation (ENU at the point -> ENU at the origin).
TEST(LoadProject, ProjectedCrsMatchesGeographicLib) {
  testing::TempDir dir;
  const Project project = LoadProject(ProjectFiles().Write(dir));
  const GeographicLib::LocalCartesian local(48.0, 9.0, 0.0);
  Eigen::Matrix3d enu_from_ned;
  enu_from_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  for (const Image& image : project.images) {
    const Eigen::Vector3d& utm = image.gnss_imu.position_in_crs;
    double lat = 0, lon = 0;
    GeographicLib::UTMUPS::Reverse(32, true, utm.x(), utm.y(), lat, lon);
    double x = 0, y = 0, z = 0;
    std::vector<double> m(9);
    local.Forward(lat, lon, utm.z(), x, y, z, m);
    const Eigen::Vector3d enu(x, y, z);
    EXPECT_LT((image.gnss_imu.position_in_mapping - enu).norm(), 1e-6)
        << image.name << ": " << image.gnss_imu.position_in_mapping.transpose()
        << " vs " << enu.transpose();
    const Eigen::Matrix3d origin_enu_from_point_enu =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
            m.data());
    EXPECT_LT((image.gnss_imu.mapping_from_nav -
               origin_enu_from_point_enu * enu_from_ned)
                  .norm(),
              1e-12)
        << image.name;
  }
  const Eigen::Vector3d& p1 = project.ground_points[0].position_in_crs;
  double lat = 0, lon = 0;
  GeographicLib::UTMUPS::Reverse(32, true, p1.x(), p1.y(), lat, lon);
  double ex = 0, ey = 0, ez = 0;
  local.Forward(lat, lon, p1.z(), ex, ey, ez);
  const Eigen::Vector3d enu(ex, ey, ez);
  EXPECT_LT((project.ground_points[0].position_in_mapping - enu).norm(), 1e-6);
}

// Without `origin`, the frame sits at the centroid of the GNSS positions at
// h = 0; the centroid is taken in ECEF (GeographicLib here).
TEST(LoadProject, DefaultOriginIsGnssCentroid) {
  ProjectFiles files;
  files["project.yaml"].replace(files["project.yaml"].find("origin:"),
                                std::string("origin: [48.0, 9.0, 0.0]").size(),
                                "# no origin");
  files["gnss.csv"] =
      "image,time,lat,lon,h,roll,pitch,yaw\n"
      "a.jpg,0,48.0,9.0,500,0,0,0\n"
      "b.jpg,1,48.2,9.3,700,0,0,0\n"
      "c.jpg,200,48.1,9.1,600,0,0,200\n";
  testing::TempDir dir;
  const Project project = LoadProject(files.Write(dir));
  const auto& earth = GeographicLib::Geocentric::WGS84();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const double lat_lon_h[3][3] = {
      {48.0, 9.0, 500}, {48.2, 9.3, 700}, {48.1, 9.1, 600}};
  for (const auto& p : lat_lon_h) {
    double x = 0, y = 0, z = 0;
    earth.Forward(p[0], p[1], p[2], x, y, z);
    sum += Eigen::Vector3d(x, y, z);
  }
  sum /= 3.0;
  double lat = 0, lon = 0, h = 0;
  earth.Reverse(sum.x(), sum.y(), sum.z(), lat, lon, h);
  EXPECT_NEAR(project.frame->origin_lat_lon_h().x(), lat, 1e-12);
  EXPECT_NEAR(project.frame->origin_lat_lon_h().y(), lon, 1e-12);
  EXPECT_EQ(project.frame->origin_lat_lon_h().z(), 0.0);
  // lat/lon/h input is also given back in the project CRS (UTM 32N).
  double e = 0, n = 0;
  int zone;
  bool north;
  GeographicLib::UTMUPS::Forward(48.2, 9.3, zone, north, e, n, 32);
  EXPECT_NEAR(project.images[1].gnss_imu.position_in_crs.x(), e, 1e-6);
  EXPECT_NEAR(project.images[1].gnss_imu.position_in_crs.y(), n, 1e-6);
  // No strip column: strips derived from time gaps and heading (the 199 s
  // gap and the 200 gon turn start strip 2).
  EXPECT_FALSE(project.strip_options.from_column);
  EXPECT_EQ(project.images[0].strip_id, 1);
  EXPECT_EQ(project.images[1].strip_id, 1);
  EXPECT_EQ(project.images[2].strip_id, 2);
}

TEST(LoadProject, LocalCrsAndMounting) {
  ProjectFiles files;
  files["project.yaml"] =
      "crs: local\n"
      "angle_unit: deg\n"
      "gnss_imu: gnss.csv\n"
      "cameras: [{id: 7, camera_constant_mm: 50, pixel_pitch_mm: 0.005, "
      "image_size_px: [200, 100], rolling_shutter_readout_ms: 30}]\n"
      "mounting: {body_from_camera: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}\n"
      "strips: {max_heading_change_deg: 10, max_time_gap_s: 5}\n";
  files.Erase("gcp.csv");
  files.Erase("meas.csv");
  files["gnss.csv"] =
      "image,time,X,Y,Z,roll,pitch,yaw\n"
      "a.jpg,0,10,20,30,1,2,3\n";
  testing::TempDir dir;
  const Project project = LoadProject(files.Write(dir));
  EXPECT_TRUE(project.frame->is_local());
  EXPECT_EQ(project.images[0].camera_id, 7u);
  EXPECT_EQ(project.images[0].gnss_imu.position_in_mapping,
            Eigen::Vector3d(10, 20, 30));
  EXPECT_EQ(project.nominal_body_from_camera, Eigen::Matrix3d::Identity());
  EXPECT_NEAR(project.cameras.at(7).rolling_shutter_readout_s, 0.030, 1e-15);
  EXPECT_NEAR(project.strip_options.max_heading_change_rad, kPi / 18, 1e-15);
  EXPECT_EQ(project.strip_options.max_time_gap_s, 5.0);
}

// ---- Bad input: project.yaml ----

TEST(LoadProject, CheckPointsKeyHoldsPointsOut) {
  ProjectFiles files;
  files["project.yaml"] += "check_points: [P1]\n";
  testing::TempDir dir;
  const Project project = LoadProject(files.Write(dir));
  ASSERT_EQ(project.ground_points.size(), 2u);
  EXPECT_EQ(project.ground_points[0].role, GroundPointRole::CHECK);
  EXPECT_EQ(project.ground_points[1].role, GroundPointRole::CHECK);
}

TEST(LoadProjectErrors, UnknownCheckPoint) {
  ProjectFiles files;
  files["project.yaml"] += "check_points: [P1, P9]\n";
  EXPECT_THAT(ExpectInputError(files, "project.yaml", 20, "check_points[1]"),
              HasSubstr("unknown ground point 'P9'"));
}

TEST(LoadProjectErrors, UnknownCrs) {
  ProjectFiles files;
  files["project.yaml"].replace(0, 15, "crs: EPSG:99999");
  const std::string message = ExpectInputError(files, "project.yaml", 1, "crs");
  EXPECT_THAT(message, HasSubstr("unknown CRS 'EPSG:99999'"));
}

TEST(LoadProjectErrors, UnknownAngleUnit) {
  ProjectFiles files;
  files["project.yaml"].replace(files["project.yaml"].find("gon"), 3, "grad");
  EXPECT_THAT(ExpectInputError(files, "project.yaml", 2, "angle_unit"),
              HasSubstr("unknown angle unit 'grad'"));
}

TEST(LoadProjectErrors, UnknownTopLevelKey) {
  ProjectFiles files;
  files["project.yaml"] += "colour: blue\n";
  EXPECT_THAT(ExpectInputError(files, "project.yaml", 20, "colour"),
              HasSubstr("unknown key"));
}

TEST(LoadProjectErrors, UnknownNestedKey) {
  ProjectFiles files;
  std::string& yaml = files["project.yaml"];
  yaml.insert(yaml.find("    pixel_pitch_mm"), "    focal_mm: 3\n");
  ExpectInputError(files, "project.yaml", 12, "cameras[0].focal_mm");
  ProjectFiles files2;
  files2["project.yaml"] += "  gnss_sigma: [1, 1, 1]\n";
  ExpectInputError(files2, "project.yaml", 20, "stochastic_model.gnss_sigma");
}

TEST(LoadProjectErrors, BadCameraValues) {
  ProjectFiles files;
  std::string& yaml = files["project.yaml"];
  yaml.replace(yaml.find("100.0"), 5, "-1");
  EXPECT_THAT(ExpectInputError(
                  files, "project.yaml", 10, "cameras[0].camera_constant_mm"),
              HasSubstr("must be > 0"));
  ProjectFiles files2;
  files2["project.yaml"].replace(
      files2["project.yaml"].find("[1000, 800]"), 11, "[1000, 0]");
  ExpectInputError(files2, "project.yaml", 13, "cameras[0].image_size_px");
  ProjectFiles files3;
  files3["project.yaml"].replace(
      files3["project.yaml"].find("0.01\n"), 4, ".nan");
  ExpectInputError(files3, "project.yaml", 12, "cameras[0].pixel_pitch_mm");
  // A negative readout time; absent, the camera has a global shutter.
  ProjectFiles files4;
  EXPECT_EQ(files4["project.yaml"].find("rolling_shutter"), std::string::npos);
  files4["project.yaml"].replace(
      files4["project.yaml"].find("    pixel_pitch_mm"),
      0,
      "    rolling_shutter_readout_ms: -2\n");
  EXPECT_THAT(
      ExpectInputError(
          files4, "project.yaml", 12, "cameras[0].rolling_shutter_readout_ms"),
      HasSubstr(">= 0"));
}

TEST(LoadProjectErrors, ImproperMounting) {
  ProjectFiles files;
  // A reflection (det = -1) is not a rotation.
  files["project.yaml"] +=
      "mounting:\n  body_from_camera: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]\n";
  EXPECT_THAT(
      ExpectInputError(files, "project.yaml", 21, "mounting.body_from_camera"),
      HasSubstr("not a proper rotation"));
}

TEST(LoadProjectErrors, NotYaml) {
  ProjectFiles files;
  files["project.yaml"] = "crs: [unclosed\n";
  ExpectInputError(files, "project.yaml", 0, "");
}

// ---- Bad input: GNSS/IMU CSV ----

TEST(GnssImuErrors, WrongColumnCount) {
  ProjectFiles files;
  files["gnss.csv"] += "d.jpg,30,501000,5316100\n";
  // 4 of 12 fields: the 5th column, Z, is the first without a value.
  EXPECT_THAT(ExpectInputError(files, "gnss.csv", 5, "Z"),
              HasSubstr("wrong number of fields: 4 instead of 12"));
}

TEST(GnssImuErrors, NotANumber) {
  ProjectFiles files;
  std::string& csv = files["gnss.csv"];
  csv.replace(csv.find("500500"), 6, "5OO5OO");
  EXPECT_THAT(ExpectInputError(files, "gnss.csv", 3, "X"),
              HasSubstr("'5OO5OO' is not a finite number"));
}

TEST(GnssImuErrors, NaN) {
  ProjectFiles files;
  std::string& csv = files["gnss.csv"];
  csv.replace(csv.find(",-0.5,"), 6, ",nan,");
  ExpectInputError(files, "gnss.csv", 4, "pitch");
}

TEST(GnssImuErrors, DuplicateImageName) {
  ProjectFiles files;
  std::string& csv = files["gnss.csv"];
  csv.replace(csv.find("c.jpg"), 5, "a.jpg");
  EXPECT_THAT(ExpectInputError(files, "gnss.csv", 4, "image"),
              HasSubstr("duplicate image name 'a.jpg' (first on line 2)"));
}

TEST(GnssImuErrors, UnknownCamera) {
  ProjectFiles files;
  files["gnss.csv"] =
      "image,time,X,Y,Z,roll,pitch,yaw,camera\n"
      "a.jpg,0,500000,5316000,1000,0,0,100,1\n"
      "b.jpg,10,500500,5316000,1000,0,0,100,2\n"
      "c.jpg,20,501000,5316100,1010,0.5,-0.5,100,1\n";
  EXPECT_THAT(ExpectInputError(files, "gnss.csv", 3, "camera"),
              HasSubstr("unknown camera id 2"));
}

TEST(GnssImuErrors, UnknownColumnAndBothPositionForms) {
  ProjectFiles files;
  files["gnss.csv"] = "image,time,X,Y,Z,roll,pitch,yaw,heading\n";
  ExpectInputError(files, "gnss.csv", 1, "heading");
  files["gnss.csv"] = "image,time,X,Y,Z,lat,lon,h,roll,pitch,yaw\n";
  ExpectInputError(files, "gnss.csv", 1, "lat");
  files["gnss.csv"] = "image,time,X,Y,roll,pitch,yaw\n";
  ExpectInputError(files, "gnss.csv", 1, "Z");
}

TEST(GnssImuErrors, BadSigmaAndStrip) {
  ProjectFiles files;
  std::string& csv = files["gnss.csv"];
  csv.replace(csv.find("0.05,0.05,0.1"), 13, "0.05,-1,0.1");
  ExpectInputError(files, "gnss.csv", 3, "sigma_Y");
  ProjectFiles files2;
  std::string& csv2 = files2["gnss.csv"];
  csv2.replace(csv2.find(",100,2,"), 7, ",100,0,");
  ExpectInputError(files2, "gnss.csv", 4, "strip");
}

TEST(GnssImuErrors, ImageMissingFromFolder) {
  ProjectFiles files;
  files["project.yaml"] += "images: imgs\n";
  files["imgs/a.jpg"] = "x";
  files["imgs/b.jpg"] = "x";
  EXPECT_THAT(ExpectInputError(files, "gnss.csv", 4, "image"),
              HasSubstr("no such file in the image folder"));
}

// ---- Bad input: ground points CSV ----

TEST(GroundPointErrors, WrongColumnCountNotANumberNaNDuplicate) {
  ProjectFiles files;
  files["gcp.csv"] += "P3,500000,5316000\n";
  ExpectInputError(files, "gcp.csv", 4, "Z");
  ProjectFiles files2;
  files2["gcp.csv"].replace(files2["gcp.csv"].find("300"), 3, "3x0");
  ExpectInputError(files2, "gcp.csv", 2, "Z");
  ProjectFiles files3;
  files3["gcp.csv"].replace(files3["gcp.csv"].find("0.02"), 4, "NaN");
  ExpectInputError(files3, "gcp.csv", 2, "sigma_xy");
  ProjectFiles files4;
  files4["gcp.csv"].replace(files4["gcp.csv"].find("P2"), 2, "P1");
  EXPECT_THAT(ExpectInputError(files4, "gcp.csv", 3, "id"),
              HasSubstr("duplicate point id 'P1'"));
  ProjectFiles files5;
  files5["gcp.csv"].replace(files5["gcp.csv"].find("check"), 5, "tie");
  ExpectInputError(files5, "gcp.csv", 3, "role");
}

TEST(GroundPointErrors, LatitudeOutOfRange) {
  ProjectFiles files;
  files["gcp.csv"] =
      "id,lat,lon,h\n"
      "P1,48.1,9.1,300\n"
      "P2,91.0,9.1,300\n";
  files["meas.csv"] = "image,point,col,row\n";
  EXPECT_THAT(ExpectInputError(files, "gcp.csv", 3, "lat"),
              HasSubstr("|lat| must be <= 90"));
}

// ---- Bad input: image measurements CSV ----

TEST(MeasurementErrors, UnknownImageAndPoint) {
  ProjectFiles files;
  files["meas.csv"] += "z.jpg,P1,1,1,\n";
  EXPECT_THAT(ExpectInputError(files, "meas.csv", 4, "image"),
              HasSubstr("unknown image 'z.jpg'"));
  ProjectFiles files2;
  files2["meas.csv"] += "c.jpg,P9,1,1,\n";
  EXPECT_THAT(ExpectInputError(files2, "meas.csv", 4, "point"),
              HasSubstr("unknown point 'P9'"));
}

TEST(LoadProject, TiePoints) {
  // Tie-point names get ids 1, 2, ... in order of first appearance; pixel
  // (500, 400) of a 1000 x 800 camera of 0.01 mm pitch is
  // x' = (500 - 499.5) 0.01 = 0.005 mm, y' = (399.5 - 400) 0.01 = -0.005 mm.
  ProjectFiles files;
  files["project.yaml"] += "tie_points: ties.csv\n";
  files["ties.csv"] =
      "image,point,col,row\n"
      "a.jpg,T7,500,400\n"
      "b.jpg,T7,10,20\n"
      "b.jpg,T3,30,40\n";
  testing::TempDir dir;
  const Project project = LoadProject(files.Write(dir));
  ASSERT_EQ(project.tie_measurements.size(), 3u);
  EXPECT_EQ(project.tie_measurements[0].point_id, 1u);
  EXPECT_EQ(project.tie_measurements[1].point_id, 1u);
  EXPECT_EQ(project.tie_measurements[2].point_id, 2u);
  EXPECT_EQ(project.tie_measurements[2].image_id, 2u);
  EXPECT_NEAR(project.tie_measurements[0].xy_mm.x(), 0.005, 1e-12);
  EXPECT_NEAR(project.tie_measurements[0].xy_mm.y(), -0.005, 1e-12);
  // Ground-point measurements are unaffected.
  EXPECT_EQ(project.measurements.size(), 2u);
}

TEST(MeasurementErrors, TiePointUnknownImageAndDuplicate) {
  ProjectFiles files;
  files["project.yaml"] += "tie_points: ties.csv\n";
  files["ties.csv"] = "image,point,col,row\na.jpg,T1,5,5\nz.jpg,T1,5,5\n";
  EXPECT_THAT(ExpectInputError(files, "ties.csv", 3, "image"),
              HasSubstr("unknown image 'z.jpg'"));
  files["ties.csv"] = "image,point,col,row\na.jpg,T1,5,5\na.jpg,T1,6,6\n";
  EXPECT_THAT(ExpectInputError(files, "ties.csv", 3, "point"),
              HasSubstr("measured twice"));
}

TEST(MeasurementErrors, WrongColumnCountNotANumberNaNDuplicate) {
  ProjectFiles files;
  files["meas.csv"] += "c.jpg,P1,1\n";
  ExpectInputError(files, "meas.csv", 4, "row");
  ProjectFiles files2;
  files2["meas.csv"].replace(files2["meas.csv"].find("600.25"), 6, "60O.25");
  ExpectInputError(files2, "meas.csv", 3, "col");
  ProjectFiles files3;
  files3["meas.csv"].replace(files3["meas.csv"].find("0.5\n"), 3, "inf");
  ExpectInputError(files3, "meas.csv", 2, "sigma_px");
  ProjectFiles files4;
  files4["meas.csv"] += "a.jpg,P1,3,4,\n";
  EXPECT_THAT(ExpectInputError(files4, "meas.csv", 4, "point"),
              HasSubstr("measured twice"));
  ProjectFiles files5;
  files5["meas.csv"] += "c.jpg,P1,1000,4,\n";  // col beyond W - 0.5
  ExpectInputError(files5, "meas.csv", 4, "col");
}

// ---- gcp_list.txt through the project ----

TEST(LoadProject, GcpList) {
  ProjectFiles files;
  std::string& yaml = files["project.yaml"];
  yaml.replace(yaml.find("ground_points: gcp.csv\n"),
               std::string("ground_points: gcp.csv\n").size(),
               "");
  yaml.replace(yaml.find("image_measurements: meas.csv\n"),
               std::string("image_measurements: meas.csv\n").size(),
               "gcp_list: gcp_list.txt\n");
  // Geographic header: lon, lat, h; named and unnamed points.
  files["gcp_list.txt"] =
      "WGS84\n"
      "9.001 48.002 300.5 100 50 a.jpg G1\n"
      "9.001 48.002 300.5 600.25 399.5 b.jpg G1\n"
      "9.003 48.004 310 10 20 c.jpg\n";
  testing::TempDir dir;
  const Project project = LoadProject(files.Write(dir));
  ASSERT_EQ(project.ground_points.size(), 2u);
  EXPECT_EQ(project.ground_points[0].name, "G1");
  EXPECT_EQ(project.ground_points[1].name, "gcp2");
  ASSERT_EQ(project.measurements.size(), 3u);
  EXPECT_EQ(project.measurements[1].point_id, 1u);
  EXPECT_EQ(project.measurements[1].image_id, 2u);
  EXPECT_NEAR(project.measurements[0].xy_mm.x(), -3.995, 1e-12);
  EXPECT_NEAR(project.measurements[0].xy_mm.y(), 3.495, 1e-12);
  const GeographicLib::LocalCartesian local(48.0, 9.0, 0.0);
  double ex = 0, ey = 0, ez = 0;
  local.Forward(48.002, 9.001, 300.5, ex, ey, ez);
  const Eigen::Vector3d enu(ex, ey, ez);
  EXPECT_LT((project.ground_points[0].position_in_mapping - enu).norm(), 1e-6);
  // In the project CRS (UTM 32N).
  double e = 0, n = 0;
  int zone;
  bool north;
  GeographicLib::UTMUPS::Forward(48.002, 9.001, zone, north, e, n, 32);
  EXPECT_NEAR(project.ground_points[0].position_in_crs.x(), e, 1e-6);
  EXPECT_NEAR(project.ground_points[0].position_in_crs.y(), n, 1e-6);
}

TEST(GcpListErrors, UnknownImageAndCrs) {
  ProjectFiles files;
  std::string& yaml = files["project.yaml"];
  yaml.replace(yaml.find("ground_points: gcp.csv\n"),
               std::string("ground_points: gcp.csv\n").size(),
               "");
  yaml.replace(yaml.find("image_measurements: meas.csv\n"),
               std::string("image_measurements: meas.csv\n").size(),
               "gcp_list: gcp_list.txt\n");
  files["gcp_list.txt"] =
      "EPSG:32632\n500200 5316100 300 100 50 a.jpg G1\n"
      "500200 5316100 300 100 50 x.jpg G1\n";
  EXPECT_THAT(ExpectInputError(files, "gcp_list.txt", 3, "image"),
              HasSubstr("unknown image 'x.jpg'"));
  files["gcp_list.txt"] = "EPSG:99999\n500200 5316100 300 100 50 a.jpg G1\n";
  EXPECT_THAT(ExpectInputError(files, "gcp_list.txt", 1, "crs"),
              HasSubstr("unknown CRS"));
  files["gcp_list.txt"] =
      "EPSG:32632\n500200 5316100 300 100 50 a.jpg G1\n"
      "500201 5316100 300 100 50 b.jpg G1\n";
  ExpectInputError(files, "gcp_list.txt", 3, "geo_x");
  files["gcp_list.txt"] = "EPSG:32632\n500200 5316100 nan 100 50 a.jpg G1\n";
  ExpectInputError(files, "gcp_list.txt", 2, "geo_z");
  files["gcp_list.txt"] =
      "EPSG:32632\n500200 5316100 300 100 50 a.jpg G1\n"
      "500200 5316100 300 100 50 a.jpg G1\n";
  EXPECT_THAT(ExpectInputError(files, "gcp_list.txt", 3, "image"),
              HasSubstr("measured twice"));
}

// ---- Calibration file named by the project ----

TEST(LoadProjectErrors, CalibrationFileErrors) {
  ProjectFiles files;
  files["project.yaml"] += "calibration: cal.yaml\n";
  files["cal.yaml"] = "angle_unit: deg\nboresight_rpy: [0, 0]\n";
  ExpectInputError(files, "cal.yaml", 2, "boresight_rpy");
  files["cal.yaml"] = "angle_unit: deg\ninterior:\n  - camera: 5\n";
  ExpectInputError(files, "cal.yaml", 3, "interior[0].camera");
  files["cal.yaml"] = "boresight: [0, 0, 0]\n";
  ExpectInputError(files, "cal.yaml", 1, "boresight");
}

TEST(LoadProjectErrors, MissingFiles) {
  ProjectFiles files;
  files.Erase("gcp.csv");
  EXPECT_THAT(ExpectInputError(files, "project.yaml", 5, "ground_points"),
              HasSubstr("no such file"));
  testing::TempDir dir;
  EXPECT_THROW(LoadProject(dir / "none.yaml"), InputError);
}

}  // namespace
}  // namespace aat

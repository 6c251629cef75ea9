// SPDX-License-Identifier: BSD-3-Clause
// `aat georef` on a hand-made 2 x 3 image project (issue 2, Must show): the
// orientation table reproduces omega, phi, kappa and X0 computed by hand.
//
// Hand derivation (DESIGN.md section 2, local CRS so R_n^m is the fixed
// NED -> ENU swap A = [0 1 0; 1 0 0; 0 0 -1], and R_c^b0 = A as well):
//   R_c^m = A R_b^n A, and A Rx(r) A = Ry(r), A Ry(p) A = Rx(p),
//   A Rz(y) A = Rz(-y). So a pure roll r gives phi = r, a pure pitch p gives
//   omega = p, a pure yaw y gives kappa = -y.
// Lever arm in the body frame (1, 0, -1.5) m (antenna 1 m forward, 1.5 m up)
// is d_c = A^T (1, 0, -1.5) = (0, 1, 1.5) in the camera frame, and
//   X0 = X_GNSS - R_c^m d_c
// with R_c^m d_c = (0, 1, 1.5) level; Ry(r) d_c = (1.5 sin r, 1, 1.5 cos r);
// Rx(p) d_c = (0, cos p - 1.5 sin p, sin p + 1.5 cos p);
// Rz(-y) d_c = (sin y, cos y, 1.5).
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace aat {
namespace {

constexpr double kGon = 3.14159265358979323846 / 200.0;

struct Expected {
  double x, y, z, omega_gon, phi_gon, kappa_gon;
};

std::map<std::string, std::map<std::string, std::string>> ReadCsvByImage(
    const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
  }
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string field; std::getline(hs, field, ',');)
    header.push_back(field);
  std::map<std::string, std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    size_t i = 0;
    for (std::string field; std::getline(ls, field, ',') && i < header.size();
         ++i) {
      row[header[i]] = field;
    }
    rows[row["image"]] = row;
  }
  return rows;
}

TEST(GeorefHandmade, Nominal) {
  testing::TempDir dir;
  testing::WriteTextFile(dir / "project.yaml", R"(crs: local
angle_unit: gon
gnss_imu: gnss_imu.csv
cameras:
  - id: 1
    name: hand-made
    camera_constant_mm: 100.5
    pixel_pitch_mm: 0.004
    image_size_px: [11608, 8708]
lever_arm:
  offset_m: [1.0, 0.0, -1.5]
  frame: body
)");
  testing::WriteTextFile(dir / "gnss_imu.csv",
                         "image,time,X,Y,Z,roll,pitch,yaw,strip\n"
                         "s1_1.tif,0,500,1000,1200,0,0,0,1\n"
                         "s1_2.tif,10,500,1600,1200,2,0,0,1\n"
                         "s1_3.tif,20,500,2200,1200,0,-1.5,0,1\n"
                         "s2_1.tif,100,1100,2200,1200,0,0,199,2\n"
                         "s2_2.tif,110,1100,1600,1200,0,0,100,2\n"
                         "s2_3.tif,120,1100,1000,1200,0,0,-30,2\n");
  const double r = 2 * kGon, p = -1.5 * kGon;
  const double y1 = 199 * kGon, y2 = 100 * kGon, y3 = -30 * kGon;
  const std::map<std::string, Expected> expected = {
      {"s1_1.tif", {500, 1000 - 1, 1200 - 1.5, 0, 0, 0}},
      {"s1_2.tif",
       {500 - 1.5 * std::sin(r), 1600 - 1, 1200 - 1.5 * std::cos(r), 0, 2, 0}},
      {"s1_3.tif",
       {500,
        2200 - (std::cos(p) - 1.5 * std::sin(p)),
        1200 - (std::sin(p) + 1.5 * std::cos(p)),
        -1.5,
        0,
        0}},
      {"s2_1.tif",
       {1100 - std::sin(y1), 2200 - std::cos(y1), 1200 - 1.5, 0, 0, -199}},
      {"s2_2.tif",
       {1100 - std::sin(y2), 1600 - std::cos(y2), 1200 - 1.5, 0, 0, -100}},
      {"s2_3.tif",
       {1100 - std::sin(y3), 1000 - std::cos(y3), 1200 - 1.5, 0, 0, 30}},
  };

  std::string output;
  const std::string out_dir = dir / "out";
  ASSERT_EQ(
      testing::RunCommand(testing::AatExecutable() + " georef " +
                              (dir / "project.yaml") + " --out " + out_dir,
                          &output),
      0)
      << output;
  const auto rows = ReadCsvByImage(out_dir + "/orientation.csv");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& [name, e] : expected) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(rows.count(name));
    const auto& row = rows.at(name);
    // Local CRS: input-CRS and mapping-frame columns coincide.
    for (const char* suffix : {"", "_m"}) {
      EXPECT_NEAR(std::stod(row.at(std::string("X0") + suffix)), e.x, 1e-9);
      EXPECT_NEAR(std::stod(row.at(std::string("Y0") + suffix)), e.y, 1e-9);
      EXPECT_NEAR(std::stod(row.at(std::string("Z0") + suffix)), e.z, 1e-9);
    }
    EXPECT_NEAR(std::stod(row.at("omega")), e.omega_gon, 1e-9);
    EXPECT_NEAR(std::stod(row.at("phi")), e.phi_gon, 1e-9);
    EXPECT_NEAR(std::stod(row.at("kappa")), e.kappa_gon, 1e-9);
  }
}

}  // namespace
}  // namespace aat

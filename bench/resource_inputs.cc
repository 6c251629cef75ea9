// SPDX-License-Identifier: BSD-3-Clause
// Inputs of the resource benchmark (scripts/resource_bench.sh, issue 14):
// projects at the sizes a survey office may feed aat, with exact GNSS/IMU
// (views of the textured plane of matching/synthetic_views.h).
//
//   aat_resource_inputs big-images DIR [MEGAPIXELS]   two nadir views of
//       MEGAPIXELS (default 100) each, 60 % overlap
//   aat_resource_inputs tiny-images DIR [COUNT]       COUNT (default 10000)
//       nadir views of 64 x 48 px on a square grid, 60 % overlap both ways
//   aat_resource_inputs gnss-rows DIR [ROWS]          a project without
//       images whose GNSS/IMU file has ROWS (default 1000000) exposures
//
// Each writes DIR/project.yaml (crs local) and DIR/gnss.csv, the images in
// DIR/images.
#include "core/camera.h"
#include "matching/synthetic_views.h"
#include "tests/test_projects.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace {

namespace fs = std::filesystem;
using aat::testing::SyntheticPlaneScene;

void WriteProject(const std::string& dir,
                  const aat::Camera& camera,
                  bool with_images) {
  std::ofstream(dir + "/project.yaml") << aat::testing::OneCameraProjectYaml(
      camera, with_images ? "images" : "");
}

aat::Camera NadirCamera(int width_px, int height_px, double focal_px) {
  aat::Camera camera;
  camera.camera_id = 1;
  camera.width_px = width_px;
  camera.height_px = height_px;
  camera.pixel_pitch_mm = 0.004;
  camera.camera_constant_mm = focal_px * camera.pixel_pitch_mm;
  camera.principal_point_mm = Eigen::Vector2d::Zero();
  return camera;
}

// `count` views on a square grid (60 % overlap), images `width` x `height`;
// `big` views get their own noise seed per image.
void WriteViews(const std::string& dir,
                int columns,
                int rows,
                const aat::Camera& camera,
                double height_m) {
  fs::create_directories(dir + "/images");
  const double gsd_m =
      height_m / (camera.camera_constant_mm / camera.pixel_pitch_mm);
  const double step_x = 0.4 * camera.width_px * gsd_m;
  const double step_y = 0.4 * camera.height_px * gsd_m;
  const double extent_x = step_x * (columns - 1) + camera.width_px * gsd_m;
  const double extent_y = step_y * (rows - 1) + camera.height_px * gsd_m;
  const double texel_m = std::max(gsd_m, 0.3);
  const int texels =
      static_cast<int>(std::ceil(std::max(extent_x, extent_y) / texel_m)) + 64;
  const SyntheticPlaneScene scene(
      7, texels, texel_m, -camera.width_px * gsd_m, extent_y);
  std::ofstream gnss(dir + "/gnss.csv");
  gnss << aat::testing::GnssImuHeader(true);
  int n = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c, ++n) {
      const aat::ExteriorOrientation eo = SyntheticPlaneScene::MakeEo(
          {step_x * c, step_y * r, height_m}, 0.0, 0.0, 0.0);
      const std::string name = "img" + std::to_string(n + 1) + ".png";
      cv::imwrite(dir + "/images/" + name,
                  scene.Render(camera, eo, 1.0, n + 1).image);
      gnss << aat::testing::GnssImuRow(name, n, eo, 0.0, r + 1);
    }
  }
  WriteProject(dir, camera, true);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: " << argv[0]
              << " big-images|tiny-images|gnss-rows DIR [SIZE]\n";
    return 2;
  }
  const std::string mode = argv[1];
  const std::string dir = argv[2];
  fs::create_directories(dir);
  if (mode == "big-images") {
    const double megapixels = argc > 3 ? std::atof(argv[3]) : 100.0;
    const int width = static_cast<int>(std::sqrt(megapixels * 1e6 * 4 / 3));
    const int height = width * 3 / 4;
    WriteViews(dir, 2, 1, NadirCamera(width, height, 0.8 * width), 500.0);
  } else if (mode == "tiny-images") {
    const int count = argc > 3 ? std::atoi(argv[3]) : 10000;
    const int side = static_cast<int>(std::ceil(std::sqrt(count)));
    WriteViews(
        dir, side, (count + side - 1) / side, NadirCamera(64, 48, 60.0), 60.0);
  } else if (mode == "gnss-rows") {
    const long rows = argc > 3 ? std::atol(argv[3]) : 1000000;
    const aat::Camera camera = NadirCamera(6000, 4000, 5000.0);
    std::ofstream gnss(dir + "/gnss.csv");
    gnss << aat::testing::GnssImuHeader(true);
    const long per_strip = 1000;
    for (long i = 0; i < rows; ++i) {
      const aat::ExteriorOrientation eo = SyntheticPlaneScene::MakeEo(
          {20.0 * (i % per_strip), 60.0 * (i / per_strip), 1000.0},
          0.0,
          0.0,
          0.0);
      gnss << aat::testing::GnssImuRow("img" + std::to_string(i + 1) + ".jpg",
                                       static_cast<double>(i),
                                       eo,
                                       0.0,
                                       static_cast<int>(i / per_strip) + 1);
    }
    WriteProject(dir, camera, false);
  } else {
    std::cerr << "unknown input " << mode << "\n";
    return 2;
  }
  std::cout << "wrote " << dir << "/project.yaml\n";
  return 0;
}

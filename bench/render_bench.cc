// SPDX-License-Identifier: BSD-3-Clause
// Rendering speed of simulation/renderer.h: renders a 4000 x 3000 and a
// 1600 x 1200 image of the default texture over generated relief (3 % of
// the flying height) and prints megapixels per second and the core count.
//
//   aat_render_bench [--gsd M] [--sizes WxH,WxH] [--threads N]
//                    [--supersampling S] [--grayscale] [--sift] [--out DIR]
// --gsd: ground sampling distance at the nadir, m (default 0.15).
// --sift: also count OpenCV SIFT keypoints per megapixel of each render.
// --out: write the renders as PNG into DIR.
#include "core/rotation.h"
#include "simulation/renderer.h"
#include "simulation/terrain.h"
#include "simulation/texture.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Size {
  int width, height;
};

std::vector<Size> ParseSizes(const std::string& text) {
  std::vector<Size> sizes;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    Size size{0, 0};
    if (std::sscanf(item.c_str(), "%dx%d", &size.width, &size.height) == 2) {
      sizes.push_back(size);
    }
  }
  return sizes;
}

}  // namespace

int main(int argc, char** argv) {
  double gsd_m = 0.15;
  std::string sizes_text = "4000x3000,1600x1200";
  std::string out_dir;
  bool sift = false;
  aat::RenderOptions options;
  aat::DefaultTextureOptions texture_options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : ""; };
    if (arg == "--gsd") {
      gsd_m = std::atof(next().c_str());
    } else if (arg == "--sizes") {
      sizes_text = next();
    } else if (arg == "--threads") {
      options.num_threads = std::atoi(next().c_str());
    } else if (arg == "--supersampling") {
      options.supersampling = std::atoi(next().c_str());
    } else if (arg == "--grayscale") {
      texture_options.grayscale = true;
    } else if (arg == "--sift") {
      sift = true;
    } else if (arg == "--out") {
      out_dir = next();
    } else if (arg == "--detail") {
      texture_options.detail.amplitude = std::atof(next().c_str());
    } else {
      std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  try {
    const double flying_height_m = 500.0;
    aat::TerrainOptions terrain_options;
    terrain_options.min_corner_in_mapping = Eigen::Vector2d(-600.0, -500.0);
    terrain_options.size_m = Eigen::Vector2d(1200.0, 1000.0);
    terrain_options.relief_m = 0.03 * flying_height_m;
    const aat::Terrain terrain = aat::MakeTerrain(terrain_options);
    const aat::Texture texture = aat::MakeDefaultTexture(texture_options);
    std::printf("cores: %u (std::thread::hardware_concurrency), threads: %d\n",
                std::thread::hardware_concurrency(),
                options.num_threads);
    std::printf(
        "texture: %d x %d texels of %.4f m, %d channel(s); GSD %.3f m\n",
        texture.width(),
        texture.height(),
        texture.texel_size_m(),
        texture.channels(),
        gsd_m);
    for (const Size& size : ParseSizes(sizes_text)) {
      aat::Camera camera;
      camera.pixel_pitch_mm = 0.006;
      camera.camera_constant_mm =
          flying_height_m / gsd_m * camera.pixel_pitch_mm;
      camera.width_px = size.width;
      camera.height_px = size.height;
      camera.k1 = -0.02;
      camera.p1 = 2e-5;
      aat::ExteriorOrientation eo;
      eo.center_in_mapping = Eigen::Vector3d(10.0, -20.0, flying_height_m);
      eo.mapping_from_camera = aat::RotationFromOpk(0.01, -0.015, 0.3);
      aat::RenderSummary summary;
      const std::clock_t cpu_start = std::clock();
      const cv::Mat image =
          aat::RenderImage(camera, eo, terrain, texture, options, &summary);
      const double cpu_s =
          static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
      std::printf(
          "%d x %d: %.2f s, %.2f MP/s on %d threads (%lld of %lld rays "
          "needed the full march)\n",
          size.width,
          size.height,
          summary.seconds,
          summary.MegapixelsPerSecond(),
          summary.num_threads,
          static_cast<long long>(summary.num_fallback_samples),
          static_cast<long long>(summary.num_samples));
      // On a shared machine the wall clock understates the speed; the
      // process CPU time tells what the cores would do when idle.
      std::printf(
          "  CPU time %.2f s: %.2f MP per CPU-second (x%u cores = "
          "%.1f MP/s on an idle machine)\n",
          cpu_s,
          1e-6 * size.width * size.height / cpu_s,
          std::thread::hardware_concurrency(),
          1e-6 * size.width * size.height / cpu_s *
              std::thread::hardware_concurrency());
      if (sift) {
        cv::Mat gray;
        if (image.channels() == 3) {
          cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
        } else {
          gray = image;
        }
        std::vector<cv::KeyPoint> keypoints;
        cv::SIFT::create()->detect(gray, keypoints);
        std::printf("  SIFT: %zu keypoints, %.0f per MP\n",
                    keypoints.size(),
                    keypoints.size() / (1e-6 * gray.total()));
      }
      if (!out_dir.empty()) {
        const std::string path = out_dir + "/render_" +
                                 std::to_string(size.width) + "x" +
                                 std::to_string(size.height) + ".png";
        cv::imwrite(path, image);
        std::printf("  wrote %s\n", path.c_str());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

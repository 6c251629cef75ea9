// SPDX-License-Identifier: BSD-3-Clause
// The rendered preset `rendered-small` (issue 3 item 2): `aat simulate`
// writes the images (count, size, names of gnss_imu.csv) and a project that
// LoadProject reads; the DEM of truth/ is the one the block was simulated
// on; and every GCP appears in the rendered images where its analytic
// measurement says: the image patch around the true pixel matches the
// texture the truth predicts there (ground point of each patch pixel on the
// true terrain, texture sampled), best at zero shift.
#include "io/project_io.h"
#include "simulation/presets.h"
#include "simulation/renderer.h"
#include "simulation/terrain.h"
#include "simulation/texture.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace aat {
namespace {

using testing::AatExecutable;
using testing::RunCommand;
using testing::TempDir;

// Rows of a CSV file without '#' comments and header, split at commas.
std::vector<std::vector<std::string>> ReadCsvRows(const std::string& path) {
  std::ifstream stream(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool header = true;
  while (std::getline(stream, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream fields_stream(line);
    std::string field;
    while (std::getline(fields_stream, field, ',')) fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

double Ncc(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0.0, mb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= a.size();
  mb /= b.size();
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb + 1e-12);
}

TEST(RenderedSmallPreset, WritesImagesAProjectAndGcpsWhereTheTruthSays) {
  TempDir dir;
  std::string output;
  ASSERT_EQ(
      RunCommand(AatExecutable() + " simulate --preset rendered-small --out " +
                     dir.path() + "/sim",
                 &output),
      0)
      << output;
  EXPECT_NE(output.find("rendered-small: 18 images"), std::string::npos)
      << output;
  const std::string base = dir / "sim/rendered-small";

  // The project: images named as in gnss_imu.csv, no simulated tie points.
  const Project project = LoadProject(base + "/project.yaml");
  ASSERT_FALSE(project.images_dir.empty());
  EXPECT_TRUE(project.tie_measurements.empty());
  EXPECT_FALSE(std::filesystem::exists(base + "/tie_measurements.csv"));
  ASSERT_EQ(project.images.size(), 18u);
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(project.images_dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 18);
  const Camera& camera = project.cameras.begin()->second;
  EXPECT_EQ(camera.width_px, 1600);
  EXPECT_EQ(camera.height_px, 1200);
  std::set<int> strips;
  for (const Image& image : project.images) {
    const cv::Mat pixels =
        cv::imread(project.images_dir + "/" + image.name, cv::IMREAD_COLOR);
    ASSERT_FALSE(pixels.empty()) << image.name;
    EXPECT_EQ(pixels.cols, 1600) << image.name;
    EXPECT_EQ(pixels.rows, 1200) << image.name;
    strips.insert(image.strip_id);
  }
  EXPECT_EQ(strips.size(), 3u);
  EXPECT_GT(project.measurements.size(), 20u);

  // The DEM of truth/ is the preset's terrain, and the GCPs lie on it.
  const SimulationPreset preset = RenderedSmallPreset();
  const Terrain& terrain = *preset.options.terrain;
  const Eigen::Vector2d top_left =
      terrain.origin_in_mapping() +
      Eigen::Vector2d(0.0, (terrain.rows() - 1) * terrain.spacing_m());
  const Terrain written =
      LoadTerrain(base + "/truth/terrain.tif", top_left, terrain.spacing_m());
  std::map<std::string, Eigen::Vector3d> gcp_in_mapping;
  for (const auto& row : ReadCsvRows(base + "/truth/points.csv")) {
    const Eigen::Vector3d x(
        std::stod(row[5]), std::stod(row[6]), std::stod(row[7]));
    gcp_in_mapping[row[0]] = x;
    EXPECT_NEAR(written.HeightAt(x.x(), x.y()), x.z(), 2e-4) << row[0];
    EXPECT_NEAR(terrain.HeightAt(x.x(), x.y()), x.z(), 2e-4) << row[0];
  }
  ASSERT_EQ(gcp_in_mapping.size(), 12u);

  // True EO and camera of the truth.
  std::map<std::string, ExteriorOrientation> true_eo;
  for (const OrientationRow& row :
       ReadOrientationTable(base + "/truth/orientation.csv", project)) {
    true_eo[project.images.at(row.image_id - 1).name] = row.eo;
  }
  const SimulatedBlock block = SimulateBlock(preset.options);
  const Camera& true_camera = block.true_camera;

  // Each GCP measurement: predicted grey patch (texture at the ground point
  // of each pixel) against the rendered JPEG around the true pixel.
  DefaultTextureOptions texture_options = preset.images.texture;
  texture_options.grayscale = true;
  const Texture texture = MakeDefaultTexture(texture_options);
  constexpr int kHalf = 12;   // patch of 25 x 25 px
  constexpr int kSearch = 3;  // shifts of up to +-3 px
  std::map<std::string, cv::Mat> grey_images;
  int checked = 0;
  double sum_ncc = 0.0;
  for (const auto& row : ReadCsvRows(base + "/truth/image_points.csv")) {
    const std::string& name = row[0];
    const Eigen::Vector2d pixel(std::stod(row[4]), std::stod(row[5]));
    if (pixel.x() < kHalf + kSearch + 1 || pixel.y() < kHalf + kSearch + 1 ||
        pixel.x() > 1600 - kHalf - kSearch - 2 ||
        pixel.y() > 1200 - kHalf - kSearch - 2) {
      continue;
    }
    // The analytic projection of the true GCP is this pixel.
    Eigen::Vector2d xy;
    ASSERT_TRUE(true_camera.Project(
        true_eo.at(name).CameraFromMapping(gcp_in_mapping.at(row[1])), &xy));
    EXPECT_LT((true_camera.PixelFromImage(xy) - pixel).norm(), 1e-3);
    if (grey_images.count(name) == 0) {
      grey_images[name] =
          cv::imread(project.images_dir + "/" + name, cv::IMREAD_GRAYSCALE);
    }
    const cv::Mat& grey = grey_images.at(name);
    const int c0 = static_cast<int>(std::lround(pixel.x()));
    const int r0 = static_cast<int>(std::lround(pixel.y()));
    std::vector<double> predicted;
    for (int dr = -kHalf; dr <= kHalf; ++dr) {
      for (int dc = -kHalf; dc <= kHalf; ++dc) {
        const auto ground =
            GroundPointOfPixel(true_camera,
                               true_eo.at(name),
                               terrain,
                               Eigen::Vector2d(c0 + dc, r0 + dr));
        ASSERT_TRUE(ground.has_value());
        float value = 0.0f;
        texture.Sample(ground->x(), ground->y(), 0.12, &value);
        predicted.push_back(value);
      }
    }
    double best = -2.0;
    Eigen::Vector2i best_shift(99, 99);
    double at_zero = 0.0;
    for (int sr = -kSearch; sr <= kSearch; ++sr) {
      for (int sc = -kSearch; sc <= kSearch; ++sc) {
        std::vector<double> rendered;
        for (int dr = -kHalf; dr <= kHalf; ++dr) {
          for (int dc = -kHalf; dc <= kHalf; ++dc) {
            rendered.push_back(grey.at<uchar>(r0 + sr + dr, c0 + sc + dc));
          }
        }
        const double ncc = Ncc(predicted, rendered);
        if (sr == 0 && sc == 0) at_zero = ncc;
        if (ncc > best) {
          best = ncc;
          best_shift = Eigen::Vector2i(sc, sr);
        }
      }
    }
    EXPECT_EQ(best_shift, Eigen::Vector2i(0, 0)) << name << " " << row[1];
    EXPECT_GT(at_zero, 0.9) << name << " " << row[1];
    sum_ncc += at_zero;
    ++checked;
  }
  EXPECT_GT(checked, 15);
  std::cout << "GCP patches checked: " << checked
            << ", mean NCC at the analytic pixel " << sum_ncc / checked
            << std::endl;
}

// A resized rendered block (the scaling benchmark's): strips x images as
// asked, the format at the preset's pixel pitch, so the ground sampling
// (0.12 m) and the flying height stay and the base and strip spacing follow
// the footprint (70 % forward, 40 % side overlap: base 0.3 x 480 px x
// 0.12 m = 17.28 m, spacing 0.6 x 640 px x 0.12 m = 46.08 m); ground points
// ceil(strips / 4) x ceil(images / 4), at least the preset's 3 x 3. A shape
// on a preset that is not rendered, or below the minimum, is refused.
TEST(RenderedLargePreset, ShapeAsAskedAndOverlapFromTheFootprint) {
  RenderedBlockShape shape;
  shape.num_strips = 4;
  shape.images_per_strip = 14;
  shape.width_px = 640;
  shape.height_px = 480;
  const std::optional<SimulationPreset> preset =
      MakeSimulationPreset("rendered-large", shape);
  ASSERT_TRUE(preset.has_value());
  const Camera& camera = preset->options.camera;
  EXPECT_EQ(camera.width_px, 640);
  EXPECT_EQ(camera.height_px, 480);
  EXPECT_DOUBLE_EQ(camera.pixel_pitch_mm, 0.0115);
  // The nominal lines (the simulated trajectory deviates from them by
  // TrajectoryOptions: 5 m per pass, 1 m per exposure).
  const FlightSpec& flight = preset->options.flights.at(0);
  ASSERT_EQ(flight.strips.size(), 4u);
  for (size_t k = 0; k < flight.strips.size(); ++k) {
    const StripSpec& strip = flight.strips[k];
    EXPECT_EQ(NumExposuresOfStrip(strip, flight, camera), 14);
    EXPECT_NEAR((strip.end_xy_m - strip.start_xy_m).norm() / 13.0, 17.28, 1e-9);
    if (k > 0) {
      EXPECT_NEAR(strip.start_xy_m.y() - flight.strips[k - 1].start_xy_m.y(),
                  46.08,
                  1e-9);
    }
  }
  // Flying height 35 mm x 0.12 m / 11.5 um = 365.2 m above the mean terrain.
  EXPECT_NEAR(flight.scale_number * 35.0e-3, 35.0 * 0.12 / 0.0115, 1e-6);
  SimulationOptions options = preset->options;
  const SimulatedBlock block = SimulateBlock(options);
  EXPECT_EQ(block.exposures.size(), 4u * 14u);
  EXPECT_EQ(block.NumGroundPoints(), 3 * 4);

  // The default rendered-large is 10 x 20 images of 1000 x 750 px.
  const std::optional<SimulationPreset> large =
      MakeSimulationPreset("rendered-large");
  ASSERT_TRUE(large.has_value());
  EXPECT_EQ(large->options.camera.width_px, 1000);
  EXPECT_EQ(large->options.flights[0].strips.size(), 10u);

  RenderedBlockShape bad;
  bad.images_per_strip = 1;
  EXPECT_THROW(MakeSimulationPreset("rendered-large", bad),
               std::invalid_argument);
  bad = RenderedBlockShape();
  bad.num_strips = -3;
  EXPECT_THROW(MakeSimulationPreset("rendered", bad), std::invalid_argument);
  RenderedBlockShape strips_only;
  strips_only.num_strips = 2;
  EXPECT_THROW(MakeSimulationPreset("fredrikstad", strips_only),
               std::invalid_argument);
  EXPECT_FALSE(MakeSimulationPreset("no-such-preset").has_value());
}

}  // namespace
}  // namespace aat

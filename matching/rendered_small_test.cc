// SPDX-License-Identifier: BSD-3-Clause
// Issue 6, Must show, on the rendered preset `rendered-small`: `aat simulate`
// renders the block, `aat extract | pairs | match | tracks` run on it, and
// the results are compared with the truth of the simulation:
//   - accuracy: for each verified match, the first keypoint's ray (true
//     camera with the true distortion, true EO of truth/orientation.csv) is
//     cast onto the true terrain (truth/terrain.tif) and projected into the
//     second image with its true EO; RMS(matched - true) <= 0.2 px over the
//     matches within 2 px, and under 0.5 % of the matches further off;
//   - coverage: every image has tie points (tiepoints_image.csv) in each
//     3 x 3 grid region that truly overlaps another image there, and in at
//     least 8 of 9 regions unless truly fewer overlap;
//   - pairs: every pair whose true footprints overlap by more than the
//     selection threshold is in pairs.txt, and pairs.txt holds no more than
//     twice their number.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "io/project_io.h"
#include "matching/database.h"
#include "matching/pairs.h"
#include "matching/workspace.h"
#include "simulation/presets.h"
#include "simulation/renderer.h"
#include "simulation/terrain.h"
#include "tests/test_utils.h"

namespace aat {
namespace {

using testing::AatExecutable;
using testing::RunCommand;
using testing::TempDir;

// The true DEM as the pair selection's terrain.
class TrueTerrainHeight : public TerrainHeight {
public:
  explicit TrueTerrainHeight(const Terrain &terrain) : terrain_(terrain) {}
  double HeightAt(double x_m, double y_m) const override {
    return terrain_.HeightAt(x_m, y_m);
  }
  double MeanHeight() const override { return terrain_.MeanHeight(); }

private:
  const Terrain &terrain_;
};

std::vector<std::vector<std::string>> ReadCsvRows(const std::string &path) {
  std::ifstream stream(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool header = true;
  while (std::getline(stream, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream fields_stream(line);
    std::string field;
    while (std::getline(fields_stream, field, ','))
      fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

// True pixel in image 2 of pixel `col_row` of image 1; false when the ray
// misses the terrain or the point falls outside image 2.
bool TruePixelInSecond(const Camera &camera, const ExteriorOrientation &eo1,
                       const ExteriorOrientation &eo2, const Terrain &terrain,
                       const Eigen::Vector2d &col_row,
                       Eigen::Vector2d *pixel2) {
  const std::optional<Eigen::Vector3d> ground =
      GroundPointOfPixel(camera, eo1, terrain, col_row);
  if (!ground)
    return false;
  Eigen::Vector2d xy;
  if (!camera.Project(eo2.CameraFromMapping(*ground), &xy))
    return false;
  *pixel2 = camera.PixelFromImage(xy);
  return pixel2->x() >= -0.5 && pixel2->y() >= -0.5 &&
         pixel2->x() <= camera.width_px - 0.5 &&
         pixel2->y() <= camera.height_px - 0.5;
}

TEST(RenderedSmallMatching, AccurateCompleteAndPairsAsTheTruth) {
  TempDir dir;
  const std::string aat = AatExecutable();
  const std::string sim = dir / "sim";
  const std::string project_path = sim + "/rendered-small/project.yaml";
  const std::string ws = dir / "ws";
  std::string output;
  ASSERT_EQ(RunCommand(aat + " simulate --preset rendered-small --out " + sim,
                       &output),
            0)
      << output;
  // Terrain height of the rendered presets' DEM (115 m mean, relief 11 m);
  // the boresight misalignment (0.1 gon) widens the prior band. 4000
  // features per image (default 8000) keep the test near 2 minutes.
  const std::string common = project_path + " --workspace " + ws;
  for (const std::string &stage :
       {std::string("extract ") + common + " --max-features 4000",
        std::string("pairs ") + common + " --terrain-height 115",
        std::string("match ") + common +
            " --terrain-height 115 --terrain-range 30 --boresight-sigma 0.15",
        std::string("tracks ") + common}) {
    ASSERT_EQ(RunCommand(aat + " " + stage, &output), 0) << stage << output;
    std::cout << "aat " << stage.substr(0, stage.find(' ')) << ": "
              << output.substr(output.size() > 600 ? output.size() - 600 : 0)
              << std::endl;
  }

  const Project project = LoadProject(project_path);
  const SimulationPreset preset = RenderedSmallPreset();
  const Terrain &preset_terrain = *preset.options.terrain;
  const Terrain terrain =
      LoadTerrain(sim + "/rendered-small/truth/terrain.tif",
                  preset_terrain.origin_in_mapping() +
                      Eigen::Vector2d(0.0, (preset_terrain.rows() - 1) *
                                               preset_terrain.spacing_m()),
                  preset_terrain.spacing_m());
  const Camera camera = SimulateBlock(preset.options).true_camera;
  std::map<std::string, ExteriorOrientation> true_eo;
  for (const OrientationRow &row : ReadOrientationTable(
           sim + "/rendered-small/truth/orientation.csv", project)) {
    true_eo[project.images.at(row.image_id - 1).name] = row.eo;
  }
  ASSERT_EQ(true_eo.size(), 18u);

  // Accuracy of the verified matches.
  const WorkspacePaths paths(ws);
  const Database database(paths.database);
  std::map<ImageId, std::string> names;
  for (const auto &[id, name] : database.ReadImages())
    names[id] = name;
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  for (const auto &[id, name] : names) {
    keypoints[id] = database.ReadKeypoints(id);
  }
  int64_t num_matches = 0, num_outliers = 0, num_unknown = 0;
  double sum_sq = 0.0;
  int64_t num_inliers = 0;
  const auto verified_pairs = database.ReadTwoViewGeometryPairs();
  for (const auto &[id1, id2] : verified_pairs) {
    const std::optional<TwoViewGeometry> geometry =
        database.ReadTwoViewGeometry(id1, id2);
    ASSERT_TRUE(geometry.has_value());
    const ExteriorOrientation &eo1 = true_eo.at(names.at(id1));
    const ExteriorOrientation &eo2 = true_eo.at(names.at(id2));
    for (const FeatureMatch &m : geometry->inlier_matches) {
      const Eigen::Vector2d p1 = keypoints.at(id1).at(m.index1).Pixel();
      const Eigen::Vector2d p2 = keypoints.at(id2).at(m.index2).Pixel();
      Eigen::Vector2d truth;
      ++num_matches;
      if (!TruePixelInSecond(camera, eo1, eo2, terrain, p1, &truth)) {
        // The true point lies outside the second image: a wrong match.
        ++num_unknown;
        ++num_outliers;
        continue;
      }
      const double error = (p2 - truth).norm();
      if (error > 2.0) {
        ++num_outliers;
      } else {
        sum_sq += error * error;
        ++num_inliers;
      }
    }
  }
  ASSERT_GT(num_inliers, 1000);
  const double rms_px = std::sqrt(sum_sq / num_inliers);
  const double outlier_share =
      static_cast<double>(num_outliers) / static_cast<double>(num_matches);
  std::cout << "verified pairs " << verified_pairs.size() << ", verified "
            << "matches " << num_matches << ", RMS against truth " << rms_px
            << " px (within 2 px), outliers (> 2 px) " << num_outliers << " = "
            << 100.0 * outlier_share << " % (" << num_unknown
            << " outside the second image)" << std::endl;
  EXPECT_LE(rms_px, 0.2);
  EXPECT_LT(outlier_share, 0.005);

  // Pairs: every truly overlapping pair is selected, at most twice as many.
  const TrueTerrainHeight true_height(terrain);
  const PairSelectionOptions pair_options;
  std::map<std::string, ImageFootprint> footprints;
  for (const auto &[name, eo] : true_eo) {
    footprints[name] = ComputeFootprint(camera, eo, true_height, 16);
    ASSERT_TRUE(footprints[name].valid) << name;
  }
  std::set<std::pair<std::string, std::string>> selected;
  for (const auto &[a, b] : ReadPairsFile(paths.pairs)) {
    selected.insert(std::minmax(a, b));
  }
  int true_pairs = 0;
  for (auto i = footprints.begin(); i != footprints.end(); ++i) {
    for (auto j = std::next(i); j != footprints.end(); ++j) {
      const double share = ConvexOverlapArea(i->second.polygon_in_mapping,
                                             j->second.polygon_in_mapping) /
                           std::min(i->second.area_m2, j->second.area_m2);
      if (share <= pair_options.min_overlap_share)
        continue;
      ++true_pairs;
      EXPECT_EQ(selected.count(std::minmax(i->first, j->first)), 1u)
          << i->first << " " << j->first << " overlap " << share;
    }
  }
  std::cout << "pairs selected " << selected.size() << ", truly overlapping "
            << true_pairs << " (of " << 18 * 17 / 2 << ")" << std::endl;
  EXPECT_LE(static_cast<int>(selected.size()), 2 * true_pairs);

  // Coverage: tie points per 3 x 3 region against the true overlap.
  std::map<std::string, std::array<int, 9>> ties;
  for (const auto &[name, eo] : true_eo)
    ties[name].fill(0);
  for (const auto &row : ReadCsvRows(paths.tiepoints_image)) {
    const double col = std::stod(row[2]);
    const double r = std::stod(row[3]);
    const int cell =
        std::min(2, static_cast<int>(3.0 * r / camera.height_px)) * 3 +
        std::min(2, static_cast<int>(3.0 * col / camera.width_px));
    ++ties.at(row[0])[cell];
  }
  int images_with_8 = 0;
  std::string summary;
  for (const auto &[name, eo] : true_eo) {
    int covered = 0, overlapped = 0;
    for (int cell = 0; cell < 9; ++cell) {
      // Share of a 6 x 6 sample of the region that another image sees.
      int seen = 0;
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) {
          const Eigen::Vector2d pixel(
              ((cell % 3) + (b + 0.5) / 6.0) * camera.width_px / 3.0,
              ((cell / 3) + (a + 0.5) / 6.0) * camera.height_px / 3.0);
          for (const auto &[other, other_eo] : true_eo) {
            Eigen::Vector2d p2;
            if (other != name &&
                TruePixelInSecond(camera, eo, other_eo, terrain, pixel, &p2)) {
              ++seen;
              break;
            }
          }
        }
      }
      const bool is_overlapped = seen >= 18; // half of the region
      overlapped += is_overlapped;
      covered += ties.at(name)[cell] > 0;
      if (is_overlapped) {
        EXPECT_GT(ties.at(name)[cell], 0) << name << " region " << cell;
      }
    }
    images_with_8 += covered >= 8;
    EXPECT_GE(covered, std::min(8, overlapped)) << name;
    summary += " " + name + ":" + std::to_string(covered) + "/" +
               std::to_string(overlapped);
  }
  std::cout << "regions with tie points / truly overlapped regions:" << summary
            << "; images with >= 8 of 9: " << images_with_8 << " of 18"
            << std::endl;
}

} // namespace
} // namespace aat

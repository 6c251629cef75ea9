// SPDX-License-Identifier: BSD-3-Clause
// Issue 6, Must show, on the rendered preset `rendered-small`: `aat simulate`
// renders the block, `aat extract | pairs | match | tracks` run on it, and
// the results are compared with the truth of the simulation:
//   - accuracy: for each verified match, the first keypoint's ray (true
//     camera with the true distortion, true EO of truth/orientation.csv) is
//     cast onto the true terrain (truth/terrain.tif) and projected into the
//     second image with its true EO (simulation/truth.h, shared with
//     bench/match_accuracy.cc); RMS(matched - true) <= 0.2 px over the
//     matches within 2 px, and under 0.5 % of the matches further off;
//   - coverage: every image has tie points (tiepoints_image.csv) in each
//     3 x 3 grid region that truly overlaps another image there, and in at
//     least 8 of 9 regions unless truly fewer overlap;
//   - pairs: every pair whose true footprints overlap by more than the
//     selection threshold is in pairs.txt, and pairs.txt holds no more than
//     twice their number.
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/pairs.h"
#include "matching/workspace.h"
#include "simulation/terrain.h"
#include "simulation/truth.h"
#include "tests/test_utils.h"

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

namespace aat {
namespace {

using testing::AatExecutable;
using testing::RunCommand;
using testing::TempDir;

// The true DEM as the pair selection's terrain.
class TrueTerrainHeight : public TerrainHeight {
 public:
  explicit TrueTerrainHeight(const Terrain& terrain) : terrain_(terrain) {}
  double HeightAt(double x_m, double y_m) const override {
    return terrain_.HeightAt(x_m, y_m);
  }
  double MeanHeight() const override { return terrain_.MeanHeight(); }

 private:
  const Terrain& terrain_;
};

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
  for (const std::string& stage :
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
  const SimulationTruth truth = LoadSimulationTruth(project);
  ASSERT_EQ(truth.eos.size(), 18u);
  const Camera& camera = truth.cameras.at(1);
  std::map<std::string, ImageId> id_of;
  for (const Image& image : project.images) id_of[image.name] = image.image_id;
  auto name_of = [&](ImageId id) { return project.images.at(id - 1).name; };

  // Accuracy of the verified matches (simulation/truth.h).
  const WorkspacePaths paths(ws);
  const Database database(paths.database);
  const MatchAccuracyReport accuracy =
      EvaluateMatchAccuracy(database, project, truth, MatchAccuracyOptions());
  std::cout << accuracy.BriefReport() << std::endl;
  ASSERT_GT(accuracy.num_inliers, 1000);
  EXPECT_LE(accuracy.rms_px, 0.2);
  EXPECT_LT(accuracy.OutlierShare(), 0.005);

  // Pairs: every truly overlapping pair is selected, at most twice as many.
  // Keyed by name below, as pairs.txt and tiepoints_image.csv are.
  std::map<std::string, ExteriorOrientation> true_eo;
  for (const auto& [id, eo] : truth.eos) true_eo[name_of(id)] = eo;
  const TrueTerrainHeight true_height(truth.terrain);
  const PairSelectionOptions pair_options;
  std::map<std::string, ImageFootprint> footprints;
  for (const auto& [name, eo] : true_eo) {
    footprints[name] = ComputeFootprint(camera, eo, true_height, 16);
    ASSERT_TRUE(footprints[name].valid) << name;
  }
  std::set<std::pair<std::string, std::string>> selected;
  for (const auto& [a, b] : ReadPairsFile(paths.pairs)) {
    selected.insert(std::minmax(a, b));
  }
  int true_pairs = 0;
  for (auto i = footprints.begin(); i != footprints.end(); ++i) {
    for (auto j = std::next(i); j != footprints.end(); ++j) {
      const double share = ConvexOverlapArea(i->second.polygon_in_mapping,
                                             j->second.polygon_in_mapping) /
                           std::min(i->second.area_m2, j->second.area_m2);
      if (share <= pair_options.min_overlap_share) continue;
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
  for (const auto& [name, eo] : true_eo) ties[name].fill(0);
  for (const auto& row : ReadCsvRows(paths.tiepoints_image)) {
    const double col = std::stod(row[2]);
    const double r = std::stod(row[3]);
    const int cell =
        std::min(2, static_cast<int>(3.0 * r / camera.height_px)) * 3 +
        std::min(2, static_cast<int>(3.0 * col / camera.width_px));
    ++ties.at(row[0])[cell];
  }
  int images_with_8 = 0;
  std::string summary;
  for (const auto& [name, eo] : true_eo) {
    int covered = 0, overlapped = 0;
    for (int cell = 0; cell < 9; ++cell) {
      // Share of a 6 x 6 sample of the region that another image sees.
      int seen = 0;
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) {
          const Eigen::Vector2d pixel(
              ((cell % 3) + (b + 0.5) / 6.0) * camera.width_px / 3.0,
              ((cell / 3) + (a + 0.5) / 6.0) * camera.height_px / 3.0);
          for (const auto& [other, other_eo] : true_eo) {
            if (other != name &&
                TruePixelInImage(
                    project, truth, id_of.at(name), id_of.at(other), pixel)) {
              ++seen;
              break;
            }
          }
        }
      }
      const bool is_overlapped = seen >= 18;  // half of the region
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

}  // namespace
}  // namespace aat

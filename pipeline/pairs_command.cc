// SPDX-License-Identifier: BSD-3-Clause
// `aat pairs`: image pairs from the GNSS/IMU footprints on the terrain.
#include "io/project_io.h"
#include "matching/pairs.h"
#include "matching/workspace.h"
#include "pipeline/commands.h"

#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

namespace aat {

void AddPairsCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "pairs",
      "Image pairs whose GNSS/IMU footprints overlap (mean terrain height or "
      "a DEM)");
  auto project_path = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto dem_path = std::make_shared<std::string>();
  auto terrain_height =
      std::make_shared<double>(std::numeric_limits<double>::quiet_NaN());
  auto options = std::make_shared<PairSelectionOptions>();
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--terrain-height",
                  *terrain_height,
                  "Mean terrain height, mapping frame Z (m)");
  cmd->add_option(
      "--dem",
      *dem_path,
      "DEM raster (GeoTIFF) in the project CRS, ellipsoidal heights");
  cmd->add_option(
      "--min-overlap",
      options->min_overlap_share,
      "Minimum footprint overlap share of the smaller image (0, 1]");
  cmd->callback([=]() {
    if (!options->Check()) throw std::runtime_error("invalid pairs options");
    const Project project = LoadProject(*project_path);
    std::unique_ptr<TerrainHeight> terrain;
    if (!dem_path->empty()) {
      terrain = std::make_unique<DemTerrainHeight>(
          *dem_path,
          project.frame && !project.frame->is_local() ? project.frame
                                                      : nullptr);
    } else if (std::isfinite(*terrain_height)) {
      terrain = std::make_unique<ConstantTerrainHeight>(*terrain_height);
    } else {
      throw std::runtime_error("pairs: give --terrain-height or --dem");
    }
    PairSelectionReport report;
    const std::vector<ImagePair> pairs =
        SelectPairsForProject(project, *terrain, *options, &report);
    for (const std::string& w : report.warnings) {
      std::cerr << "pairs: warning: " << w << std::endl;
    }
    std::vector<std::pair<std::string, std::string>> names;
    for (const ImagePair& p : pairs) {
      names.emplace_back(project.images[p.image_id1 - 1].name,
                         project.images[p.image_id2 - 1].name);
    }
    std::filesystem::create_directories(*workspace);
    const WorkspacePaths paths(*workspace);
    WritePairsFile(paths.pairs, names);
    std::cout << "pairs: " << report.BriefReport() << " -> " << paths.pairs
              << std::endl;
  });
}

}  // namespace aat

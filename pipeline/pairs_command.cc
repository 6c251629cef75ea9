// SPDX-License-Identifier: BSD-3-Clause
// `aat pairs`: image pairs from the GNSS/IMU footprints on the terrain.
#include "pipeline/commands.h"
#include "pipeline/stage_commands.h"

#include <iostream>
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
  auto terrain_height = std::make_shared<double>(kNoTerrainHeight);
  auto options = std::make_shared<PairSelectionOptions>();
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--terrain-height",
                  *terrain_height,
                  "Mean terrain height, mapping frame Z (m); default: the "
                  "project's (ground points, take-off height)");
  cmd->add_option(
      "--dem",
      *dem_path,
      "DEM raster (GeoTIFF) in the project CRS, ellipsoidal heights");
  cmd->add_option(
      "--min-overlap",
      options->min_overlap_share,
      "Minimum footprint overlap share of the smaller image (0, 1]");
  cmd->callback([=]() {
    RunPairs({*project_path, *workspace, *dem_path, *terrain_height, *options},
             std::cout,
             std::cerr);
  });
}

}  // namespace aat

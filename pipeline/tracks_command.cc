// SPDX-License-Identifier: BSD-3-Clause
// `aat tracks`: tie-point tracks from the verified matches, triangulated
// from the prior EO, with the tie-point quality (tiepoints.json); the
// matches are the workspace database's or, with --colmap-database, those of
// a COLMAP database (matching/colmap_import.h).
#include "pipeline/commands.h"
#include "pipeline/stage_commands.h"

#include <iostream>
#include <memory>
#include <string>

namespace aat {

void AddTracksCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "tracks",
      "Tie-point tracks (union-find), triangulated from the prior EO, and "
      "their quality");
  auto project_path = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto track_options = std::make_shared<TrackBuildingOptions>();
  auto tri_options = std::make_shared<TriangulationOptions>();
  auto completion = std::make_shared<TrackCompletionOptions>();
  auto drop = std::make_shared<bool>(false);
  auto colmap_database = std::make_shared<std::string>();
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--max-reprojection-error",
                  tri_options->max_reprojection_error_px,
                  "Maximum reprojection error under the prior EO (px)");
  cmd->add_option("--min-angle",
                  tri_options->min_intersection_angle_deg,
                  "Minimum intersection angle of a track (deg)");
  cmd->add_option("--min-track-length",
                  track_options->min_track_length,
                  "Shortest track kept");
  cmd->add_option("--colmap-database",
                  *colmap_database,
                  "Verified matches of this COLMAP database (images by name, "
                  "imported into WORKSPACE/colmap_import.db) instead of "
                  "the workspace's")
      ->check(CLI::ExistingFile);
  cmd->add_flag("!--no-completion",
                completion->enabled,
                "Do not complete the tracks by reprojection "
                "(matching/track_completion.h)");
  cmd->add_flag("!--no-area-matching",
                completion->area.enabled,
                "Do not search the images themselves for the tie points' "
                "missing rays (matching/area_matching.h)");
  cmd->add_flag("--drop-conflicts",
                *drop,
                "Drop tracks that see an image twice (default: split them)");
  cmd->callback([=]() {
    TracksRequest request;
    request.project_path = *project_path;
    request.workspace = *workspace;
    request.tracks = *track_options;
    request.tracks.conflict_policy =
        *drop ? TrackConflictPolicy::DROP : TrackConflictPolicy::SPLIT;
    request.triangulation = *tri_options;
    request.completion = *completion;
    request.colmap_database = *colmap_database;
    RunTracks(request, std::cout, std::cerr);
  });
}

}  // namespace aat

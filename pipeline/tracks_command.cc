// SPDX-License-Identifier: BSD-3-Clause
// `aat tracks`: tie-point tracks from the verified matches, triangulated
// from the prior EO, with the tie-point quality (tiepoints.json).
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "io/project_io.h"
#include "matching/database.h"
#include "matching/pairs.h"
#include "matching/tiepoint_quality.h"
#include "matching/tracks.h"
#include "matching/workspace.h"
#include "pipeline/commands.h"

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
  auto drop = std::make_shared<bool>(false);
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--max-reprojection-error",
                  tri_options->max_reprojection_error_px,
                  "Maximum reprojection error under the prior EO (px)");
  cmd->add_option("--min-angle", tri_options->min_intersection_angle_deg,
                  "Minimum intersection angle of a track (deg)");
  cmd->add_option("--min-track-length", track_options->min_track_length,
                  "Shortest track kept");
  cmd->add_flag("--drop-conflicts", *drop,
                "Drop tracks that see an image twice (default: split them)");
  cmd->callback([=]() {
    track_options->conflict_policy =
        *drop ? TrackConflictPolicy::DROP : TrackConflictPolicy::SPLIT;
    if (!track_options->Check() || !tri_options->Check()) {
      throw std::runtime_error("invalid tracks options");
    }
    const Project project = LoadProject(*project_path);
    const WorkspacePaths paths(*workspace);
    Database db(paths.database);
    FilterFunnel funnel;
    std::vector<PairMatches> pairs;
    for (const auto& [id1, id2] : db.ReadTwoViewGeometryPairs()) {
      const auto stats = db.ReadMatchStats(id1, id2);
      if (stats) funnel.Add(*stats);
      const auto geometry = db.ReadTwoViewGeometry(id1, id2);
      if (!geometry || geometry->inlier_matches.empty()) continue;
      pairs.push_back({id1, id2, geometry->inlier_matches});
    }
    const std::vector<FeatureTrack> tracks =
        BuildTracks(pairs, *track_options, &funnel.tracks);
    const auto eos = PriorExteriorOrientations(project);
    std::map<ImageId, std::vector<Keypoint>> keypoints;
    std::map<ImageId, TriangulationInput> inputs;
    std::map<ImageId, std::string> names;
    for (const Image& image : project.images) {
      names[image.image_id] = image.name;
      const auto eo = eos.find(image.image_id);
      if (eo == eos.end()) continue;
      keypoints[image.image_id] = db.ReadKeypoints(image.image_id);
      inputs[image.image_id] = TriangulationInput{
          &project.CameraOf(image), eo->second, &keypoints[image.image_id]};
    }
    const std::vector<TriangulatedTrack> points =
        TriangulateTracks(tracks, inputs, *tri_options, &funnel.triangulation);
    const TiePointQuality quality =
        ComputeTiePointQuality(points, inputs, names, funnel);
    WriteTextAtomically(paths.tiepoints_image,
                        FormatTiePointImageCsv(points, inputs, names));
    WriteTextAtomically(paths.tiepoints_object,
                        FormatTiePointObjectCsv(points));
    WriteTextAtomically(paths.tiepoints_json, quality.ToJson());
    std::cout << "tracks: " << funnel.tracks.BriefReport() << "\n"
              << "tracks: " << funnel.triangulation.BriefReport() << "\n"
              << "tracks: " << quality.BriefReport() << " -> "
              << paths.tiepoints_json << std::endl;
  });
}

}  // namespace aat

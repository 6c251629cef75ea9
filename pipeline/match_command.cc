// SPDX-License-Identifier: BSD-3-Clause
// `aat match`: guided descriptor matching and geometric verification of the
// pairs of pairs.txt; pairs whose inputs did not change are skipped.
#include "pipeline/commands.h"
#include "pipeline/stage_commands.h"

#include <iostream>
#include <memory>
#include <string>

namespace aat {

void AddMatchCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "match",
      "Match and verify the pairs of pairs.txt (FLANN, ratio test, mutual "
      "check, prior epipolar band, MAGSAC essential matrix)");
  auto project_path = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto options = std::make_shared<MatchingOptions>();
  const MatchRequest defaults;
  auto terrain_height = std::make_shared<double>(defaults.terrain_height_m);
  auto terrain_range = std::make_shared<double>(defaults.terrain_range_m);
  auto boresight_sigma_deg =
      std::make_shared<double>(defaults.boresight_sigma_deg);
  auto unguided = std::make_shared<bool>(false);
  auto force = std::make_shared<bool>(false);
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--terrain-height",
                  *terrain_height,
                  "Mean terrain height, mapping frame Z (m); default: the "
                  "project's (ground points, take-off height)");
  cmd->add_option("--terrain-range",
                  *terrain_range,
                  "Terrain heights within +- this of the mean (m); 0: "
                  "epipolar line only");
  cmd->add_option("--ratio", options->max_ratio, "Lowe ratio");
  cmd->add_option("--min-inliers",
                  options->min_num_inliers,
                  "Minimum verified matches of a pair");
  cmd->add_option("--max-error",
                  options->max_epipolar_error_px,
                  "Maximum Sampson distance of an inlier (px)");
  cmd->add_option(
      "--num-sigmas", options->num_sigmas, "Width of the prior band in sigmas");
  cmd->add_option(
         "--boresight-sigma",
         *boresight_sigma_deg,
         "Extra attitude uncertainty of an uncalibrated boresight (deg)")
      ->capture_default_str();
  cmd->add_option("--threads", options->num_threads, "Pairs in parallel");
  cmd->add_flag("--unguided", *unguided, "Do not use the prior epipolar band");
  cmd->add_flag("--force", *force, "Re-match unchanged pairs too");
  cmd->callback([=]() {
    MatchRequest request;
    request.project_path = *project_path;
    request.workspace = *workspace;
    request.options = *options;
    request.options.use_prior_guidance = !*unguided;
    request.terrain_height_m = *terrain_height;
    request.terrain_range_m = *terrain_range;
    request.boresight_sigma_deg = *boresight_sigma_deg;
    request.force = *force;
    RunMatch(request, std::cout, std::cerr);
  });
}

}  // namespace aat

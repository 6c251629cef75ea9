// SPDX-License-Identifier: BSD-3-Clause
// `aat match`: guided descriptor matching and geometric verification of the
// pairs of pairs.txt; pairs whose inputs did not change are skipped.
#include "core/units.h"
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/matcher.h"
#include "matching/pairs.h"
#include "matching/workspace.h"
#include "pipeline/commands.h"

#include <cmath>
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
  auto terrain_height = std::make_shared<double>(0.0);
  auto terrain_range = std::make_shared<double>(200.0);
  // As `aat run`'s default (pipeline/run_pipeline.h).
  auto boresight_sigma_deg = std::make_shared<double>(0.15);
  auto unguided = std::make_shared<bool>(false);
  auto force = std::make_shared<bool>(false);
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--terrain-height",
                  *terrain_height,
                  "Mean terrain height, mapping frame Z (m)");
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
    const Project project = LoadProject(*project_path);
    // Prior sigmas from the project's stochastic model (the largest
    // component), plus the boresight allowance.
    options->prior_position_sigma_m =
        project.stochastic.gnss_sigma_m.maxCoeff();
    const double sa = project.stochastic.imu_sigma_rad.maxCoeff();
    const double sb = DegToRad(*boresight_sigma_deg);
    options->prior_attitude_sigma_rad = std::sqrt(sa * sa + sb * sb);
    options->use_prior_guidance = !*unguided;
    if (!options->Check()) throw std::runtime_error("invalid match options");
    const WorkspacePaths paths(*workspace);
    Database db(paths.database);
    const MatchStageReport report =
        MatchWorkspacePairs(project,
                            paths,
                            PriorExteriorOrientations(project),
                            *options,
                            *terrain_height,
                            *terrain_range,
                            *force,
                            &db,
                            std::cerr);
    std::cout << "match: " << report.BriefReport() << " -> " << paths.database
              << std::endl;
  });
}

}  // namespace aat

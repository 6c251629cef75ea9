// SPDX-License-Identifier: BSD-3-Clause
// `aat extract`: SIFT/RootSIFT features of every project image into the
// workspace database, skipping images whose file and options are unchanged.
#include "pipeline/commands.h"
#include "pipeline/stage_commands.h"

#include <iostream>
#include <memory>
#include <string>

namespace aat {
void AddExtractCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "extract",
      "Features (SIFT, RootSIFT, grid-distributed cap) of every image into "
      "the workspace database");
  auto project_path = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto options = std::make_shared<FeatureExtractionOptions>();
  // As `aat run` (pipeline/run_command.cc), so that both share the skip
  // state of an image.
  options->max_detection_size_px = kRunMaxDetectionSizePx;
  auto force = std::make_shared<bool>(false);
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--max-features",
                  options->max_num_features,
                  "Keypoints per image (cap over a 3x3 grid)");
  cmd->add_option("--detection-level",
                  options->detection_level,
                  "Pyramid level of detection (0 = full resolution)");
  cmd->add_option("--max-detection-size",
                  options->max_detection_size_px,
                  "Raise the level until the detection image's longer side "
                  "is at most this, px (0: off)")
      ->capture_default_str();
  cmd->add_option("--contrast-threshold",
                  options->contrast_threshold,
                  "SIFT contrast threshold");
  cmd->add_option("--threads", options->num_threads, "Images in parallel");
  cmd->add_flag(
      "--no-root-sift",
      [options](int64_t) { options->root_sift = false; },
      "Plain SIFT descriptors");
  cmd->add_flag("--force", *force, "Re-extract unchanged images too");
  cmd->callback([=]() {
    RunExtract(
        {*project_path, *workspace, *options, *force}, std::cout, std::cerr);
  });
}

}  // namespace aat

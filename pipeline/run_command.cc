// SPDX-License-Identifier: BSD-3-Clause
// `aat run`: the whole job on one project (pipeline/run_pipeline.h):
// tie points, initial orientation, integrated adjustment, report and COLMAP
// export, resumable after an interruption.
//
//   aat run project.yaml --out DIR [--calibration auto|0|6|9|FILE]
//           [--control ...]
#include "pipeline/commands.h"
#include "pipeline/run_pipeline.h"

#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace aat {

void AddRunCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "run",
      "Everything: extract, pairs, match, tracks, initial orientation, "
      "integrated adjustment, report, COLMAP export (resumable)");
  auto o = std::make_shared<RunPipelineOptions>();
  cmd->add_option("project", o->project_path, "project.yaml")->required();
  cmd->add_option("--out", o->out_dir, "Output folder")->required();
  cmd->add_option("--calibration",
                  o->calibration,
                  "Free calibration parameters: 0, 6, 9, auto (what the "
                  "block determines) or a YAML file of parameter groups (as "
                  "`aat adjust`)")
      ->capture_default_str();
  cmd->add_option("--control",
                  o->control,
                  "Control points: all, none or comma-separated names of "
                  "control points (a check point is refused)")
      ->capture_default_str();
  cmd->add_option("--colmap-database",
                  o->colmap_database,
                  "Tie points from the verified matches of this COLMAP "
                  "database (images identified by name) instead of aat's "
                  "extract, pairs and match")
      ->check(CLI::ExistingFile);
  cmd->add_option("--terrain-height",
                  o->terrain_height_m,
                  "Mean terrain height, mapping frame Z (m); default: mean of "
                  "the ground points, else the take-off height (DJI), else "
                  "from unguided probe pairs of the images, else 0");
  cmd->add_option("--terrain-range",
                  o->terrain_range_m,
                  "Terrain heights within +- this of the mean (m)")
      ->capture_default_str();
  cmd->add_option("--boresight-sigma",
                  o->boresight_sigma_deg,
                  "Extra attitude uncertainty in the matching prior (deg)")
      ->capture_default_str();
  cmd->add_option("--max-features",
                  o->extraction.max_num_features,
                  "Keypoints per image")
      ->capture_default_str();
  cmd->add_option("--detection-level",
                  o->extraction.detection_level,
                  "Pyramid level of feature detection (0 = full resolution)")
      ->capture_default_str();
  // Default for 12 MP aerial frames: detection on a ~1000 px image (level 2
  // of 4000 x 3000), positions refined at full resolution (bench/
  // vs_colmap.sh measures time and accuracy against COLMAP).
  o->extraction.max_detection_size_px = kRunMaxDetectionSizePx;
  cmd->add_option("--max-detection-size",
                  o->extraction.max_detection_size_px,
                  "Raise the detection level until the detection image's "
                  "longer side is at most this, px (0: off)")
      ->capture_default_str();
  cmd->add_flag("!--no-completion",
                o->completion.enabled,
                "Do not complete the tracks by reprojection "
                "(matching/track_completion.h)");
  cmd->add_flag("!--no-area-matching",
                o->completion.area.enabled,
                "Do not search the images themselves for the tie points' "
                "missing rays (matching/area_matching.h)");
  cmd->add_flag("!--no-retrack",
                o->retrack.enabled,
                "Do not build the tie points again with the adjusted "
                "orientation where the priors misplaced the searches "
                "(pipeline/retrack.h)");
  cmd->add_option_function<std::string>(
         "--colmap-mapper",
         [o](const std::string& v) {
           o->colmap_mapper = ParseColmapRouteUse(v);
         },
         "COLMAP's mapper as the second route of the initial orientation "
         "from the images (pipeline/colmap_mapper.h): fallback (where the "
         "run's own leaves images unregistered), always, or never")
      ->check(CLI::IsMember({"fallback", "always", "never"}))
      ->default_str("fallback");
  cmd->add_option("--colmap",
                  o->colmap_executable,
                  "COLMAP executable of that route (a path or a name in PATH)")
      ->capture_default_str();
  CLI::Option* min_overlap =
      cmd->add_option("--min-overlap",
                      o->pairs.min_overlap_share,
                      "Minimum footprint overlap share of a pair (default "
                      "with consumer-grade attitudes: 0.02)")
          ->capture_default_str();
  cmd->add_option("--threads",
                  o->num_threads,
                  "Threads of extraction, matching and the solver (0: all)")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
         "--initial-orientation",
         [o](const std::string& v) {
           o->initial_orientation = ParseInitialOrientationMode(v);
         },
         "auto (from the images where the GNSS/IMU priors are missing or "
         "consumer grade), images, or gnss-imu (direct georeferencing)")
      ->check(CLI::IsMember({"auto", "images", "gnss-imu"}))
      ->default_str("auto");
  cmd->add_flag("--strict",
                o->strict,
                "Treat a degenerate block or a plausibility warning "
                "(evaluation/plausibility.h) as an error; outputs are kept");
  cmd->add_flag("!--stated-tie-sigma",
                o->estimate_tie_sigma,
                "Weight the tie points with the project's image sigma "
                "instead of estimating their sigma (variance component)");
  cmd->add_flag(
      "--no-html",
      [o](int64_t) { o->write_html = false; },
      "Write report.json only");
  cmd->add_flag("--force", o->force, "Redo every stage");
  cmd->callback([o, min_overlap]() {
    o->min_overlap_share_given = min_overlap->count() > 0;
    if (o->num_threads > 0) {
      o->extraction.num_threads = o->num_threads;
      o->matching.num_threads = o->num_threads;
    }
    if (!o->Check()) throw std::runtime_error("invalid run options");
    const RunPipelineSummary summary = RunPipeline(*o, std::cerr);
    std::cout << summary.BriefReport() << std::flush;
    if (!summary.success) throw std::runtime_error(summary.message);
  });
}

}  // namespace aat

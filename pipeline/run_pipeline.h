// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// `aat run`: the whole job on one project (issue 7):
//   extract -> pairs -> match -> tracks     tie points (matching/, workspace
//                                           DIR/workspace)
//   orientation                             initial EO by direct
//                                           georeferencing, or from the
//                                           images where the priors are
//                                           missing or consumer grade
//                                           (pipeline/initial_orientation.h;
//                                           before tracks) (DIR/initial/)
//   adjust                                  integrated adjustment with the
//                                           calibration set (DIR/adjustment/)
//   evaluate                                DSO vs ISO report (DIR/report/)
//   export                                  COLMAP text model (DIR/colmap/)
// A project without images but with its own tie measurements (e.g. the
// simulator's) skips the four tie-point stages and uses those. With
// `colmap_database` the stage `import` (matching/colmap_import.h) replaces
// extract, pairs and match: COLMAP's verified matches, images identified by
// name, go through tracks and everything after it as aat's would. Consumer-grade
// priors (a drone folder read from EXIF/XMP) are handled in match and tracks
// by pipeline/prior_check.h: gross heading errors corrected from the image
// geometry, the triangulation limit widened to the priors' uncertainty.
// Outputs of the adjustment include adjustment.json and
// gnss_imu_residuals.csv (pipeline/adjustment_output.h).
//
// Resumption. The matching stages skip unchanged images and pairs through
// the hashes in the workspace database. Every stage's input hash (project
// files, options, the previous stage's output) is recorded in DIR/
// run_state.txt, rewritten atomically after the stage finished; a stage whose
// hash is recorded and whose outputs exist is skipped (pipeline/
// stage_runner.h; the stages in pipeline/run_stages.h). The adjustment is
// deterministic, so when a stage after it must be redone the block is
// re-adjusted in memory and ends with the same numbers.

#include "evaluation/plausibility.h"
#include "matching/features.h"
#include "matching/matcher.h"
#include "matching/pairs.h"
#include "matching/track_completion.h"
#include "matching/tracks.h"
#include "pipeline/initial_orientation.h"
#include "pipeline/retrack.h"
#include "pipeline/stage_runner.h"

#include <Eigen/Core>

#include <iosfwd>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace aat {

struct RunPipelineOptions {
  std::string project_path;
  std::string out_dir;
  // Free calibration groups: "0", "6", "9", "auto" (what the block
  // determines, BundleAdjustmentConfig::ResolveAuto: "9" for a certified
  // camera with control points; self-calibration of a nominal EXIF camera;
  // no GNSS shift without control points) or a calibration-groups YAML of
  // `aat adjust --calibration`.
  std::string calibration = "auto";
  // Control points: all, none or comma-separated names.
  std::string control = "all";
  // Tie points from this COLMAP database's verified matches instead of
  // aat's extract/pairs/match (matching/colmap_import.h); "" = aat's own.
  std::string colmap_database;
  // Mean terrain height (mapping frame Z, m) for pairs and matching; NaN:
  // MeanTerrainHeight(project) (the ground points, else the take-off height
  // of a DJI folder, else 0).
  double terrain_height_m = std::numeric_limits<double>::quiet_NaN();
  // Terrain heights within +- this of the mean, m (>= 0).
  double terrain_range_m = 200.0;
  // Extra attitude uncertainty of an uncalibrated boresight in the matching
  // prior, deg (>= 0). The default covers misalignments of ~0.1 deg (the
  // seed's 0.1 gon): without it the epipolar band of a pair flown in opposite
  // directions misses the points (the misalignment acts twice across the
  // baseline) and its matching falls back to the slow descriptor search
  // (rendered-small: 25 of 79 pairs failed, match stage ~100 s; with 0.15:
  // 79 of 79 verified in 4 s).
  double boresight_sigma_deg = 0.15;
  // Initial orientation: from the images where the priors are missing or
  // consumer grade (auto), always, or always by direct georeferencing
  // (pipeline/initial_orientation.h).
  InitialOrientationMode initial_orientation = InitialOrientationMode::kAuto;
  ImageOrientationOptions image_orientation;
  // COLMAP's mapper as the second route where the run's own structure from
  // motion leaves images unregistered (pipeline/colmap_mapper.h); its
  // folder is workspace/colmap_mapper.
  ColmapRouteUse colmap_mapper = ColmapRouteUse::kFallback;
  std::string colmap_executable = "colmap";
  FeatureExtractionOptions extraction;
  PairSelectionOptions pairs;
  // Footprints computed from consumer-grade attitudes (EXIF/XMP, 0.5 deg or
  // worse) are uncertain: pairs.min_overlap_share is lowered to this for
  // them unless it was set explicitly (min_overlap_share_given); in (0, 1].
  double consumer_min_overlap_share = 0.02;
  bool min_overlap_share_given = false;
  MatchingOptions matching;
  TrackBuildingOptions tracks;
  TriangulationOptions triangulation;
  TrackCompletionOptions completion;
  // The tracks stage again with the adjusted orientation where the priors
  // put its predictions beyond the search radius (pipeline/retrack.h).
  RetrackOptions retrack;
  // Estimate the sigma of the automatic tie points (variance component,
  // BundleAdjustmentOptions::estimate_tie_point_sigma) instead of using the
  // project's image sigma for them.
  bool estimate_tie_sigma = true;
  // Solver threads (0: all cores).
  int num_threads = 0;
  bool strict = false;
  // Also report.html.
  bool write_html = true;
  // Redo every stage.
  bool force = false;
  bool Check() const;
};

struct RunPipelineSummary {
  bool success = false;
  std::string message;
  std::vector<StageTiming> stages;
  int num_images = 0;
  // Images tied into the block by at least kMinImagePointsForOrientation
  // image points (adjustment/bundle_adjuster.h).
  int num_oriented_images = 0;
  int num_tie_points = 0;
  double sigma0 = 0.0;
  double sigma0_um = 0.0;
  // Sigma of the tie-point image observations used in the final pass, um
  // and px (the stated image sigma, or its variance-component estimate).
  double tie_sigma_um = 0.0;
  double tie_sigma_px = 0.0;
  bool tie_sigma_estimated = false;
  // A-posteriori sigma0 of each observation group (ObservationGroupName ->
  // sqrt(v'Pv / sum of redundancy numbers)).
  std::map<std::string, double> group_sigma0;
  // RMS of the tie-point image residuals, px (x and y pooled).
  double reprojection_rms_px = 0.0;
  // Check points: DSO, ISO (no GCPs; the seed's definition) and, when the
  // run used control points, "AAT with n GCPs" (aat_label empty otherwise).
  int num_check_points = 0;
  Eigen::Vector3d dso_icp_rms_m = Eigen::Vector3d::Zero();
  bool has_iso = true;  // false: no datum without GCPs, no ISO column
  Eigen::Vector3d iso_icp_rms_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d iso_icp_predicted_rms_m = Eigen::Vector3d::Zero();
  std::string aat_label;
  Eigen::Vector3d aat_icp_rms_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d aat_icp_predicted_rms_m = Eigen::Vector3d::Zero();
  std::string report_json;
  std::string report_html;
  std::string geopackage;  // report/block.gpkg (pipeline/geopackage.h)
  std::string colmap_dir;
  // Plausibility of the adjustment (evaluation/plausibility.h); with
  // `strict` a finding of severity WARNING makes the run fail (success
  // false, message StrictPlausibilityFailure) after every output is written.
  std::vector<PlausibilityWarning> warnings;
  double total_seconds = 0.0;
  std::string BriefReport() const;
};

// Runs (or resumes) the pipeline; progress and a timing line per stage
// ("stage match: 12.3 s") go to `log`. Bad input throws (InputError, or
// std::runtime_error naming the path); a failed adjustment comes back in the
// summary.
RunPipelineSummary RunPipeline(const RunPipelineOptions& options,
                               std::ostream& log);

}  // namespace aat

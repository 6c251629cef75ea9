// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The stages of `aat run` (pipeline/run_pipeline.h) and what they share;
// internal to run_pipeline.cc (the adjustment and the stages after it) and
// tie_point_stages.cc (the tie points and the initial orientation). Each
// stage runs or is skipped through the run's StageRunner
// (pipeline/stage_runner.h).

#include "core/atomic_file.h"
#include "core/scene.h"
#include "matching/matcher.h"
#include "matching/workspace.h"
#include "pipeline/initial_orientation.h"
#include "pipeline/run_pipeline.h"
#include "pipeline/stage_runner.h"

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace aat {

// What the stages of one run share: the project as they change it (cameras
// and EOs from the images, corrected headings), the tie points, and the
// hashes that key the later stages.
struct PipelineRun {
  // Loads the project and creates the output folder (throws as
  // RunPipeline).
  PipelineRun(const RunPipelineOptions& run_options, std::ostream& run_log);

  const RunPipelineOptions& options;
  std::ostream& log;
  Project project;
  const std::string out;  // absolute
  // One process per output folder and workspace (core/atomic_file.h);
  // held before anything of them is read. The lock creates the folder.
  const FolderLock out_lock;
  const FolderLock workspace_lock;
  StageRunner stages;
  const std::string project_hash;
  const WorkspacePaths paths;
  // The --control selection, checked against the project before any stage
  // runs (ControlPointSelection).
  const std::optional<std::set<std::string>> control_points;
  double terrain_height_m = 0.0;
  // The initial EOs: direct georeferencing, replaced by the orientation from
  // the images where the run uses it (oriented_from_images).
  std::map<ImageId, ExteriorOrientation> prior_eos;
  // Direct georeferencing as read, kept when the initial orientation comes
  // from the images.
  std::map<ImageId, ExteriorOrientation> dso_eos;
  bool oriented_from_images = false;
  // The matching prior: the project's GNSS/IMU sigma and the boresight's.
  MatchingOptions matching;
  ColmapRoute colmap_route;
  // The tie points of the adjustment, `tie_names[id - 1]` their labels.
  std::vector<std::string> tie_names;
  std::vector<ImageMeasurement> ties;
  std::string ties_hash;
  // The database of the verified matches the tracks stage used ("" for the
  // project's own tie points).
  std::string tracks_database;
  // The a-priori cameras as the adjustment starts from them (from the
  // images they change with the matches, not with the project).
  std::string cameras_text;
  // The input hash of the adjustment (and of evaluate and export).
  std::string adjust_hash;
};

// The bytes of a file, "" when it cannot be read.
std::string ReadFileOrEmpty(const std::string& path);
// Hash of a set of EOs (the initial orientation the tracks stage used).
std::string EoHash(const std::map<ImageId, ExteriorOrientation>& eos);

// The tie points (run->ties, tie_names, ties_hash, tracks_database):
// imported from a COLMAP database (import, tracks), else the matching stages
// when the project has images (extract, terrain, pairs, match, tracks), else
// the project's own tie measurements; with image-orientation before tracks
// where the run orients from the images.
void TiePointStages(PipelineRun* run);

// orientation: the initial orientation (direct georeferencing with the
// a-priori calibration, or from the images) as DIR/initial/orientation.csv.
void InitialOrientationStage(PipelineRun* run);

}  // namespace aat

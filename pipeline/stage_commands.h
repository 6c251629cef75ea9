// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The stages of `aat run` one at a time, as the single-stage commands run
// them (`aat extract`, `pairs`, `match`, `tracks`, `georef`): each function
// loads the project, does the stage's work in the workspace (or output
// folder), prints its one-line report to `out` and progress and warnings to
// `log`, and throws on failure. A command only maps its flags to the request
// and calls one of them. What a stage shares with `aat run`
// (run_pipeline.cc, tie_point_stages.cc) is here once: the matching priors
// and the written pair list.

#include "core/scene.h"
#include "matching/features.h"
#include "matching/matcher.h"
#include "matching/pairs.h"
#include "matching/track_completion.h"
#include "matching/tracks.h"

#include <limits>
#include <ostream>
#include <string>

namespace aat {

// `options` with the prior sigmas of the project's stochastic model: the
// largest GNSS component for the position, the largest IMU component and
// the allowance `boresight_sigma_deg` of an uncalibrated boresight added in
// quadrature for the attitude. As `aat run` and `aat match` match.
MatchingOptions WithPriorSigmas(MatchingOptions options,
                                const Project& project,
                                double boresight_sigma_deg);

// The pairs of overlapping footprints on `terrain` (SelectPairsForProject),
// written by image name to `pairs_path` (pairs.txt, atomically); the
// selection's warnings (images without a footprint) go to `log`.
PairSelectionReport SelectAndWritePairs(const Project& project,
                                        const TerrainHeight& terrain,
                                        const PairSelectionOptions& options,
                                        const std::string& pairs_path,
                                        std::ostream& log);

// The terrain height a single stage works with: `given_m` where finite, else
// the height the project knows (KnownTerrainHeight); throws naming the flag
// when there is neither.
double StageTerrainHeight(const Project& project, double given_m);

constexpr double kNoTerrainHeight = std::numeric_limits<double>::quiet_NaN();

struct ExtractRequest {
  std::string project_path;
  std::string workspace;
  FeatureExtractionOptions options;
  bool force = false;  // re-extract unchanged images too
};
// Features of every project image into the workspace database.
void RunExtract(const ExtractRequest& request,
                std::ostream& out,
                std::ostream& log);

struct PairsRequest {
  std::string project_path;
  std::string workspace;
  std::string dem_path;  // a DEM in the project CRS; else the height below
  double terrain_height_m = kNoTerrainHeight;  // StageTerrainHeight
  PairSelectionOptions options;
};
// The image pairs of overlapping footprints into workspace/pairs.txt.
void RunPairs(const PairsRequest& request,
              std::ostream& out,
              std::ostream& log);

struct MatchRequest {
  std::string project_path;
  std::string workspace;
  MatchingOptions options;  // prior sigmas set by WithPriorSigmas
  double terrain_height_m = kNoTerrainHeight;  // StageTerrainHeight
  double terrain_range_m = 200.0;
  double boresight_sigma_deg = 0.15;  // as `aat run` (run_pipeline.h)
  bool force = false;                 // re-match unchanged pairs too
};
// Matching and verification of the pairs of workspace/pairs.txt.
void RunMatch(const MatchRequest& request,
              std::ostream& out,
              std::ostream& log);

struct TracksRequest {
  std::string project_path;
  std::string workspace;
  TrackBuildingOptions tracks;
  TriangulationOptions triangulation;
  TrackCompletionOptions completion;
  // The verified matches of this COLMAP database (imported into the
  // workspace's colmap_import.db) instead of the workspace database's.
  std::string colmap_database;
};
// Tie-point tracks, triangulated from the prior EO, and their quality.
void RunTracks(const TracksRequest& request,
               std::ostream& out,
               std::ostream& log);

struct GeorefRequest {
  std::string project_path;
  std::string out_dir;
  std::string calibration_path;  // empty: the project's calibration
};
// Direct georeferencing of every image: orientation.csv and
// calibration.yaml in out_dir, written only when every image has a GNSS
// position and an attitude (else an error naming the first that has not).
void RunGeoref(const GeorefRequest& request, std::ostream& out);

}  // namespace aat

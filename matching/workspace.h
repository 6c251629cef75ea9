// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Files of the tie-point stages in a workspace folder (DESIGN.md section 6):
//   database.db            COLMAP-schema SQLite database (database.h)
//   pairs.txt              selected pairs, one "name1 name2" per line (the
//                          format of COLMAP's matches_importer pair lists)
//   tiepoints_image.csv    image, point, col, row: image measurements of
//                          the tie points in the project's image
//                          measurements format (docs/project-file.md;
//                          pixels, centre of the top-left pixel at (0, 0))
//   tiepoints_object.csv   point, X_m, Y_m, Z_m (mapping frame), rays,
//                          max_angle_deg, rms_px (prior-EO triangulation)
//   tiepoints.json         tie-point quality (tiepoint_quality.h)
//   colmap_import.db       verified matches imported from a COLMAP database
//                          (colmap_import.h), kept apart from database.db
// Every text file is written by core/atomic_file.h (a temporary name in the
// same folder, then a rename), so a killed stage never leaves a half-written
// file behind.

#include "core/input_hasher.h"
#include "core/scene.h"
#include "matching/features.h"
#include "matching/matcher.h"
#include "matching/track_completion.h"
#include "matching/tracks.h"

#include <cstdint>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace aat {

class Database;

struct WorkspacePaths {
  explicit WorkspacePaths(const std::string& dir);
  std::string dir, database, pairs, tiepoints_image, tiepoints_object,
      tiepoints_json, colmap_import;
};

// pairs.txt: image names, one pair per line; '#' comments.
void WritePairsFile(
    const std::string& path,
    const std::vector<std::pair<std::string, std::string>>& pairs);
std::vector<std::pair<std::string, std::string>> ReadPairsFile(
    const std::string& path);

// Tie points with ids 1, 2, ... in `points` order. `names` gives the image
// name of each image id.
std::string FormatTiePointImageCsv(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const std::map<ImageId, std::string>& names);
std::string FormatTiePointObjectCsv(
    const std::vector<TriangulatedTrack>& points);

// The tracks stage of `aat tracks` and `aat run`: tracks (union-find) from
// the verified matches of `database`, triangulated with the prior EO `eos`,
// completed by reprojection (track_completion.h) and triangulated again,
// written to tiepoints_image.csv, tiepoints_object.csv and tiepoints.json of
// `paths` (atomically). Returns the stage's report lines.
std::string BuildTiePoints(const Project& project,
                           const std::map<ImageId, ExteriorOrientation>& eos,
                           const Database& database,
                           const TrackBuildingOptions& track_options,
                           const TriangulationOptions& triangulation_options,
                           const TrackCompletionOptions& completion_options,
                           const WorkspacePaths& paths);

// Stage hashes of the workspace database (aat_stage_hashes), shared by
// `aat extract` / `aat match` and `aat run` so that they share the skip
// state: the inputs and options that produced an image's features (file
// name, size and modification time, extraction options) and a pair's
// matches (both images' feature hashes, the matching options and, for a
// guided pair only, the prior EOs, terrain band and guidance options; pass
// nullptr EOs for a pair matched without guidance, whose matches do not
// depend on them).
// Adds an exterior orientation (centre, rotation) to a stage hash.
void HashEo(InputHasher* h, const ExteriorOrientation& eo);

// The verified matches of every pair of `database` that has any (the
// inlier matches of its two-view geometry), in the database's pair order.
std::vector<PairMatches> ReadVerifiedMatches(const Database& database);

std::string FeatureExtractionHash(const std::string& image_path,
                                  const FeatureExtractionOptions& options);
std::string PairMatchingHash(const std::string& features1,
                             const std::string& features2,
                             const ExteriorOrientation* eo1,
                             const ExteriorOrientation* eo2,
                             double terrain_height_m,
                             double terrain_range_m,
                             const MatchingOptions& options);

// The match stage of `aat match` and `aat run`: every pair of pairs.txt
// (`paths.pairs`, image names of `project`) matched with the features of
// `database` (guided by the prior EO `eos` where both images have one, in
// the terrain band height +- range, where PriorGuidanceApplies; else
// exhaustively), verified and written with its stage hash; a pair whose hash
// is unchanged is skipped unless `force`. A changed prior EO (a corrected
// heading) therefore re-matches only the guided pairs of that image. Matching
// is deterministic: FLANN and OpenCV's RNG are seeded per image and per
// pair, so a resumed stage gives the matches of an uninterrupted one.
// Progress goes to `log`. Throws InputError for a pair naming an unknown
// image.
struct MatchStageReport {
  int num_pairs = 0;
  int num_verified = 0;
  int num_failed = 0;   // failed verification
  int num_skipped = 0;  // unchanged
  int num_missing = 0;  // an image without features
  int64_t num_inliers = 0;
  double match_seconds = 0.0;  // summed over matched pairs
  int num_on_workers = 0;      // matched by a distributed run's workers
  // The most images prepared for matching at once in this process (the
  // match stage's memory: about 4 MB each at 8,000 features).
  int max_prepared_images = 0;
  int NumMatched() const { return num_verified + num_failed; }
  std::string BriefReport() const;
};
MatchStageReport MatchWorkspacePairs(
    const Project& project,
    const WorkspacePaths& paths,
    const std::map<ImageId, ExteriorOrientation>& eos,
    const MatchingOptions& options,
    double terrain_height_m,
    double terrain_range_m,
    bool force,
    Database* database,
    std::ostream& log);

// The format of the workspace database this aat writes (aat_workspace key
// "format"); raised when a change makes older databases unreadable.
inline constexpr int kWorkspaceFormat = 1;

// Makes sure the workspace database `db` belongs to `project` and to this
// aat before anything is written to it: a new (empty) database gets the
// record (format, images folder: its canonical path); one made for another
// images folder, by another workspace format or without the record (another
// aat version, another program) is refused with std::runtime_error naming
// the database, what it holds and what to do. Nothing but aat's empty
// bookkeeping tables (Database's constructor) has touched it then.
void ClaimWorkspaceDatabase(Database* db, const Project& project);

// The extract stage of `aat extract` and `aat run`: cameras and images of
// `project` written to `database`, then the features of every image of
// project.images_dir (in parallel), each with its stage hash in one
// transaction; an image whose hash is unchanged (and that has keypoints) is
// skipped unless `force`. An image that cannot be read or extracted is
// logged, listed in `failed` and left without features. Progress goes to
// `log`.
struct ExtractStageReport {
  int num_extracted = 0;
  int num_skipped = 0;  // unchanged
  std::vector<std::string> failed;
  int64_t num_keypoints = 0;  // of the extracted images
  int num_on_workers = 0;     // extracted by a distributed run's workers
  double seconds = 0.0;
  std::string BriefReport() const;
};
ExtractStageReport ExtractWorkspaceFeatures(
    const Project& project,
    const FeatureExtractionOptions& options,
    bool force,
    Database* database,
    std::ostream& log);

}  // namespace aat

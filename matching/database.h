// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The workspace database (DESIGN.md section 6): SQLite in COLMAP 3.8's schema
// exactly (tables cameras, images, keypoints, descriptors, matches,
// two_view_geometries; colmap/src/base/database.cc), so that COLMAP's tools
// open it, plus aat's own bookkeeping tables (prefixed `aat_`, ignored by
// COLMAP):
//   aat_stage_hashes(stage, item, hash): hash of the inputs and options that
//     produced an item (an image's features, a pair's matches), so a rerun
//     skips unchanged work;
//   aat_match_stats(pair_id, ...): per-pair filter counts for tiepoints.json.
//
// Blobs as COLMAP stores them (row-major, native little-endian):
//   keypoints    float32, rows x 6: x, y, a11, a12, a21, a22 (affine shape:
//                scale * [cos -sin; sin cos] of the orientation)
//   descriptors  uint8, rows x 128
//   matches      uint32, rows x 2 (point2D indices in image_id1, image_id2)
//   cameras.params float64, in the COLMAP model's parameter order
//   F, E, H      float64 3x3 row-major; qvec float64 x4 (w,x,y,z); tvec x3
// pair_id = image_id1 * 2147483647 + image_id2 with image_id1 < image_id2;
// matches of a pair given in the other order are stored with swapped columns.
//
// Conventions converted here and only here:
//   - pixels: COLMAP puts the centre of the top-left pixel at (0.5, 0.5),
//     aat at (0, 0) (DESIGN.md section 2): x_colmap = x_aat + 0.5.
//   - camera: aat's photogrammetric camera (core/camera.h) becomes COLMAP's
//     FULL_OPENCV (model id 6: fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6)
//     by core/colmap_camera.h's ToFullOpenCvColmapCamera: f = c / p,
//     cx = W/2 + x0/p, cy = H/2 - y0/p, and because y' points up where
//     OpenCV's y points down, OpenCV's (p1, p2) = (-p2_aat, p1_aat) (derived
//     in core/colmap_camera.cc, checked in database_test against
//     cv::projectPoints).
//
// Crash safety: each Write* of a stage runs inside a Transaction together
// with the item's stage hash, so an interrupted stage leaves either the old
// or the new state of an item, never a half-written one; SQLite's journal
// makes the commit atomic.

#include "core/camera.h"
#include "core/colmap_camera.h"
#include "matching/feature_types.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

struct sqlite3;

namespace aat {

// Per-pair counts of the matching filters (matcher.h fills them).
struct PairMatchStats {
  int num_features1 = 0;
  int num_features2 = 0;
  int num_no_candidate = 0;     // query without any neighbour in the band
  int num_ratio_rejected = 0;   // failed the ratio test
  int num_mutual_rejected = 0;  // failed the mutual (cross) check
  int num_putative = 0;         // matches that entered verification
  int num_inliers = 0;          // verified matches (0 if the pair failed)
  double seconds = 0.0;
};

class Database {
 public:
  enum class OpenMode {
    kReadWrite,  // opens or creates the database and its tables
    kReadOnly,   // an existing COLMAP database, e.g. one made by COLMAP's
                 // feature_extractor and matchers; never written, aat_
                 // tables not needed
  };
  // Throws std::runtime_error naming the path on failure (read-only: also
  // when the file is not a database or lacks one of COLMAP's tables).
  explicit Database(const std::string& path,
                    OpenMode mode = OpenMode::kReadWrite);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  const std::string& path() const { return path_; }

  static constexpr uint64_t kMaxNumImages = 2147483647;
  static uint64_t PairId(ImageId image_id1, ImageId image_id2);
  static std::pair<ImageId, ImageId> ImagePairFromPairId(uint64_t pair_id);

  // RAII transaction: commits in Commit(), rolls back when destroyed
  // uncommitted (an exception or a kill leaves the previous state).
  class Transaction {
   public:
    explicit Transaction(Database* database);
    ~Transaction();
    void Commit();

   private:
    Database* database_;
    bool done_ = false;
  };

  // Cameras and images (INSERT OR REPLACE; ids as given, must be < 2^31).
  void WriteCamera(const Camera& camera);
  // A camera row as COLMAP's parameters of `model_id` (for a model other
  // than the FULL_OPENCV that WriteCamera writes).
  void WriteColmapCamera(CameraId camera_id,
                         int model_id,
                         int width_px,
                         int height_px,
                         const std::vector<double>& params);
  void WriteImage(ImageId image_id,
                  const std::string& name,
                  CameraId camera_id);
  int NumImages() const;
  std::vector<std::pair<ImageId, std::string>> ReadImages() const;
  // (model id, width, height, params) of a camera; nullopt when absent.
  struct ColmapCameraRow {
    int model_id = 0;
    int width_px = 0;
    int height_px = 0;
    std::vector<double> params;
  };
  std::optional<ColmapCameraRow> ReadCamera(CameraId camera_id) const;

  // Features (keypoints + descriptors) of an image; replace existing.
  void WriteFeatures(ImageId image_id, const FeatureSet& features);
  // nullopt when the image has no keypoints row. width/height come from the
  // image's camera when known.
  std::optional<FeatureSet> ReadFeatures(ImageId image_id) const;
  std::vector<Keypoint> ReadKeypoints(ImageId image_id) const;
  int NumKeypoints(ImageId image_id) const;

  // Raw (putative) matches of a pair.
  void WriteMatches(ImageId image_id1,
                    ImageId image_id2,
                    const std::vector<FeatureMatch>& matches);
  std::vector<FeatureMatch> ReadMatches(ImageId image_id1,
                                        ImageId image_id2) const;
  // Verified geometry (inlier matches in `geometry.inlier_matches`).
  void WriteTwoViewGeometry(ImageId image_id1,
                            ImageId image_id2,
                            const TwoViewGeometry& geometry);
  std::optional<TwoViewGeometry> ReadTwoViewGeometry(ImageId image_id1,
                                                     ImageId image_id2) const;
  // Every pair with a two_view_geometries row, image_id1 < image_id2.
  std::vector<std::pair<ImageId, ImageId>> ReadTwoViewGeometryPairs() const;
  void DeletePair(ImageId image_id1, ImageId image_id2);

  void WriteMatchStats(ImageId image_id1,
                       ImageId image_id2,
                       const PairMatchStats& stats);
  std::optional<PairMatchStats> ReadMatchStats(ImageId image_id1,
                                               ImageId image_id2) const;

  // The workspace's own record (aat_workspace: key, value), e.g. its format
  // version and project (matching/workspace.h, ClaimWorkspaceDatabase).
  std::optional<std::string> ReadWorkspaceValue(const std::string& key) const;
  void WriteWorkspaceValue(const std::string& key, const std::string& value);

  // Stage bookkeeping: "" when absent.
  std::string ReadStageHash(const std::string& stage, uint64_t item) const;
  void WriteStageHash(const std::string& stage,
                      uint64_t item,
                      const std::string& hash);

 private:
  void Exec(const std::string& sql) const;
  void CreateTables() const;

  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace aat

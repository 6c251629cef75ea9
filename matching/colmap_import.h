// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Tie points from a COLMAP database (issue 7, "import of a COLMAP database's
// matches as tie points"): the keypoints and verified matches that COLMAP's
// feature_extractor and matchers (or any tool writing COLMAP's schema) put
// in a database, copied into an aat workspace database under the project's
// image ids, so that the tracks stage, the adjustment and the evaluation run
// on them unchanged.
//
// COLMAP numbers its images in the order it extracted them, so its ids mean
// nothing to the project; images are identified by name: the COLMAP name
// (relative to COLMAP's --image_path, may contain folders) equal to the
// project's image name, else its file name (the part after the last '/')
// when exactly one project image has it. Database images the project does
// not know, and their pairs, are skipped and counted; project images without
// a database image are counted (they get no tie points).
//
// Checked, each a clear error naming the database: the image size of every
// used COLMAP camera equals the project camera's (keypoints in another pixel
// grid would be silently wrong); every match indexes an existing keypoint; two
// COLMAP images with the same project image. Pixel conventions are converted
// by Database (COLMAP's pixel corner at 0, aat's pixel centre at 0).
//
// Only verified matches are imported: two_view_geometries rows whose
// configuration is a geometric model (CALIBRATED, UNCALIBRATED, PLANAR,
// PANORAMIC, PLANAR_OR_PANORAMIC, MULTIPLE); DEGENERATE, UNDEFINED and
// WATERMARK pairs are skipped. The tracks stage then checks every track
// against the project's prior orientation, as for aat's own matches.

#include "core/scene.h"

#include <cstdint>
#include <string>

namespace aat {

class Database;

struct ColmapImportReport {
  int num_database_images = 0;
  int num_images = 0;          // database images found in the project
  int num_unknown_images = 0;  // database images not in the project
  int num_project_images_missing = 0;
  int64_t num_keypoints = 0;        // of the imported images
  int num_pairs = 0;                // imported verified pairs
  int num_pairs_unknown_image = 0;  // skipped: an image not in the project
  int num_pairs_not_verified = 0;   // skipped: degenerate/undefined/watermark
  int64_t num_matches = 0;          // imported verified matches
  std::string BriefReport() const;
};

// Copies cameras and images of `project`, the keypoints and descriptors of
// every database image found in it and the verified matches of `colmap` into
// `workspace` (which should be empty; existing rows of the same ids are
// replaced). One transaction: an interruption leaves `workspace` as it was.
// Throws InputError (see above) on inconsistent input.
ColmapImportReport ImportColmapMatches(const Database& colmap,
                                       const Project& project,
                                       Database* workspace);

// The same from files: the COLMAP database at `colmap_path` (opened
// read-only) into a new database at `workspace_path` (an existing file is
// removed first, so nothing of an earlier import or of aat's own matching
// survives in it).
ColmapImportReport ImportColmapDatabase(const std::string& colmap_path,
                                        const Project& project,
                                        const std::string& workspace_path);

}  // namespace aat

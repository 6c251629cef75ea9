// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Gross heading errors of the prior attitudes, found from the image geometry.
//
// Consumer drones write attitudes that can be wrong by far more than their
// noise. In ../shared/data/brighton_beach (DJI Phantom 3) the gimbal and
// flight yaw of the middle strip say -135 deg, the direction of travel,
// while its images look +45 deg like those of the other two strips (their
// relative orientations to the neighbouring strips rotate by a few degrees,
// not 180): the strip was flown backwards. Guided matching within such a
// strip still works (reversing the base keeps the epipolar lines), but rays
// triangulated from those priors diverge, and an adjustment started there
// does not reach the right solution.
//
// The check compares, per verified pair (i, j), the direction of the base as
// the relative orientation sees it in image i's camera frame (the translation
// of the essential matrix, with its cheirality sign) rotated into the
// mapping frame by image i's prior rotation, with the base of the prior
// projection centres (GNSS), both projected on the horizontal plane. Their
// angle is image i's heading error (a rotation about the mapping-frame
// vertical). An image whose pairs agree on an error above the limit gets a
// correction: the circular median of its errors rounded to a multiple of
// `correction_step_deg`, so that reruns on slightly different matches
// correct identically. The noise of the GNSS base (a few metres over a base
// of tens of metres) only matters below the limit. Fine heading errors are
// left to the adjustment.

#include "core/scene.h"
#include "matching/feature_types.h"

#include <map>
#include <string>
#include <vector>

namespace aat {

struct HeadingCheckOptions {
  // Heading error above which a prior counts as a gross error, deg, in
  // (0, 180).
  double max_heading_error_deg = 30.0;
  // Corrections are rounded to multiples of this, deg, in (0, 180].
  double correction_step_deg = 15.0;
  // Pairs used: at least this many verified inliers (>= 5) and a horizontal
  // base of the prior centres of at least this length, m (> 0).
  int min_num_inliers = 15;
  double min_baseline_m = 5.0;
  // The base must lie within this angle of the image plane in the camera
  // frame (near-nadir views), deg, in (0, 90).
  double max_base_elevation_deg = 45.0;
  // An image is corrected when it has at least `min_num_pairs` (>= 1) usable
  // pairs, or one with at least `min_inliers_single_pair` (>=
  // min_num_inliers) inliers, and at least `min_agreeing_share` (in
  // (0.5, 1]) of them lie within max_heading_error_deg of the median. (An
  // image of a misoriented strip may keep a single pair: its pairs across
  // the strips were matched under the wrong prior and failed.)
  int min_num_pairs = 2;
  int min_inliers_single_pair = 50;
  double min_agreeing_share = 0.6;

  bool Check() const;
};

// A verified pair: relative pose cam2_from_cam1 in the computer-vision
// frames (TwoViewGeometry qvec, tvec) and its number of inliers.
struct VerifiedPair {
  ImageId image_id1 = kInvalidImageId;
  ImageId image_id2 = kInvalidImageId;
  Eigen::Vector4d qvec = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);  // w, x, y, z
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  int num_inliers = 0;
};

// The heading error of one image.
struct HeadingCheck {
  ImageId image_id = kInvalidImageId;
  int num_pairs = 0;              // usable pairs
  int max_num_inliers = 0;        // the most inliers of a usable pair
  int num_agreeing = 0;           // within max_heading_error_deg of the median
  double median_error_rad = 0.0;  // circular median, (-pi, pi]
  // Rotation about the mapping-frame vertical to apply to the prior
  // (counter-clockwise seen from above), rad; 0 when not corrected.
  double correction_rad = 0.0;
};

struct HeadingCheckReport {
  int num_images_checked = 0;        // images with at least one usable pair
  std::vector<HeadingCheck> images;  // every checked image, by image id
  int NumCorrected() const;
  // "heading check: 18 images, 6 corrected (DJI_0024.JPG 180 deg, ...)".
  std::string BriefReport(const Project& project) const;
};

// Checks every image of `prior_eos` that appears in `pairs`.
HeadingCheckReport CheckPriorHeadings(
    const std::map<ImageId, ExteriorOrientation>& prior_eos,
    const std::vector<VerifiedPair>& pairs,
    const HeadingCheckOptions& options);

// R_c^m rotated by `angle_rad` about the mapping-frame vertical (the
// projection centre stays).
ExteriorOrientation RotateAboutVertical(const ExteriorOrientation& eo,
                                        double angle_rad);

}  // namespace aat

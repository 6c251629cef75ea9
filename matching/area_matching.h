// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Track completion by area-based matching (DESIGN.md section 5): the rays
// that no detector found.
//
// The keypoint completion (track_completion.h) can only add a keypoint that
// the detector put near the projection; on real imagery most projections
// have none (brighton_beach: 1,816 of 21,178 searches found one), so two-ray
// tie points stay two-ray although their point lies inside the format of
// four or five images. Here the image itself is searched, as the
// photogrammetric AAT packages do (multi-image least-squares matching):
//
// For every triangulated point and every image that sees it (in front,
// inside the format with a margin) without observing it:
// 1. reference: of the images observing the point, the one whose map into
//    the target (step 2) is the least distorted, then, where it finds
//    nothing, the next; template: (2r+1)^2 grey values around its
//    observation at its sub-pixel position, every 2^l px, on the level l of
//    the image pyramid (cv::pyrDown) where the keypoint's SIFT scale is about
//    two samples (features detected on a reduced image have no detail at
//    full resolution);
// 2. geometry: the affine map of the template into the target, the
//    derivative of reference pixel -> ray -> plane through the point
//    (normal: the bisector of the two rays) -> target pixel, distortion
//    included; maps that shrink or stretch by more than max_affine_scale are
//    not searched; the finer of the two images is low-passed to the
//    other's resolution (Gaussian, sigma 0.5 sqrt(s^2 - 1) px);
// 3. coarse search: normalised cross-correlation of the template with the
//    target resampled through the affine map, for every whole-pixel shift
//    within the search radius of the projection (radius = residual_factor x
//    the point's RMS reprojection error within [min, max] px); the peak must
//    reach min_coarse_correlation, lie inside the radius, and beat every
//    other local peak more than 2 px away by min_peak_margin (repetitive
//    texture); a template with less than min_template_std grey values of
//    contrast is not searched;
// 4. refinement: least squares over the six affine parameters, invariant to
//    brightness and contrast (OpenCV's enhanced correlation coefficient,
//    findTransformECC, Evangelidis & Psarakis 2008); the refined
//    correlation must reach min_correlation, the refined shift stay within
//    the radius and the refined affine part within 20 % of the predicted.
// The match is the template centre mapped into the target. A point extended
// in one round is searched again, up to max_rounds, in the images it still
// misses, from its new observations (nearer to them) and intersected again
// with them. The caller adds the matches as observations and triangulates
// again (TriangulateTracks), whose reprojection test removes what does not
// fit; the adjustment's data snooping removes what the test does not see.
//
// The searches run on num_threads threads of their own, with OpenCV's
// threads off meanwhile (its calls inside them would only compete).
// Images are decoded once when all of them fit max_cached_image_bytes, else
// twice per round (templates, then searches); templates are cut only for the
// (point, reference) pairs some search uses.

#include "matching/feature_types.h"
#include "matching/tracks.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace aat {

struct AreaMatchingOptions {
  bool enabled = true;
  // Template half size, px: (2r+1) x (2r+1) grey values.
  int patch_radius_px = 15;
  // Search radius around the projection, px (0 < min <= max).
  double min_search_radius_px = 3.0;
  double max_search_radius_px = 10.0;
  double residual_factor = 3.0;
  // Correlation coefficient of the coarse peak and after refinement, (0, 1].
  double min_coarse_correlation = 0.7;
  double min_correlation = 0.8;
  // The coarse peak minus the best other peak more than 2 px away, >= 0.
  double min_peak_margin = 0.1;
  // Standard deviation of the template's grey values, >= 0.
  double min_template_std = 4.0;
  // Largest scale change of the reference->target map (both singular values
  // within [1/s, s]), >= 1.
  double max_affine_scale = 2.5;
  int max_iterations = 10;
  // Rounds: a point extended in one round is searched again in the images
  // it still misses, from its new observations, [1, ...).
  int max_rounds = 3;
  // Decoded images kept for the second pass when all fit, bytes.
  int64_t max_cached_image_bytes = int64_t{2} << 30;
  int num_threads = -1;
  bool Check() const;
};

struct AreaMatchingReport {
  int num_points = 0;             // points given
  int num_rounds = 0;             // rounds run
  int num_searches = 0;           // (point, image) projections, all rounds
  int num_textureless = 0;        // template below min_template_std
  int num_distorted = 0;          // affine scale beyond max_affine_scale
  int num_low_correlation = 0;    // coarse or refined correlation too low
  int num_ambiguous = 0;          // second peak within min_peak_margin
  int num_not_converged = 0;      // refinement failed or left the radius
  int num_unreadable_images = 0;  // images that could not be read or sized
  int num_added = 0;              // observations found
  int num_extended_points = 0;    // points with at least one new observation
  double mean_length_before = 0.0;
  double mean_length_after = 0.0;
  double seconds = 0.0;
  std::string BriefReport() const;
};

struct AreaMatch {
  int point = -1;  // index into the points given
  ImageId image_id = kInvalidImageId;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // col, row
  double correlation = 0.0;                         // refined
  ImageId reference_image_id = kInvalidImageId;
  float scale_px = 0.0f;  // the reference keypoint's SIFT scale, in this image
};

// The grey values (CV_8UC1) of an image on its stored sensor grid, the grid
// its keypoints refer to; an empty Mat when it cannot be read.
using ImageSource = std::function<cv::Mat(ImageId)>;

// The new observations of `points`, at most one per (point, image), sorted
// by point and image. `images` are the images with their EO and keypoints
// (as for TriangulateTracks).
std::vector<AreaMatch> MatchTracksByArea(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const ImageSource& load,
    const AreaMatchingOptions& options,
    AreaMatchingReport* report = nullptr);

// The tracks of `points` with `matches` added; each match becomes a new
// keypoint of its image in `keypoints` (appended, so existing indices stay).
std::vector<FeatureTrack> AddAreaMatches(
    const std::vector<TriangulatedTrack>& points,
    const std::vector<AreaMatch>& matches,
    std::map<ImageId, std::vector<Keypoint>>* keypoints);

}  // namespace aat

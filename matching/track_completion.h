// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Track completion by reprojection (DESIGN.md section 5): multi-ray tie
// points from tracks that the pairwise matching left short.
//
// Pairwise matching links a feature into a track only through a verified
// pair whose global ratio test it passed; in repetitive texture (fields,
// trees, roofs) a similar keypoint anywhere in the other image rejects it,
// and a pair not in the pair list never links it. So a point seen in five
// images often ends up as several two- or three-ray tracks. Once the tracks
// are triangulated with the initial EOs, the search for a track's feature in
// another image is local: its projection is known to a few pixels.
//
// For every triangulated track and every image that sees its point (in
// front of the camera, inside the format) without observing it:
// 1. candidates: the keypoints within the search radius of the projection,
//    radius = max(min_search_radius_px, residual_factor * the track's RMS
//    reprojection error), at most max_search_radius_px;
// 2. the candidate with the smallest descriptor distance to the track's
//    descriptor (the mean of its observations' descriptors) must lie within
//    max_descriptor_angle_rad of it, and, when there is a second candidate,
//    pass Lowe's ratio test against it (max_ratio);
// 3. a free keypoint joins the track (when several tracks claim one keypoint,
//    the nearest in descriptor space gets it); a keypoint of another track
//    merges the two tracks (COLMAP's IncrementalTriangulator::MergeTracks
//    does the same), unless that would put two keypoints of one image into
//    the track.
// Each image is searched once, with only the points inside its footprint
// (its corner rays cut with the lowest and the highest point, found on a
// grid of the points), so the cost grows with the number of images times
// the points each sees, not with images times tracks; an image that looks
// above the points' heights (oblique) is searched for every point.
//
// The completed tracks are triangulated again by the caller
// (TriangulateTracks), whose reprojection test removes what does not fit,
// and the adjustment's data snooping removes what the test does not see.

#include "matching/area_matching.h"
#include "matching/feature_types.h"
#include "matching/tracks.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace aat {

struct TrackCompletionOptions {
  bool enabled = true;
  // Search radius around the projection, px: residual_factor times the
  // track's RMS reprojection error, within [min, max] (0 < min <= max).
  double min_search_radius_px = 3.0;
  double max_search_radius_px = 10.0;
  double residual_factor = 3.0;
  // Angle between the candidate's unit descriptor and the track's mean
  // descriptor, rad in (0, pi]; the pairwise search's limit
  // (MatchingOptions::max_descriptor_angle_rad).
  double max_descriptor_angle_rad = 0.7;
  // Lowe's ratio of the best to the second-best candidate within the
  // radius, (0, 1].
  double max_ratio = 0.8;
  // Merge two tracks when a track's projection finds a keypoint of the other.
  bool merge_tracks = true;
  // BuildTiePoints completes only when the initial EOs triangulated at least
  // this share of the tracks, [0, 1]: EOs that lose more (a block whose
  // initial orientation is itself doubtful) cannot say where a feature is.
  double min_triangulated_share = 0.8;
  // Then the images themselves are searched at the projections no keypoint
  // answered (area_matching.h).
  AreaMatchingOptions area;
  bool Check() const;
};

struct TrackCompletionReport {
  int num_tracks = 0;           // tracks given
  int num_searches = 0;         // (track, image) projections searched
  int num_added = 0;            // observations added
  int num_merged = 0;           // tracks merged into another
  int num_extended_tracks = 0;  // tracks returned longer than given
  double mean_length_before = 0.0;
  double mean_length_after = 0.0;
  std::string BriefReport() const;
};

// Descriptors (CV_8UC1, one row per keypoint) of an image; called once or
// twice per image, so a caller can read them from the database on demand.
using DescriptorSource = std::function<cv::Mat(ImageId)>;

// The tracks of `points`, completed. `images` are the images with their
// initial EO and keypoints (as for TriangulateTracks).
std::vector<FeatureTrack> CompleteTracks(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const DescriptorSource& descriptors,
    const TrackCompletionOptions& options,
    TrackCompletionReport* report = nullptr);

}  // namespace aat

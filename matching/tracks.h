// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Tie-point tracks (DESIGN.md section 5): verified pairwise matches linked
// into multi-image tracks by union-find (Moulon & Monasse 2012, "Unordered
// feature tracking made fast and easy", CVMP), and their initial object
// coordinates by multi-ray triangulation from the prior EO.
//
// Conflicts. A track must see each image at most once. With policy DROP, a
// plain union-find builds the components and every component holding two
// keypoints of one image is discarded. With SPLIT, the matches are applied
// in a fixed order (pairs by ascending (image_id1, image_id2), matches in
// stored order) and a union is refused when the two sets already contain a
// common image: the conflicting component falls apart into conflict-free
// tracks along the refused links.
//
// Triangulation. Each observation gives a ray from the prior projection
// centre C_i with unit direction d_i (mapping frame); the point minimising
// the sum of squared perpendicular distances to the rays solves
//   sum_i (I - d_i d_i^T) X = sum_i (I - d_i d_i^T) C_i
// (linear least squares over rays, e.g. Hartley & Zisserman, 2nd ed., 12.2
// in its midpoint form). Quality: reprojection error of every observation
// (pixels, through the full camera model) and the largest intersection angle
// between two rays. Observations above max_reprojection_error_px are removed
// worst first, re-triangulating, while two or more rays remain; a track is
// rejected if its largest angle stays below min_intersection_angle_deg or a
// point lies behind a camera.

#include "core/camera.h"
#include "core/scene.h"
#include "matching/feature_types.h"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace aat {

// One observation of a track: keypoint `point2d_index` of image `image_id`.
struct TrackElement {
  ImageId image_id = kInvalidImageId;
  uint32_t point2d_index = 0;
  bool operator<(const TrackElement& o) const {
    return image_id != o.image_id ? image_id < o.image_id
                                  : point2d_index < o.point2d_index;
  }
  bool operator==(const TrackElement& o) const {
    return image_id == o.image_id && point2d_index == o.point2d_index;
  }
};

// A multi-image tie point: elements sorted by (image_id, point2d_index).
struct FeatureTrack {
  std::vector<TrackElement> elements;
};

// Verified matches of one pair (indices into each image's keypoints).
struct PairMatches {
  ImageId image_id1 = kInvalidImageId;
  ImageId image_id2 = kInvalidImageId;
  std::vector<FeatureMatch> matches;
};

enum class TrackConflictPolicy { SPLIT, DROP };

struct TrackBuildingOptions {
  TrackConflictPolicy conflict_policy = TrackConflictPolicy::SPLIT;
  // Shortest track kept, >= 2.
  int min_track_length = 2;
  bool Check() const;
};

struct TrackBuildingReport {
  int num_matches = 0;             // matches given
  int num_tracks = 0;              // tracks returned
  int num_refused_links = 0;       // SPLIT: unions refused (conflicts)
  int num_conflicting_tracks = 0;  // DROP: components dropped
  int num_short_tracks = 0;        // components below min_track_length
  std::string BriefReport() const;
};

// Tracks sorted by their first element.
std::vector<FeatureTrack> BuildTracks(const std::vector<PairMatches>& pairs,
                                      const TrackBuildingOptions& options,
                                      TrackBuildingReport* report = nullptr);

struct TriangulationOptions {
  // Maximum reprojection error of an observation under the prior EO, px
  // (> 0). Prior EOs are off by their sigmas (and an uncalibrated
  // boresight), so this is loose by default.
  double max_reprojection_error_px = 10.0;
  // Minimum of the largest intersection angle of a track, deg, [0, 90).
  double min_intersection_angle_deg = 1.0;
  bool Check() const;
};

// A triangulated track.
struct TriangulatedTrack {
  FeatureTrack track;  // after removed observations
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  std::vector<double> reprojection_errors_px;  // per element
  double max_intersection_angle_deg = 0.0;
  double RmsErrorPx() const;
};

// Where each image is and what it saw.
struct TriangulationInput {
  const Camera* camera = nullptr;
  ExteriorOrientation eo;
  const std::vector<Keypoint>* keypoints = nullptr;
};

struct TriangulationReport {
  int num_tracks = 0;                 // tracks given
  int num_triangulated = 0;           // tracks returned
  int num_removed_observations = 0;   // by reprojection error
  int num_rejected_reprojection = 0;  // tracks lost to reprojection error
  int num_rejected_angle = 0;         // tracks below the angle
  int num_rejected_behind = 0;        // point behind a camera / degenerate
  int num_missing_image = 0;          // observation of an image not given
  std::string BriefReport() const;
};

// The unit direction, in the mapping frame, of the ray through `pixel`
// (distortion removed).
Eigen::Vector3d RayInMapping(const TriangulationInput& input,
                             const Eigen::Vector2d& pixel);
// The pixel of mapping-frame point `x`; nullopt when it is not in front of
// the camera.
std::optional<Eigen::Vector2d> PixelInImage(const TriangulationInput& input,
                                            const Eigen::Vector3d& x);

// Linear least-squares intersection of rays (centres, unit directions);
// false when the rays are (nearly) parallel.
bool IntersectRays(const std::vector<Eigen::Vector3d>& centers,
                   const std::vector<Eigen::Vector3d>& directions,
                   Eigen::Vector3d* point);

std::vector<TriangulatedTrack> TriangulateTracks(
    const std::vector<FeatureTrack>& tracks,
    const std::map<ImageId, TriangulationInput>& images,
    const TriangulationOptions& options,
    TriangulationReport* report = nullptr);

}  // namespace aat

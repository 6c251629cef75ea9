// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Two orientations of the same images compared after a spatial similarity
// (the reference fitted onto ours by the projection centres, Umeyama):
// centre RMS in our frame's units and rotation differences, the figures the
// real-folder tests and closing notes give against COLMAP's reconstruction
// (a reference, not truth).

#include "core/scene.h"
#include "io/colmap_model.h"
#include "orientation/datum.h"

#include <map>
#include <string>
#include <vector>

namespace aat {

struct ImageComparison {
  std::string name;
  double centre_error_m = 0.0;
  double rotation_error_gon = 0.0;
};

struct ModelComparison {
  std::string failure;  // empty on success
  int num_common = 0;
  Similarity reference_to_ours;
  double centre_rms_m = 0.0;
  double rotation_rms_gon = 0.0;
  double max_rotation_gon = 0.0;
  std::vector<ImageComparison> images;
  bool Success() const { return failure.empty(); }
  std::string BriefReport() const;
};

// Images matched by name; needs three or more common images that are not
// collinear.
ModelComparison CompareOrientations(
    const std::map<std::string, ExteriorOrientation>& ours,
    const std::map<std::string, ExteriorOrientation>& reference);

// Tie-point figures of a reconstruction in COLMAP's text format, computed
// the same way for aat's export and for COLMAP's model (issue 13, item 7):
// - points per image: triangulated observations per registered image;
// - mean track length: observations per point;
// - linked pairs: image pairs that share at least min_common_points points
//   (the block's connections after the adjustment, whatever matched them);
// - visible: the registered images in whose format a point lies (in front,
//   inside the image), by the model's own poses and cameras. The mean track
//   length depends on where the points are (a block's ends are seen by two
//   images, its strip overlaps by six); the share of the visible images that
//   observe a point (observed_share) does not;
// - the mean track length of the points with three or more rays: COLMAP's
//   mapper does not triangulate two-view tracks (Mapper.
//   tri_ignore_two_view_tracks, on by default), aat keeps them, so this is
//   the figure comparable with COLMAP's mean track length.
struct TiePointStatistics {
  int num_images = 0;
  int num_points = 0;
  double points_per_image = 0.0;
  double mean_track_length = 0.0;
  int num_points_3plus = 0;
  double mean_track_length_3plus = 0.0;
  int num_linked_pairs = 0;
  double mean_visible = 0.0;
  double observed_share = 0.0;
  // Points by their number of visible images k (index k) and their mean
  // track length.
  std::vector<int> points_by_visible;
  std::vector<double> track_length_by_visible;
  std::string BriefReport() const;
};

TiePointStatistics ComputeTiePointStatistics(const ColmapTextModel& model,
                                             int min_common_points = 15);

}  // namespace aat

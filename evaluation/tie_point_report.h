// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Tie-point quality of an oriented block (issue 17, DESIGN.md section 5):
// what a user without ground truth needs to judge the tie points, from the
// project's tie measurements and an adjustment's tie points and orientation.
//   - per image: points, points per region of a 3 x 3 grid (the von Gruber
//     positions and their neighbours), residual RMS;
//   - rays per point and the largest intersection angle of each point;
//   - links: the image pairs that share tie points, with their number; a
//     pair of neighbours in a strip and a pair of strips that share fewer
//     than min_link_points are weak links, images with too few points or
//     covered regions weak images.

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"
#include "core/statistics.h"
#include "evaluation/plausibility.h"
#include "evaluation/sensor_orientation_evaluation.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace aat {

struct TiePointReportOptions {
  int grid = 3;  // regions per image side
  // A weak image: fewer tie rays, or rays in fewer regions of the 3 x 3
  // grid; the thresholds of the plausibility check weak_image
  // (evaluation/plausibility.h), which also counts control points' rays.
  int min_image_points = PlausibilityOptions().min_image_points;
  int min_covered_regions = PlausibilityOptions().min_grid_cells;
  int min_link_points = 10;  // fewer shared points: a weak link
  int residual_grid = 5;     // regions per side of the residual grid
};

struct ImageTiePoints {
  ImageId image_id = kInvalidImageId;
  std::string name;
  StripId strip_id = kInvalidStripId;
  int num_points = 0;
  // grid x grid counts, rows from the top of the image, row-major.
  std::vector<int> points_per_region;
  int num_covered_regions = 0;
  // RMS of the image residuals (measured minus projected) of its tie
  // points, um; per coordinate, over both coordinates.
  double residual_rms_um = 0.0;
  bool weak = false;
};

// Two images that share tie points.
struct TiePointLink {
  ImageId image_a = kInvalidImageId, image_b = kInvalidImageId;  // a < b
  int num_points = 0;
  bool same_strip = false;
  bool weak = false;  // neighbours in a strip with < min_link_points
};

// The tie points two strips share.
struct StripLink {
  StripId strip_a = kInvalidStripId, strip_b = kInvalidStripId;  // a < b
  int num_points = 0;
  bool weak = false;  // overlapping strips with < min_link_points
};

// The mean image residual (measured minus projected) of the tie
// measurements in one region of the image format, um.
struct RegionResidual {
  int count = 0;
  Eigen::Vector2d mean_um = Eigen::Vector2d::Zero();
};

struct TiePointReport {
  int grid = 3;
  int num_points = 0;                  // adjusted tie points with >= 2 rays
  std::vector<ImageTiePoints> images;  // in the project's order
  std::map<int, int> rays_histogram;   // rays -> points
  AngleHistogram angles;               // of the largest intersection angle
  std::vector<TiePointLink> links;
  std::vector<StripLink> strip_links;
  // Over all images, on a residual_grid x residual_grid grid of the format
  // (rows from the top, row-major): a systematic pattern reveals
  // unmodelled distortion.
  int residual_grid = 5;
  std::vector<RegionResidual> residuals_by_region;
  std::vector<std::string> warnings;  // the weak images and links, named
};

// The report of the tie points of `result` (AdjustedPointKind::TIE) seen by
// the images of `block` (EO and cameras of the adjustment), with the
// observations the adjustment used: measurements of points or images the
// adjustment does not have, and those `summary` rejected as blunders, are
// left out (so the counts are those of the COLMAP export). Neighbours in a
// strip: consecutive images of the strip in the project's order.
// Neighbouring strips: strips with overlapping image footprints on the
// ground (the median height of the tie points; evaluation/footprints.h),
// whatever their ids.
TiePointReport ComputeTiePointReport(const Project& project,
                                     const OrientedBlock& block,
                                     const BundleAdjustmentSummary& summary,
                                     const BundleAdjustmentResult& result,
                                     const TiePointReportOptions& options = {});

}  // namespace aat

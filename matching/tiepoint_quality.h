// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Tie-point quality (DESIGN.md section 5, issue 6 item 6): what
// tiepoints.json and the report's tie-point section show.
//   - points per image and per region of a 3 x 3 grid of the image (the von
//     Gruber positions); regions with none are listed;
//   - histogram of rays per point, and the reprojection RMS (px, under the
//     prior EO) by ray count;
//   - intersection angles: histogram of each point's largest angle, deg;
//   - the filter funnel: how many candidates each filter removed, and its
//     share of what reached it (ratio test, mutual check, band of the prior
//     epipolar geometry, geometric verification, track conflicts, reprojection
//     error, intersection angle).

#include "core/statistics.h"
#include "matching/database.h"
#include "matching/tracks.h"

#include <map>
#include <string>
#include <vector>

namespace aat {

// Aggregated counts of the filters of a run.
struct FilterFunnel {
  int64_t num_pairs = 0;
  int64_t num_pairs_verified = 0;
  int64_t num_queries = 0;       // features of the first images, summed
  int64_t num_no_candidate = 0;  // nothing inside the prior band
  int64_t num_ratio_rejected = 0;
  int64_t num_mutual_rejected = 0;
  int64_t num_putative = 0;
  int64_t num_verified = 0;  // inliers of verified pairs
  TrackBuildingReport tracks;
  TriangulationReport triangulation;
  void Add(const PairMatchStats& stats);
};

struct ImageTiePointStats {
  std::string name;
  int num_points = 0;
  std::vector<int> points_per_region;  // grid_rows * grid_cols, row-major
  int NumCoveredRegions() const;
};

struct TiePointQuality {
  int grid_cols = 3, grid_rows = 3;
  int num_points = 0;
  std::map<ImageId, ImageTiePointStats> images;
  std::map<int, int> rays_histogram;     // rays -> points
  std::map<int, double> rms_by_rays_px;  // rays -> RMS reprojection
  // Largest intersection angle per point (core/statistics.h).
  AngleHistogram angles;
  FilterFunnel funnel;

  std::string ToJson() const;
  std::string BriefReport() const;
};

// Statistics of the triangulated tracks. `images` as given to
// TriangulateTracks (cameras give the image size); `names` optional.
TiePointQuality ComputeTiePointQuality(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const std::map<ImageId, std::string>& names,
    const FilterFunnel& funnel,
    int grid_cols = 3,
    int grid_rows = 3);

}  // namespace aat

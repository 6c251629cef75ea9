// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The tracks stage again, with the adjusted orientation (`aat run`).
//
// The tracks stage predicts where a tie point lies in the images that see
// it without observing it from the initial orientation: the point
// intersected with the prior EOs, projected with them. Where the priors
// carry an error that changes between the images of a point (an unknown
// boresight misalignment acts with opposite signs in strips flown in
// opposite directions; a GNSS shift moves the strips apart), the prediction
// into a neighbouring strip misses the point by more than the completion's
// search radius and the area matching finds nothing there (the rendered
// block: 11,411 of 30,463 projections). After the integrated adjustment the
// orientation is known to a fraction of a pixel; where it moved enough
// predictions beyond their search radius, `aat run` builds the tie points
// again from the same verified matches with the adjusted EOs and cameras
// and adjusts again.
//
// The decision compares, for a sample of the adjusted tie points and every
// adjusted image that sees the point (inside its format) without observing
// it, the prediction of the tracks stage (its point, tiepoints_object.csv,
// projected with the prior EO and the a-priori camera;
// io/tie_measurements_io.h reads it) with the adjusted
// projection (adjusted point, EO and camera). A prediction farther off
// than its point's search radius (AreaMatchingOptions: residual_factor x
// the point's RMS within [min, max] px) has been searched in the wrong
// place.
//
// Not for rolling-shutter cameras: the tracks stage intersects with the
// frame model, with which the adjusted EO (the pose of the reference row)
// predicts no better than the prior (garfield_sequoia: the second pass
// intersected 44 % of the tracks instead of 65 %). And the second tie points
// are used only when they have at least as many observations as the first.

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"
#include "io/tie_measurements_io.h"
#include "matching/area_matching.h"

#include <map>
#include <string>
#include <vector>

namespace aat {

struct RetrackOptions {
  bool enabled = true;
  // Build the tie points again when at least this share of the sampled
  // predictions were off by more than their search radius, (0, 1]. The
  // default: when most were, i.e. the median prediction missed (measured:
  // the rendered block 82 %, median offset 12.8 px; boruszyn_kap_gcp 22 %,
  // 1.3 px, where a second pass added 1 % of observations for 30 s;
  // brighton_beach 0.9 %, 0.6 px).
  double min_missed_share = 0.5;
  // Tie points sampled for the decision (evenly), >= 1.
  int max_sampled_points = 3000;
  bool Check() const;
};

struct RetrackDecision {
  int num_points = 0;       // tie points sampled
  int num_projections = 0;  // (point, image) predictions compared
  int num_missed = 0;       // off by more than the point's search radius
  double median_offset_px = 0.0;
  bool retrack = false;
  // Why not, when that is not the share: "" or a sentence.
  std::string not_applicable;
  double MissedShare() const {
    return num_projections > 0
               ? static_cast<double>(num_missed) / num_projections
               : 0.0;
  }
  std::string BriefReport() const;
};

// `prior_eos` and project.cameras: the orientation the tracks stage used;
// `ties`: the tie measurements of the adjustment, `tie_names[id - 1]` the
// label of tie point id in `stage_points`; `result`: the adjustment.
RetrackDecision DecideRetrack(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& prior_eos,
    const std::map<std::string, TracksStagePoint>& stage_points,
    const std::vector<ImageMeasurement>& ties,
    const std::vector<std::string>& tie_names,
    const BundleAdjustmentResult& result,
    const AreaMatchingOptions& area,
    const RetrackOptions& options);

}  // namespace aat

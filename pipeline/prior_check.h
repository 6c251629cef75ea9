// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Consumer-grade GNSS/IMU priors in `aat run` (pipeline/run_pipeline.cc): a
// drone's metadata is off by metres and degrees, and sometimes grossly (a
// strip flown backwards). Two adaptations of the matching stages:
//  - gross heading errors are found from the image geometry and corrected
//    (matching/heading_check.h), the attitude observation of such an image
//    being dropped as a blunder;
//  - the reprojection limit of the tie points triangulated from the prior
//    EOs follows the priors' uncertainty (matching/matcher.h PriorBandPx).

#include "core/scene.h"
#include "matching/database.h"
#include "matching/heading_check.h"
#include "matching/matcher.h"
#include "matching/tracks.h"

#include <iosfwd>
#include <map>

namespace aat {

// Checks the prior headings against the verified pairs of the workspace
// database. Each image with a gross heading error gets its prior EO rotated
// by the correction and its attitude observation dropped from `project`
// (has_attitude = false: the adjustment starts it from the corrected prior
// instead); the report goes to `log` when an image was checked. Returns the
// number of images corrected.
int CorrectPriorHeadings(const Database& db,
                         Project* project,
                         std::map<ImageId, ExteriorOrientation>* prior_eos,
                         std::ostream& log,
                         const HeadingCheckOptions& options = {});

// `options` with max_reprojection_error_px raised to the prior band of the
// project's cameras at their mean distance above `terrain_height_m` (a tie
// point intersected from prior EOs is off by about that much; the matches
// themselves were verified by the essential matrix already).
TriangulationOptions TriangulationForPriors(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& prior_eos,
    double terrain_height_m,
    const MatchingOptions& matching,
    const TriangulationOptions& options);

}  // namespace aat

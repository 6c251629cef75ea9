// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The terrain height from the imagery (issue 13, item 4), for a project that
// knows of none (KnownTerrainHeight, core/scene.h: no ground points, no
// take-off height) and no --terrain-height. Pair selection (footprints) and the guided
// matching band need it before any tie point exists, and a silent 0 m puts
// the footprints of a block flown over 300 m high ground three times too
// large and the guided band's segment beside the ground.
//
// A few probe pairs (up to max_pairs images spread over the block, each with
// the next image in project order) are matched without guidance and
// verified (matcher.h: exhaustive search, essential matrix). Each verified
// pair's relative orientation (R, t of unit length) is scaled by the GNSS
// baseline length, its inliers are intersected in the first camera's frame
// and taken to the mapping frame by the first image's prior position and
// attitude. The terrain height is the median Z of all these points. The
// height depends on the attitude only through the cosine of its error, so
// consumer-grade attitudes (degrees) suffice; the GNSS baseline sets the
// scale.

#include "core/scene.h"
#include "matching/database.h"
#include "matching/matcher.h"

#include <map>
#include <string>

namespace aat {

struct TerrainProbe {
  bool success = false;
  double height_m = 0.0;  // median Z of the probe points, mapping frame
  int num_pairs = 0;      // probe pairs matched
  int num_verified = 0;   // of them verified
  int num_points = 0;     // intersected points in front of both cameras
  std::string BriefReport() const;
};

// Probe pairs among the images with a prior EO in `eos`, features from
// `database`; matched with `options` (guidance off).
TerrainProbe ProbeTerrainHeight(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& eos,
    const Database& database,
    const MatchingOptions& options,
    int max_pairs = 4);

}  // namespace aat

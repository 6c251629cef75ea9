// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Image footprints on the ground: for the report's maps, the GeoPackage and
// the neighbourhood of strips in the tie-point report.

#include "adjustment/bundle_adjuster.h"
#include "core/camera.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <array>

namespace aat {

// The four ground corners (mapping frame) of the image footprint of `eo`
// on the horizontal plane Z = `ground_z`: image corners top left, top right,
// bottom right, bottom left.
std::array<Eigen::Vector3d, 4> FootprintOnPlane(const ExteriorOrientation& eo,
                                                const Camera& camera,
                                                double ground_z);

// The ground height the footprints are drawn on: the median height of the
// adjusted tie points of `result` when it has any, else the terrain height
// the project knows of (KnownTerrainHeight), else 0.
double FootprintGroundHeight(const Project& project,
                             const BundleAdjustmentResult* result);

// True if the convex quadrilaterals `a` and `b` (their X, Y; corners in
// order around each) overlap with a positive area (separating axes).
bool FootprintsOverlap(const std::array<Eigen::Vector3d, 4>& a,
                       const std::array<Eigen::Vector3d, 4>& b);

}  // namespace aat

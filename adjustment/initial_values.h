// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Initial values of the adjustment (internal; adjustment_state.h): the datum
// check, the boresight-yaw search, initial EOs (direct georeferencing or the
// caller's) and object points by forward intersection.

#include "adjustment/adjustment_state.h"

#include <string>
#include <vector>

namespace aat {
namespace internal {

// GNSS positions of at least two images or at least three GCPs.
bool HasDatum(const AdjustmentState& state);

// Degeneracies of the configuration before solving: a GNSS shift free
// without control points, a time offset free without velocities.
void CheckSeparability(AdjustmentState* state);

// The parts of the block that no tie or control point connects (images
// linked by the points they share). More than one part is a warning naming
// each part's images: their relative orientation rests on GNSS/IMU alone. A
// part without a datum of its own (no image held, no image with GNSS and
// IMU, fewer than two with GNSS, fewer than three GCPs) is a degeneracy.
// Returns the number of parts.
int CheckConnectivity(AdjustmentState* state);

// The rotation of the whole block about the line of its datum points when
// no attitude fixes it: without IMU observations and held images, the GNSS
// positions and control points must not lie on a line. Their spread across
// the best-fitting line gives the rotation's sigma about it, roughly
// sigma_position / (spread * sqrt(n)); above kMaxDatumRotationSigmaRad it
// is a degeneracy naming the line, the spread and that sigma.
constexpr double kMaxDatumRotationSigmaRad = 0.01;
void CheckDatumGeometry(AdjustmentState* state);

// Direct georeferencing of `image` with `calibration`.
ExteriorOrientation InitialOrientation(const AdjustmentState& state,
                                       const ImageBlock& image,
                                       const SystemCalibration& calibration);

// Every image's center and rotation blocks: its initial orientation, else
// direct georeferencing with the a-priori calibration.
void InitializeOrientations(AdjustmentState* state);

// Median RMS (mm) of the forward intersections of sample points with the
// EOs of direct georeferencing under `body_from_camera`;
// `sample_observations[i]`: the image observations of sample point i.
double ScoreMounting(const AdjustmentState& state,
                     const Eigen::Matrix3d& body_from_camera,
                     const std::vector<std::vector<int>>& sample_observations);

// Searches the boresight yaw over the full circle (options.
// boresight_search_step_rad, then ten times finer) and moves the a-priori
// mounting where the median intersection residual halves.
void SearchBoresightYaw(AdjustmentState* state);

// Deactivates points with too few active rays; after a rejection stage
// (non-empty `stage`) the last ray of such a tie point is listed as removed.
void UpdatePointActivity(AdjustmentState* state, const std::string& stage = "");

// Tie (and check-as-tie) points by multi-ray forward intersection with the
// initial EOs and a-priori cameras; points that do not intersect are
// dropped. GCPs keep their coordinates.
void InitializePoints(AdjustmentState* state);

// Forward intersection of the check points with the current parameters
// held (CheckPointBlock::xyz, intersected).
void IntersectCheckPoints(AdjustmentState* state);

}  // namespace internal
}  // namespace aat

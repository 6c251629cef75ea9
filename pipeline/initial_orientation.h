// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The run's initial orientation from the images (issue 13 item 5): the
// verified matches of the workspace database oriented by incremental
// structure from motion (orientation/image_orientation.h), then put into the
// mapping frame by a similarity transform (orientation/datum.h):
//   1. to the GNSS antenna positions of the registered images, when three or
//      more have one and they are not collinear; on one flight line with
//      attitudes, the rotation from the direct-georeferencing attitudes;
//   2. else to the control points intersected in the model (two or more
//      rays each, three or more points; check points never);
//   3. else the block has no datum: an error that says so.
// The result replaces the initial EO of the registered images (never an
// observation: the GNSS/IMU observations stay as read), and the camera
// constant and k1, k2 of nominal cameras (made from EXIF, Camera::nominal)
// become the ones the images determined. Certificate cameras are held.
//
// When. kAuto orients from the images when an image lacks a position or an
// attitude, or when the project's attitude sigma is that of consumer
// metadata (at least kConsumerAttitudeSigmaDeg): direct georeferencing with
// such priors is degrees off, which neither the tie-point triangulation nor
// the adjustment's convergence tolerates on oblique or crabbed blocks.

#include "core/scene.h"
#include "orientation/image_orientation.h"
#include "pipeline/colmap_mapper.h"

#include <iosfwd>
#include <map>
#include <optional>
#include <set>
#include <string>

namespace aat {

class Database;

enum class InitialOrientationMode { kAuto, kGnssImu, kImages };

// "auto", "gnss-imu", "images"; throws std::invalid_argument otherwise.
InitialOrientationMode ParseInitialOrientationMode(const std::string& text);

// Attitude sigma from which kAuto treats the priors as consumer grade, deg.
constexpr double kConsumerAttitudeSigmaDeg = 0.5;

// True when the project's attitude sigma is at least
// kConsumerAttitudeSigmaDeg: priors whose sigmas are guesses (consumer
// metadata), whose variance components the adjustment estimates.
bool HasConsumerGradePriors(const Project& project);

bool UsesImageOrientation(
    InitialOrientationMode mode,
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& prior_eos);

struct InitialOrientationOutcome {
  ImageOrientationResult model;
  std::string datum;  // "GNSS", "GNSS and attitudes", "control points"
  double datum_rms_m = 0.0;
  int num_datum_points = 0;
  // Median height (mapping Z) of the model points after the datum, m.
  double terrain_height_m = 0.0;
};

// What OrientFromImages sets, kept by `aat run` for a resume: the EOs, the
// nominal cameras' c, k1, k2 and the terrain height, each number with 17
// significant digits (read back to the bit). Lines:
//   terrain_height_m H
//   camera ID C_MM K1 K2
//   eo IMAGE_ID X Y Z R00 R01 R02 R10 R11 R12 R20 R21 R22
std::string FormatImageOrientationState(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& eos,
    double terrain_height_m);
// Applies a file written from FormatImageOrientationState to `project`'s
// cameras and `eos`; returns the terrain height. Throws InputError naming
// the file and line (nothing applied) on a line it cannot read or an image
// or camera the project does not have.
double ApplyImageOrientationState(const std::string& path,
                                  Project* project,
                                  std::map<ImageId, ExteriorOrientation>* eos);

// The second route (pipeline/colmap_mapper.h): COLMAP's mapper on the same
// matches. kFallback runs it when the run's own structure from motion leaves
// images unregistered and keeps the model registering more images (on a
// tie, the run's own); kAlways runs it and keeps it unless it registers
// fewer; kNever does not run it.
enum class ColmapRouteUse { kNever, kFallback, kAlways };

// "never", "fallback", "always"; throws std::invalid_argument otherwise.
ColmapRouteUse ParseColmapRouteUse(const std::string& text);

struct ColmapRoute {
  ColmapRouteUse use = ColmapRouteUse::kFallback;
  ColmapMapperOptions mapper;
  std::string work_dir;   // the mapper's folder (replaced on each run)
  std::string image_dir;  // the project's images
};

// Orients the project's images from the verified matches of `database` and
// sets `*eos` (registered images) and the nominal cameras of `*project`.
// `control` is the run's control-point selection (ControlPointSelection);
// only CONTROL points it selects give a datum. Throws std::runtime_error
// when the images cannot be oriented or the block has no datum.
InitialOrientationOutcome OrientFromImages(
    const Database& database,
    const std::optional<std::set<std::string>>& control,
    const ImageOrientationOptions& options,
    Project* project,
    std::map<ImageId, ExteriorOrientation>* eos,
    std::ostream& log,
    const ColmapRoute& colmap_route = ColmapRoute{
        ColmapRouteUse::kNever, {}, "", ""});

}  // namespace aat

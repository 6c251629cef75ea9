// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// COLMAP 3.8's incremental mapper as a second route to the initial
// orientation from the images (issue 13 item 5: "running its mapper on our
// COLMAP-schema database is an acceptable route"). The run's own structure
// from motion (orientation/image_orientation.h) goes first; where it leaves
// images unregistered, pipeline/initial_orientation.h runs this one on the
// same verified matches and keeps the model that registers more images.
// Either way the result is only the initial value of aat's integrated
// adjustment.
//
// What it does:
//   1. copies the workspace database into `work_dir` (the workspace's own
//      database is never written) and writes the project's cameras into the
//      copy (FULL_OPENCV when k3 != 0, io/colmap_model.h), so COLMAP sees the
//      same camera as the adjustment;
//   2. `colmap mapper` with the cameras held (a factory calibration or a
//      certificate) or only the distortion refined (a camera known from its
//      EXIF focal length), on the database's verified matches
//      (two_view_geometries);
//   3. `colmap model_converter --output_type TXT` of every model COLMAP
//      made; the one with the most registered images is read back
//      (io/colmap_model.h) into the model frame of
//      ImageOrientationResult.
// COLMAP's console output goes to work_dir/colmap.log.

#include "core/scene.h"
#include "orientation/image_orientation.h"

#include <optional>
#include <string>

namespace aat {

struct ColmapMapperOptions {
  // The COLMAP executable: a path, or a name looked up in PATH.
  std::string executable = "colmap";
  // Refine the focal length too (only for cameras known from EXIF alone,
  // and only when no GNSS positions give the scale; see
  // ImageOrientationOptions::refine_camera_constant).
  bool refine_focal_length = false;
  int num_threads = 2;
};

// The full path of `executable` (as given when it contains a '/', else
// found in PATH), or "" when there is none.
std::string FindExecutable(const std::string& executable);

// Runs the mapper on a copy of the database at `database_path` for the
// images of `project` (found in `image_dir`). Returns std::nullopt with
// `*why` set when COLMAP is absent, fails, or registers no model.
std::optional<ImageOrientationResult> OrientWithColmapMapper(
    const std::string& database_path,
    const std::string& image_dir,
    const std::string& work_dir,
    const Project& project,
    const ColmapMapperOptions& options,
    std::string* why);

}  // namespace aat

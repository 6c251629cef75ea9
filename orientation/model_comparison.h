// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Two orientations of the same images compared after a spatial similarity
// (the reference fitted onto ours by the projection centres, Umeyama):
// centre RMS in our frame's units and rotation differences, the figures the
// real-folder tests and closing notes give against COLMAP's reconstruction
// (a reference, not truth).

#include <map>
#include <string>
#include <vector>

#include "core/scene.h"
#include "orientation/datum.h"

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

}  // namespace aat

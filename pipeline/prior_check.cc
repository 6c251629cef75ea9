// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/prior_check.h"

#include <algorithm>
#include <ostream>

namespace aat {

int CorrectPriorHeadings(const Database& db,
                         Project* project,
                         std::map<ImageId, ExteriorOrientation>* prior_eos,
                         std::ostream& log,
                         const HeadingCheckOptions& options) {
  std::vector<VerifiedPair> pairs;
  for (const auto& [id1, id2] : db.ReadTwoViewGeometryPairs()) {
    const std::optional<TwoViewGeometry> g = db.ReadTwoViewGeometry(id1, id2);
    if (!g || g->inlier_matches.empty()) continue;
    pairs.push_back({id1,
                     id2,
                     g->qvec,
                     g->tvec,
                     static_cast<int>(g->inlier_matches.size())});
  }
  const HeadingCheckReport report =
      CheckPriorHeadings(*prior_eos, pairs, options);
  if (report.num_images_checked == 0) return 0;
  log << report.BriefReport(*project) << std::endl;
  for (const HeadingCheck& check : report.images) {
    if (check.correction_rad == 0.0) continue;
    ExteriorOrientation& eo = prior_eos->at(check.image_id);
    eo = RotateAboutVertical(eo, check.correction_rad);
    project->images.at(check.image_id - 1).gnss_imu.has_attitude = false;
  }
  return report.NumCorrected();
}

TriangulationOptions TriangulationForPriors(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& prior_eos,
    double terrain_height_m,
    const MatchingOptions& matching,
    const TriangulationOptions& options) {
  TriangulationOptions out = options;
  if (prior_eos.empty()) return out;
  double distance_m = 0.0;
  for (const auto& [id, eo] : prior_eos) {
    distance_m += (eo.center_in_mapping.z() - terrain_height_m) /
                  static_cast<double>(prior_eos.size());
  }
  distance_m = std::max(1.0, distance_m);
  for (const auto& [id, camera] : project.cameras) {
    const double focal_px = camera.camera_constant_mm / camera.pixel_pitch_mm;
    out.max_reprojection_error_px =
        std::max(out.max_reprojection_error_px,
                 PriorBandPx(focal_px, distance_m, matching));
  }
  return out;
}

}  // namespace aat

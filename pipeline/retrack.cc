// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/retrack.h"

#include "core/logging.h"
#include "io/csv.h"
#include "matching/tracks.h"

#include <algorithm>
#include <set>
#include <sstream>

namespace aat {

bool RetrackOptions::Check() const {
  if (!(min_missed_share > 0.0 && min_missed_share <= 1.0)) {
    LOG(ERROR) << "RetrackOptions: min_missed_share must be in (0, 1]";
    return false;
  }
  if (max_sampled_points < 1) {
    LOG(ERROR) << "RetrackOptions: max_sampled_points must be >= 1";
    return false;
  }
  return true;
}

std::string RetrackDecision::BriefReport() const {
  if (!not_applicable.empty()) return not_applicable;
  std::ostringstream s;
  s << num_missed << " of " << num_projections
    << " predictions of the tracks stage into images that see a point "
       "without observing it were off by more than their search radius ("
    << FormatFixed(100.0 * MissedShare(), 1) << " %, median offset "
    << FormatFixed(median_offset_px, 2) << " px, " << num_points
    << " points sampled)";
  return s.str();
}

RetrackDecision DecideRetrack(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& prior_eos,
    const std::map<std::string, TracksStagePoint>& stage_points,
    const std::vector<ImageMeasurement>& ties,
    const std::vector<std::string>& tie_names,
    const BundleAdjustmentResult& result,
    const AreaMatchingOptions& area,
    const RetrackOptions& options) {
  THROW_CHECK(options.Check());
  RetrackDecision decision;
  for (const auto& [id, camera] : project.cameras) {
    if (camera.rolling_shutter_readout_s > 0.0) {
      decision.not_applicable =
          "not for a rolling-shutter camera (the tracks stage intersects "
          "with the frame model)";
      return decision;
    }
  }
  std::map<PointId, std::set<ImageId>> observed;
  for (const ImageMeasurement& m : ties)
    observed[m.point_id].insert(m.image_id);
  // Both orientations of every adjusted image with a prior.
  struct Views {
    ImageId image_id;
    TriangulationInput prior, adjusted;
  };
  std::vector<Views> views;
  for (const AdjustedImage& image : result.images) {
    const auto prior = prior_eos.find(image.image_id);
    if (prior == prior_eos.end()) continue;
    const CameraId camera_id = project.images.at(image.image_id - 1).camera_id;
    const auto adjusted_camera = result.cameras.find(camera_id);
    Views v;
    v.image_id = image.image_id;
    v.prior.camera = &project.cameras.at(camera_id);
    v.prior.eo = prior->second;
    v.adjusted.camera = adjusted_camera != result.cameras.end()
                            ? &adjusted_camera->second
                            : v.prior.camera;
    v.adjusted.eo = image.eo;
    views.push_back(v);
  }
  std::vector<const AdjustedPoint*> candidates;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind != AdjustedPointKind::TIE || p.point_id < 1 ||
        p.point_id > tie_names.size()) {
      continue;
    }
    candidates.push_back(&p);
  }
  const size_t step = std::max<size_t>(
      1, candidates.size() / static_cast<size_t>(options.max_sampled_points));
  std::vector<double> offsets;
  for (size_t i = 0; i < candidates.size(); i += step) {
    const AdjustedPoint& p = *candidates[i];
    const auto stage = stage_points.find(tie_names[p.point_id - 1]);
    if (stage == stage_points.end()) continue;
    const double radius =
        std::clamp(area.residual_factor * stage->second.rms_px,
                   area.min_search_radius_px,
                   area.max_search_radius_px);
    const std::set<ImageId>& seen_by = observed[p.point_id];
    ++decision.num_points;
    for (const Views& v : views) {
      if (seen_by.count(v.image_id) > 0) continue;
      const auto adjusted = PixelInImage(v.adjusted, p.position_in_mapping);
      const Camera& camera = *v.adjusted.camera;
      if (!adjusted || adjusted->x() < 0.0 || adjusted->y() < 0.0 ||
          adjusted->x() > camera.width_px - 1.0 ||
          adjusted->y() > camera.height_px - 1.0) {
        continue;
      }
      const auto predicted =
          PixelInImage(v.prior, stage->second.position_in_mapping);
      const double offset = predicted ? (*predicted - *adjusted).norm()
                                      : std::numeric_limits<double>::infinity();
      ++decision.num_projections;
      if (offset > radius) ++decision.num_missed;
      offsets.push_back(offset);
    }
  }
  if (!offsets.empty()) {
    std::nth_element(
        offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
    decision.median_offset_px = offsets[offsets.size() / 2];
  }
  decision.retrack = options.enabled && decision.num_projections > 0 &&
                     decision.MissedShare() >= options.min_missed_share;
  return decision;
}

}  // namespace aat

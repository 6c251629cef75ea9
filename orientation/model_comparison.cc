// SPDX-License-Identifier: BSD-3-Clause
#include "orientation/model_comparison.h"

#include "core/units.h"

#include <Eigen/Geometry>

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

namespace aat {

std::string ModelComparison::BriefReport() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  if (!Success()) return "comparison failed: " + failure;
  s << std::fixed << std::setprecision(3) << num_common
    << " common images: centres RMS " << centre_rms_m << " m, rotations RMS "
    << std::setprecision(4) << rotation_rms_gon << " gon (largest "
    << max_rotation_gon << " gon), scale reference->ours "
    << std::setprecision(6) << reference_to_ours.scale;
  return s.str();
}

ModelComparison CompareOrientations(
    const std::map<std::string, ExteriorOrientation>& ours,
    const std::map<std::string, ExteriorOrientation>& reference) {
  ModelComparison out;
  std::vector<Eigen::Vector3d> from, to;
  std::vector<std::string> names;
  for (const auto& [name, eo] : reference) {
    const auto it = ours.find(name);
    if (it == ours.end()) continue;
    from.push_back(eo.center_in_mapping);
    to.push_back(it->second.center_in_mapping);
    names.push_back(name);
  }
  out.num_common = static_cast<int>(names.size());
  SimilarityFitOptions options;
  options.max_residual_m = std::numeric_limits<double>::infinity();
  const SimilarityFit fit = FitSimilarity(from, to, options);
  if (!fit.Success()) {
    out.failure = fit.failure;
    return out;
  }
  out.reference_to_ours = fit.transform;
  out.centre_rms_m = fit.rms_m;
  double sum_sq = 0.0;
  for (size_t i = 0; i < names.size(); ++i) {
    ImageComparison image;
    image.name = names[i];
    image.centre_error_m = fit.residual_m[i];
    const Eigen::Matrix3d r =
        fit.transform.rotation * reference.at(names[i]).mapping_from_camera;
    image.rotation_error_gon = RadToGon(
        Eigen::AngleAxisd(r.transpose() * ours.at(names[i]).mapping_from_camera)
            .angle());
    sum_sq += image.rotation_error_gon * image.rotation_error_gon;
    out.max_rotation_gon =
        std::max(out.max_rotation_gon, image.rotation_error_gon);
    out.images.push_back(image);
  }
  out.rotation_rms_gon = std::sqrt(sum_sq / names.size());
  return out;
}

std::string TiePointStatistics::BriefReport() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(1) << num_points << " points in "
    << num_images << " images, " << points_per_image
    << " per image, mean track length " << std::setprecision(3)
    << mean_track_length << " (" << mean_track_length_3plus << " over the "
    << num_points_3plus << " points of 3+ rays), " << num_linked_pairs
    << " linked pairs, mean visible " << mean_visible << ", observed "
    << std::setprecision(1) << 100.0 * observed_share << " % of visible";
  return s.str();
}

TiePointStatistics ComputeTiePointStatistics(const ColmapTextModel& model,
                                             int min_common_points) {
  TiePointStatistics out;
  out.num_images = static_cast<int>(model.images.size());
  out.num_points = static_cast<int>(model.points.size());
  struct View {
    Camera camera;
    ExteriorOrientation eo;
  };
  std::map<ImageId, View> views;
  for (const auto& [id, image] : model.images) {
    const auto camera = model.cameras.find(image.camera_id);
    if (camera == model.cameras.end()) continue;
    // The pixel pitch is arbitrary here: only pixels are compared.
    views[id] = {FromColmapCamera(camera->second, 0.001),
                 FromColmapPose(image.qvec_wxyz, image.tvec)};
  }
  std::map<std::pair<ImageId, ImageId>, int> common;
  size_t observations = 0, visible = 0, observations_3plus = 0;
  std::vector<size_t> track_sum;
  for (const auto& [id, point] : model.points) {
    std::set<ImageId> seen;
    for (const auto& [image_id, index] : point.track) seen.insert(image_id);
    observations += point.track.size();
    if (point.track.size() >= 3) {
      ++out.num_points_3plus;
      observations_3plus += point.track.size();
    }
    for (auto a = seen.begin(); a != seen.end(); ++a) {
      for (auto b = std::next(a); b != seen.end(); ++b) ++common[{*a, *b}];
    }
    size_t k = 0;
    for (const auto& [image_id, view] : views) {
      Eigen::Vector2d xy_mm;
      if (!view.camera.Project(view.eo.CameraFromMapping(point.position),
                               &xy_mm)) {
        continue;
      }
      const Eigen::Vector2d pixel = view.camera.PixelFromImage(xy_mm);
      k += pixel.x() >= -0.5 && pixel.y() >= -0.5 &&
           pixel.x() <= view.camera.width_px - 0.5 &&
           pixel.y() <= view.camera.height_px - 0.5;
    }
    // An observing image always counts (a point at the format's edge).
    k = std::max(k, seen.size());
    visible += k;
    if (out.points_by_visible.size() <= k) {
      out.points_by_visible.resize(k + 1, 0);
      track_sum.resize(k + 1, 0);
    }
    ++out.points_by_visible[k];
    track_sum[k] += point.track.size();
  }
  for (const auto& [pair, n] : common) {
    out.num_linked_pairs += n >= min_common_points;
  }
  out.track_length_by_visible.resize(track_sum.size(), 0.0);
  for (size_t k = 0; k < track_sum.size(); ++k) {
    if (out.points_by_visible[k] > 0) {
      out.track_length_by_visible[k] =
          static_cast<double>(track_sum[k]) / out.points_by_visible[k];
    }
  }
  if (out.num_images > 0) {
    out.points_per_image = static_cast<double>(observations) / out.num_images;
  }
  if (out.num_points > 0) {
    out.mean_track_length = static_cast<double>(observations) / out.num_points;
    out.mean_visible = static_cast<double>(visible) / out.num_points;
  }
  if (out.num_points_3plus > 0) {
    out.mean_track_length_3plus =
        static_cast<double>(observations_3plus) / out.num_points_3plus;
  }
  if (visible > 0) {
    out.observed_share = static_cast<double>(observations) / visible;
  }
  return out;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "orientation/model_comparison.h"

#include <Eigen/Geometry>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/units.h"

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
    out.max_rotation_gon = std::max(out.max_rotation_gon, image.rotation_error_gon);
    out.images.push_back(image);
  }
  out.rotation_rms_gon = std::sqrt(sum_sq / names.size());
  return out;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "core/scene.h"

#include "core/logging.h"

namespace aat {

Eigen::Matrix<double, kNumCameraParams, 1>
SystemCalibration::InteriorCorrection(CameraId camera_id) const {
  const auto it = interior_corrections.find(camera_id);
  if (it == interior_corrections.end()) {
    return Eigen::Matrix<double, kNumCameraParams, 1>::Zero();
  }
  return it->second;
}

const Image* Project::FindImage(const std::string& name) const {
  for (const Image& image : images) {
    if (image.name == name) return &image;
  }
  return nullptr;
}

const GroundPoint* Project::FindGroundPoint(const std::string& name) const {
  for (const GroundPoint& point : ground_points) {
    if (point.name == name) return &point;
  }
  return nullptr;
}

const Camera& Project::CameraOf(const Image& image) const {
  const auto it = cameras.find(image.camera_id);
  THROW_CHECK_MSG(
      it != cameras.end(),
      "image " << image.name << " has unknown camera " << image.camera_id);
  return it->second;
}

std::optional<double> KnownTerrainHeight(const Project& project) {
  if (!project.ground_points.empty()) {
    double sum = 0.0;
    for (const GroundPoint& p : project.ground_points) {
      sum += p.position_in_mapping.z();
    }
    return sum / project.ground_points.size();
  }
  double sum = 0.0;
  int count = 0;
  for (const Image& image : project.images) {
    if (!image.gnss_imu.has_position || !image.height_above_takeoff_m) continue;
    sum +=
        image.gnss_imu.position_in_mapping.z() - *image.height_above_takeoff_m;
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

double MeanTerrainHeight(const Project& project) {
  return KnownTerrainHeight(project).value_or(0.0);
}

}  // namespace aat

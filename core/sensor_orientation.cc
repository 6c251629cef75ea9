// SPDX-License-Identifier: BSD-3-Clause
#include "core/sensor_orientation.h"

#include "core/logging.h"
#include "core/rotation.h"

#include <algorithm>
#include <cmath>

namespace aat {

Eigen::Matrix3d MappingFromCamera(const Eigen::Matrix3d& mapping_from_nav,
                                  const Eigen::Vector3d& rpy,
                                  const Eigen::Matrix3d& body_from_camera) {
  return mapping_from_nav *
         RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z()) * body_from_camera;
}

Eigen::Vector3d RollPitchYawFromCamera(
    const Eigen::Matrix3d& mapping_from_nav,
    const Eigen::Matrix3d& mapping_from_camera,
    const Eigen::Matrix3d& body_from_camera) {
  const Eigen::Matrix3d nav_from_body = mapping_from_nav.transpose() *
                                        mapping_from_camera *
                                        body_from_camera.transpose();
  return RollPitchYawFromRotation<double>(nav_from_body);
}

Eigen::Vector3d LeverArmInCamera(const LeverArm& lever_arm,
                                 const Eigen::Vector3d& correction_m,
                                 const Eigen::Matrix3d& body_from_camera) {
  const Eigen::Vector3d offset = lever_arm.offset_m + correction_m;
  if (lever_arm.frame == LeverArmFrame::CAMERA) return offset;
  return body_from_camera.transpose() * offset;
}

std::map<ImageId, Eigen::Vector3d> EstimateVelocities(const Project& project) {
  std::map<StripId, std::vector<const Image*>> by_strip;
  for (const Image& image : project.images) {
    if (image.gnss_imu.has_position) by_strip[image.strip_id].push_back(&image);
  }
  std::map<ImageId, Eigen::Vector3d> velocities;
  for (auto& [strip, images] : by_strip) {
    std::sort(images.begin(), images.end(), [](const Image* a, const Image* b) {
      return a->time_s < b->time_s;
    });
    for (size_t i = 0; i < images.size(); ++i) {
      const Image* prev = images[i > 0 ? i - 1 : i];
      const Image* next = images[i + 1 < images.size() ? i + 1 : i];
      const double dt = next->time_s - prev->time_s;
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      if (dt > 0) {
        v = (next->gnss_imu.position_in_mapping -
             prev->gnss_imu.position_in_mapping) /
            dt;
      }
      velocities[images[i]->image_id] = v;
    }
  }
  return velocities;
}

Eigen::Matrix3d BodyFromCameraOf(const Project& project,
                                 const SystemCalibration& calibration) {
  return BodyFromCamera(project.nominal_body_from_camera,
                        calibration.boresight_rpy_rad);
}

Eigen::Vector3d GnssOffset(const SystemCalibration& calibration,
                           const Image& image,
                           const Eigen::Vector3d& velocity_m_per_s) {
  Eigen::Vector3d offset =
      calibration.gnss_shift_m - velocity_m_per_s * calibration.time_offset_s;
  const auto it = calibration.strips.find(image.strip_id);
  if (it != calibration.strips.end()) {
    offset += it->second.gnss_shift_m +
              (image.time_s - it->second.t0_s) * it->second.gnss_drift_m_per_s;
  }
  return offset;
}

Eigen::Vector3d AttitudeOffset(const SystemCalibration& calibration,
                               const Image& image) {
  const auto it = calibration.strips.find(image.strip_id);
  if (it == calibration.strips.end()) return Eigen::Vector3d::Zero();
  return it->second.attitude_shift_rad +
         (image.time_s - it->second.t0_s) * it->second.attitude_drift_rad_per_s;
}

ExteriorOrientation DirectGeoreference(
    const Project& project,
    const SystemCalibration& calibration,
    const Image& image,
    const Eigen::Vector3d& velocity_m_per_s) {
  THROW_CHECK_MSG(image.gnss_imu.has_position && image.gnss_imu.has_attitude,
                  "image " << image.name << " lacks GNSS position or attitude");
  const Eigen::Matrix3d body_from_camera =
      BodyFromCameraOf(project, calibration);
  const Eigen::Vector3d rpy =
      image.gnss_imu.roll_pitch_yaw_rad - AttitudeOffset(calibration, image);
  ExteriorOrientation eo;
  eo.mapping_from_camera =
      MappingFromCamera(image.gnss_imu.mapping_from_nav, rpy, body_from_camera);
  const Eigen::Vector3d lever_arm_in_camera = LeverArmInCamera(
      project.lever_arm, calibration.lever_arm_correction_m, body_from_camera);
  eo.center_in_mapping = image.gnss_imu.position_in_mapping -
                         GnssOffset(calibration, image, velocity_m_per_s) -
                         eo.mapping_from_camera * lever_arm_in_camera;
  return eo;
}

void AssignStrips(const StripOptions& options, std::vector<Image>* images) {
  std::vector<Image*> order;
  for (Image& image : *images) order.push_back(&image);
  std::stable_sort(
      order.begin(), order.end(), [](const Image* a, const Image* b) {
        return a->time_s < b->time_s;
      });
  StripId strip = 0;
  double strip_heading = 0.0;
  const Image* previous = nullptr;
  for (Image* image : order) {
    const double heading = image->gnss_imu.roll_pitch_yaw_rad.z();
    const bool new_strip =
        previous == nullptr ||
        image->time_s - previous->time_s > options.max_time_gap_s ||
        std::abs(WrapAngle(heading - strip_heading)) >
            options.max_heading_change_rad;
    if (new_strip) {
      ++strip;
      strip_heading = heading;
    }
    image->strip_id = strip;
    previous = image;
  }
}

}  // namespace aat

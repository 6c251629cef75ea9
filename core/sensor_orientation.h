// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The GNSS/IMU sensor chain (DESIGN.md section 2, seed eqs. 3-5) and direct
// georeferencing: exterior orientation from GNSS/IMU plus a system
// calibration.
//
//   R_c^m = R_n^m(lat_i, lon_i) R_b^n(roll, pitch, yaw) R_c^b
//   X_GNSS = X0 + R_c^m d_c                      (lever arm in camera frame)
//   X_GNSS_obs = X_GNSS + shift + shift_s + (t - t0_s) drift_s - v dt
//
// Time offset (DESIGN.md section 3): the exposure took place at GNSS time
// t + dt, so the camera is at the trajectory's position of t + dt and the
// GNSS position interpolated at the recorded time t lags it by v dt.
//   rpy_obs = T[R_m^n R_c^m (R_c^b)^-1] + shift_s + (t - t0_s) drift_s

#include "core/scene.h"

#include <Eigen/Core>

#include <map>
#include <vector>

namespace aat {

// R_c^m from the chain above.
Eigen::Matrix3d MappingFromCamera(const Eigen::Matrix3d& mapping_from_nav,
                                  const Eigen::Vector3d& roll_pitch_yaw_rad,
                                  const Eigen::Matrix3d& body_from_camera);

// IMU (roll, pitch, yaw) that a camera attitude implies: T[R_m^n R_c^m R_b^c].
Eigen::Vector3d RollPitchYawFromCamera(
    const Eigen::Matrix3d& mapping_from_nav,
    const Eigen::Matrix3d& mapping_from_camera,
    const Eigen::Matrix3d& body_from_camera);

// Lever arm d_c in the camera frame (a body-frame lever arm is rotated with
// R_c^b), including the calibration's refinement.
Eigen::Vector3d LeverArmInCamera(const LeverArm& lever_arm,
                                 const Eigen::Vector3d& correction_m,
                                 const Eigen::Matrix3d& body_from_camera);

// Trajectory velocity (m/s, mapping frame) of every image that has a GNSS
// position, by finite differences of the GNSS positions of its strip
// neighbours in time; zero for an image alone in its strip.
std::map<ImageId, Eigen::Vector3d> EstimateVelocities(const Project& project);

// The full mounting R_c^b of a calibration.
Eigen::Matrix3d BodyFromCameraOf(const Project& project,
                                 const SystemCalibration& calibration);

// Systematic GNSS and attitude offsets of the image under `calibration`
// (block shift, strip shift and drift, time offset): what has to be removed
// from the observations.
Eigen::Vector3d GnssOffset(const SystemCalibration& calibration,
                           const Image& image,
                           const Eigen::Vector3d& velocity_m_per_s);
Eigen::Vector3d AttitudeOffset(const SystemCalibration& calibration,
                               const Image& image);

// Direct georeferencing of one image: its EO from GNSS/IMU and the
// calibration. Requires has_position and has_attitude (THROW_CHECK).
ExteriorOrientation DirectGeoreference(
    const Project& project,
    const SystemCalibration& calibration,
    const Image& image,
    const Eigen::Vector3d& velocity_m_per_s = Eigen::Vector3d::Zero());

// Assigns strips to images from heading changes and time gaps (when the
// GNSS/IMU file had no strip column). Images are ordered by time; a new strip
// starts where the heading (yaw) changes by more than the option's limit from
// the strip's first image or the time gap exceeds its limit. Strip ids are
// 1, 2, ... in time order.
void AssignStrips(const StripOptions& options, std::vector<Image>* images);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Projects of one camera for the readers' tests, the end-to-end tests, the
// benchmarks' inputs and the fuzz targets (no gtest, so that fuzz/ and
// bench/ can use it too).

#include "core/geodesy.h"
#include "core/rotation.h"
#include "core/scene.h"
#include "core/sensor_orientation.h"
#include "core/units.h"

#include <Eigen/Core>

#include <sstream>
#include <string>
#include <vector>

namespace aat::testing {

// Camera 1 (pixels of 0.01 mm) and one image of it per name (ids 1, 2, ...
// in order); local frame (null), the project's default angle unit.
inline Project OneCameraProject(int width_px,
                                int height_px,
                                double camera_constant_mm,
                                const std::vector<std::string>& image_names) {
  Project project;
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = camera_constant_mm;
  camera.pixel_pitch_mm = 0.01;
  camera.width_px = width_px;
  camera.height_px = height_px;
  project.cameras[1] = camera;
  for (const std::string& name : image_names) {
    Image image;
    image.image_id = static_cast<ImageId>(project.images.size() + 1);
    image.name = name;
    image.camera_id = 1;
    project.images.push_back(image);
  }
  return project;
}

// project.yaml of a local-frame project with `camera` (id 1; its principal
// point, pixel pitch, size, k1 and p1), GNSS/IMU in gnss.csv and the images
// in `images_folder` (empty: a project without images).
inline std::string OneCameraProjectYaml(const Camera& camera,
                                        const std::string& images_folder) {
  std::ostringstream yaml;
  yaml.precision(12);
  yaml << "crs: local\n";
  if (!images_folder.empty()) yaml << "images: " << images_folder << "\n";
  yaml << "gnss_imu: gnss.csv\ncameras:\n  - id: 1\n"
       << "    camera_constant_mm: " << camera.camera_constant_mm << "\n"
       << "    principal_point_mm: [" << camera.principal_point_mm.x() << ", "
       << camera.principal_point_mm.y() << "]\n"
       << "    pixel_pitch_mm: " << camera.pixel_pitch_mm << "\n"
       << "    image_size_px: [" << camera.width_px << ", " << camera.height_px
       << "]\n    distortion: {k1: " << camera.k1 << ", p1: " << camera.p1
       << "}\n";
  return yaml.str();
}

// The header of the GNSS/IMU file of GnssImuRow (with or without strips).
inline std::string GnssImuHeader(bool with_strip) {
  return with_strip ? "image,time,X,Y,Z,roll,pitch,yaw,strip\n"
                    : "image,time,X,Y,Z,roll,pitch,yaw\n";
}

// The exact GNSS/IMU row of an exposure `eo` (ENU mapping frame, the default
// camera mounting, no lever arm), its yaw off by `yaw_error_deg`; with
// strip > 0 the strip column.
inline std::string GnssImuRow(const std::string& name,
                              double time_s,
                              const ExteriorOrientation& eo,
                              double yaw_error_deg = 0.0,
                              int strip = 0) {
  const Eigen::Vector3d rpy =
      RollPitchYawFromCamera(EnuFromNedAxes(),
                             eo.mapping_from_camera,
                             DefaultBodyFromCameraMounting());
  std::ostringstream row;
  row.precision(12);
  row << name << "," << time_s << "," << eo.center_in_mapping.x() << ","
      << eo.center_in_mapping.y() << "," << eo.center_in_mapping.z() << ","
      << RadToDeg(rpy.x()) << "," << RadToDeg(rpy.y()) << ","
      << RadToDeg(rpy.z()) + yaw_error_deg;
  if (strip > 0) row << "," << strip;
  row << "\n";
  return row.str();
}

}  // namespace aat::testing

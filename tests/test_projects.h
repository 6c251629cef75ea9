// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Projects of one camera for the readers' tests and fuzz targets (no gtest,
// so that fuzz/ can use it too).

#include "core/scene.h"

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

}  // namespace aat::testing

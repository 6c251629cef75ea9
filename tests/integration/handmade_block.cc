// SPDX-License-Identifier: BSD-3-Clause
#include "tests/integration/handmade_block.h"

#include "core/geodesy.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"
#include "matching/synthetic_views.h"
#include "tests/test_utils.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <iomanip>
#include <sstream>

namespace aat::testing {

namespace fs = std::filesystem;

std::string WriteHandMadeBlock(const std::string& dir, double yaw_error_deg) {
  fs::create_directories(dir + "/images");
  SyntheticPlaneScene scene(7, 3200, 0.3, -400.0, 500.0);
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  std::ostringstream gnss;
  gnss << "image,time,X,Y,Z,roll,pitch,yaw,strip\n" << std::setprecision(12);
  int n = 0;
  for (int strip = 0; strip < 2; ++strip) {
    for (int i = 0; i < 4; ++i, ++n) {
      const ExteriorOrientation eo = SyntheticPlaneScene::MakeEo(
          {120.0 * i, 200.0 * strip, 500.0}, 0.4 * i - 0.5, 0.3 * strip, 0.5);
      const testing::SyntheticView view = scene.Render(camera, eo, 1.0, n + 1);
      const std::string name = "img" + std::to_string(n + 1) + ".png";
      cv::imwrite(dir + "/images/" + name, view.image);
      const Eigen::Vector3d rpy =
          RollPitchYawFromCamera(EnuFromNedAxes(),
                                 eo.mapping_from_camera,
                                 DefaultBodyFromCameraMounting());
      gnss << name << "," << 10 * n << "," << eo.center_in_mapping.x() << ","
           << eo.center_in_mapping.y() << "," << eo.center_in_mapping.z() << ","
           << RadToDeg(rpy.x()) << "," << RadToDeg(rpy.y()) << ","
           << RadToDeg(rpy.z()) + (n == 5 ? yaw_error_deg : 0.0) << ","
           << strip + 1 << "\n";
    }
  }
  testing::WriteTextFile(dir + "/gnss.csv", gnss.str());
  std::ostringstream yaml;
  yaml << std::setprecision(12) << "crs: local\nimages: images\n"
       << "gnss_imu: gnss.csv\ncameras:\n  - id: 1\n"
       << "    camera_constant_mm: " << camera.camera_constant_mm << "\n"
       << "    principal_point_mm: [" << camera.principal_point_mm.x() << ", "
       << camera.principal_point_mm.y() << "]\n"
       << "    pixel_pitch_mm: " << camera.pixel_pitch_mm << "\n"
       << "    image_size_px: [" << camera.width_px << ", " << camera.height_px
       << "]\n    distortion: {k1: " << camera.k1 << ", p1: " << camera.p1
       << "}\n";
  testing::WriteTextFile(dir + "/project.yaml", yaml.str());
  return dir + "/project.yaml";
}

}  // namespace aat::testing

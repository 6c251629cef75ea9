// SPDX-License-Identifier: BSD-3-Clause
#include "tests/integration/handmade_block.h"

#include "matching/synthetic_views.h"
#include "tests/test_projects.h"
#include "tests/test_utils.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace aat::testing {

namespace fs = std::filesystem;

std::string WriteHandMadeBlock(const std::string& dir, double yaw_error_deg) {
  fs::create_directories(dir + "/images");
  SyntheticPlaneScene scene(7, 3200, 0.3, -400.0, 500.0);
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  std::string gnss = GnssImuHeader(true);
  int n = 0;
  for (int strip = 0; strip < 2; ++strip) {
    for (int i = 0; i < 4; ++i, ++n) {
      const ExteriorOrientation eo = SyntheticPlaneScene::MakeEo(
          {120.0 * i, 200.0 * strip, 500.0}, 0.4 * i - 0.5, 0.3 * strip, 0.5);
      const testing::SyntheticView view = scene.Render(camera, eo, 1.0, n + 1);
      const std::string name = "img" + std::to_string(n + 1) + ".png";
      cv::imwrite(dir + "/images/" + name, view.image);
      gnss +=
          GnssImuRow(name, 10 * n, eo, n == 5 ? yaw_error_deg : 0.0, strip + 1);
    }
  }
  testing::WriteTextFile(dir + "/gnss.csv", gnss);
  testing::WriteTextFile(dir + "/project.yaml",
                         OneCameraProjectYaml(camera, "images"));
  return dir + "/project.yaml";
}

}  // namespace aat::testing

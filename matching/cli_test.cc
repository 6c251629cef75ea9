// SPDX-License-Identifier: BSD-3-Clause
// End-to-end run of `aat extract`, `pairs`, `match`, `tracks` on a tiny
// synthetic project (three rendered views of a textured plane, exact
// GNSS/IMU), including the skip of unchanged work on a second run and a
// corrupt image that is reported and left out.
#include "matching/synthetic_views.h"
#include "tests/test_projects.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace aat {
namespace {

TEST(TiePointCommands, EndToEnd) {
  const std::string aat = testing::AatExecutable();
  if (aat.empty() || !std::filesystem::exists(aat)) {
    GTEST_SKIP() << "aat executable not built";
  }
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "images");
  testing::SyntheticPlaneScene scene;
  const Camera camera = testing::SyntheticPlaneScene::MakeCamera();
  std::string gnss = testing::GnssImuHeader(false);
  // Three images of one strip along X, 150 m apart, and a fourth file that
  // is not an image.
  for (int i = 0; i < 3; ++i) {
    const ExteriorOrientation eo = testing::SyntheticPlaneScene::MakeEo(
        {150.0 * i, 0.0, 500.0}, 0.5 * i, -0.3, 1.0);
    const testing::SyntheticView view = scene.Render(camera, eo, 1.0, i + 1);
    const std::string name = "img" + std::to_string(i + 1) + ".png";
    cv::imwrite(dir / ("images/" + name), view.image);
    gnss += testing::GnssImuRow(name, i, eo);
  }
  testing::WriteTextFile(dir / "images/broken.png", "not a png");
  gnss += "broken.png,3,450,0,500,0,0,90\n";
  testing::WriteTextFile(dir / "gnss.csv", gnss);
  testing::WriteTextFile(dir / "project.yaml",
                         testing::OneCameraProjectYaml(camera, "images"));
  const std::string ws = dir / "ws";
  const std::string project = dir / "project.yaml";
  std::string out;
  auto run = [&](const std::string& args) {
    const int rc = testing::RunCommand(aat + " " + args, &out);
    EXPECT_EQ(rc, 0) << args << "\n" << out;
    return out;
  };
  std::string log =
      run("extract " + project + " --workspace " + ws + " --max-features 3000");
  EXPECT_NE(log.find("3 images extracted"), std::string::npos) << log;
  EXPECT_NE(log.find("broken.png"), std::string::npos) << log;
  log = run("pairs " + project + " --workspace " + ws +
            " --terrain-height 0 --min-overlap 0.2");
  // Footprints 500 m long, bases 150 m: overlap shares 0.7 at one base,
  // 0.4 at two, 0.1 at three. The broken image (X = 450) still has a prior:
  // pairs 1-2, 2-3, 3-b (0.7), 1-3, 2-b (0.4); 1-b (0.1) is below 0.2.
  // 5 of 4 * 3 / 2 = 6.
  EXPECT_NE(log.find("pairs: 5 of 6"), std::string::npos) << log;
  // The project knows no terrain height (no ground points): `match` says
  // so rather than guess one.
  EXPECT_NE(testing::RunCommand(
                aat + " match " + project + " --workspace " + ws, &out),
            0);
  EXPECT_NE(out.find("knows no terrain height"), std::string::npos) << out;
  log = run("match " + project + " --workspace " + ws + " --terrain-height 0");
  EXPECT_NE(log.find("3 verified"), std::string::npos) << log;
  EXPECT_NE(log.find("2 without features"), std::string::npos) << log;
  log = run("tracks " + project + " --workspace " + ws);
  const std::string json = testing::ReadTextFile(ws + "/tiepoints.json");
  EXPECT_NE(json.find("\"rays_per_point\": {\"2\":"), std::string::npos)
      << json;
  EXPECT_NE(json.find("\"3\":"), std::string::npos) << json;
  const std::string csv = testing::ReadTextFile(ws + "/tiepoints_image.csv");
  EXPECT_EQ(csv.rfind("image,point,col,row\nimg", 0), 0u);
  // Second run: nothing to do.
  log =
      run("extract " + project + " --workspace " + ws + " --max-features 3000");
  EXPECT_NE(log.find("0 images extracted"), std::string::npos) << log;
  EXPECT_NE(log.find("3 unchanged"), std::string::npos) << log;
  log = run("match " + project + " --workspace " + ws + " --terrain-height 0");
  EXPECT_NE(log.find("3 unchanged"), std::string::npos) << log;
  // Changed options redo the work.
  log = run("match " + project + " --workspace " + ws +
            " --terrain-height 0 --ratio 0.75");
  EXPECT_NE(log.find("3 verified"), std::string::npos) << log;
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The state of the run's image orientation kept for a resume
// (FormatImageOrientationState / ApplyImageOrientationState): read back to
// the bit, and bad lines named by file and line with nothing applied.
#include "pipeline/initial_orientation.h"

#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace aat {
namespace {

Project TwoImageProject() {
  Project p;
  Camera c;
  c.camera_id = 1;
  c.camera_constant_mm = 5.0;
  c.pixel_pitch_mm = 0.0015;
  c.width_px = 4000;
  c.height_px = 3000;
  c.nominal = true;
  p.cameras[1] = c;
  for (ImageId id : {ImageId{1}, ImageId{2}}) {
    Image image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = "img" + std::to_string(id) + ".jpg";
    p.images.push_back(image);
  }
  return p;
}

TEST(ImageOrientationState, ReadBackToTheBit) {
  Project project = TwoImageProject();
  project.cameras[1].camera_constant_mm = 5.408812345678901;
  project.cameras[1].k1 = -0.0482 / 3.0;
  project.cameras[1].k2 = 0.0222 / 7.0;
  std::map<ImageId, ExteriorOrientation> eos;
  ExteriorOrientation eo;
  eo.center_in_mapping =
      Eigen::Vector3d(340699.37856567476, 548237.1 / 3.0, 369.27);
  eo.mapping_from_camera =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  eos[2] = eo;
  testing::TempDir dir;
  const std::string path = dir / "image_orientation.txt";
  testing::WriteTextFile(path,
                         FormatImageOrientationState(project, eos, 73.1 / 3.0));

  Project loaded = TwoImageProject();
  std::map<ImageId, ExteriorOrientation> loaded_eos;
  ExteriorOrientation prior;
  prior.center_in_mapping = Eigen::Vector3d(1, 2, 3);
  loaded_eos[1] = prior;  // an image the state does not name keeps its EO
  const double terrain = ApplyImageOrientationState(path, &loaded, &loaded_eos);
  EXPECT_EQ(terrain, 73.1 / 3.0);
  EXPECT_EQ(loaded.cameras[1].camera_constant_mm,
            project.cameras[1].camera_constant_mm);
  EXPECT_EQ(loaded.cameras[1].k1, project.cameras[1].k1);
  EXPECT_EQ(loaded.cameras[1].k2, project.cameras[1].k2);
  ASSERT_EQ(loaded_eos.size(), 2u);
  EXPECT_EQ(loaded_eos[2].center_in_mapping, eo.center_in_mapping);
  EXPECT_EQ(loaded_eos[2].mapping_from_camera, eo.mapping_from_camera);
  EXPECT_EQ(loaded_eos[1].center_in_mapping, prior.center_in_mapping);
}

TEST(ImageOrientationState, BadLinesAreNamedAndNothingIsApplied) {
  testing::TempDir dir;
  const std::string path = dir / "image_orientation.txt";
  for (const auto& [text, where] :
       std::vector<std::pair<std::string, std::string>>{
           {"terrain_height_m 1\ncamera 1 5 0\n", ":2"},
           {"terrain_height_m 1\neo 3 1 2 3 1 0 0 0 1 0 0 0 1\n", ":2"},
           {"terrain_height_m 1\ncamera 2 5 0 0\n", ":2"},
           {"terrain_height_m x\n", ":1"},
           {"camera 1 5 0 0\n", "terrain_height_m"},
           {"terrain_height_m 1\nwhat 1\n", ":2"}}) {
    testing::WriteTextFile(path, text);
    Project project = TwoImageProject();
    std::map<ImageId, ExteriorOrientation> eos;
    try {
      ApplyImageOrientationState(path, &project, &eos);
      ADD_FAILURE() << "no error for " << text;
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(where), std::string::npos) << what;
    }
    EXPECT_EQ(project.cameras[1].camera_constant_mm, 5.0);
    EXPECT_TRUE(eos.empty());
  }
}

}  // namespace
}  // namespace aat

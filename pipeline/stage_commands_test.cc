// SPDX-License-Identifier: BSD-3-Clause
// What the single-stage commands share with `aat run`
// (pipeline/stage_commands.h): the matching priors by hand, the written
// pair list and its warning, the terrain height a stage works with.
#include "pipeline/stage_commands.h"

#include "core/units.h"
#include "io/reader_test_utils.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace aat {
namespace {

using ::testing::HasSubstr;

TEST(WithPriorSigmas, LargestComponentsAndTheBoresightInQuadrature) {
  Project project;
  project.stochastic.gnss_sigma_m = Eigen::Vector3d(0.1, 0.3, 0.2);
  project.stochastic.imu_sigma_rad = Eigen::Vector3d(0.001, 0.002, 0.004);
  MatchingOptions given;
  given.max_ratio = 0.7;
  const MatchingOptions options = WithPriorSigmas(given, project, 0.15);
  EXPECT_EQ(options.prior_position_sigma_m, 0.3);
  // sqrt(0.004^2 + (0.15 deg)^2), 0.15 deg = 2.6179939e-3 rad.
  EXPECT_NEAR(options.prior_attitude_sigma_rad, 4.7805744367e-3, 1e-12);
  EXPECT_EQ(options.max_ratio, 0.7);  // the rest as given
  EXPECT_NEAR(WithPriorSigmas(given, project, 0.0).prior_attitude_sigma_rad,
              0.004,
              1e-15);
}

TEST(SelectAndWritePairs, ImagesWithoutPriorsPairedExhaustivelyAndSaidSo) {
  testing::TempDir dir;
  Project project = testing::TwoImageProject();
  Image third = project.images[1];
  third.image_id = 3;
  third.name = "c.jpg";
  project.images.push_back(third);
  PairSelectionOptions options;
  options.exhaustive_without_priors = true;
  std::ostringstream log;
  const PairSelectionReport report = SelectAndWritePairs(
      project, ConstantTerrainHeight(0.0), options, dir / "pairs.txt", log);
  EXPECT_EQ(report.num_pairs, 3);
  EXPECT_EQ(log.str(),
            "pairs: warning: 3 images have no usable GNSS/IMU footprint; they "
            "are paired with every other image (exhaustive)\n");
  std::ifstream file(dir / "pairs.txt");
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(), "a.jpg b.jpg\na.jpg c.jpg\nb.jpg c.jpg\n");
}

TEST(StageTerrainHeight, GivenElseTheProjectsElseAnError) {
  Project project = testing::TwoImageProject();
  EXPECT_EQ(StageTerrainHeight(project, 12.5), 12.5);
  EXPECT_THAT([&] { StageTerrainHeight(project, kNoTerrainHeight); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("knows no terrain height")));
  for (double z : {100.0, 110.0}) {
    GroundPoint point;
    point.point_id = static_cast<PointId>(project.ground_points.size() + 1);
    point.position_in_mapping = Eigen::Vector3d(0.0, 0.0, z);
    project.ground_points.push_back(point);
  }
  EXPECT_EQ(StageTerrainHeight(project, kNoTerrainHeight), 105.0);
  EXPECT_EQ(StageTerrainHeight(project, 0.0), 0.0);
}

}  // namespace
}  // namespace aat

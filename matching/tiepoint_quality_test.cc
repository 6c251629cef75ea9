// SPDX-License-Identifier: BSD-3-Clause
#include "matching/tiepoint_quality.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

TEST(ComputeTiePointQuality, CountsByImageRegionAndRays) {
  Camera camera;
  camera.width_px = 300;
  camera.height_px = 300;
  camera.pixel_pitch_mm = 0.01;
  camera.camera_constant_mm = 10.0;
  // Image 1: keypoints in cells 0, 4, 8; image 2: cells 0, 0, 1.
  std::vector<Keypoint> k1(3), k2(3);
  k1[0].x_px = 10, k1[0].y_px = 10;
  k1[1].x_px = 150, k1[1].y_px = 150;
  k1[2].x_px = 290, k1[2].y_px = 290;
  k2[0].x_px = 20, k2[0].y_px = 20;
  k2[1].x_px = 30, k2[1].y_px = 30;
  k2[2].x_px = 150, k2[2].y_px = 20;
  std::map<ImageId, TriangulationInput> inputs;
  inputs[1] = TriangulationInput{&camera, ExteriorOrientation(), &k1};
  inputs[2] = TriangulationInput{&camera, ExteriorOrientation(), &k2};
  // Three 2-ray points (1,i)-(2,i) with errors 1 and 3 px, angles 3, 15, 40.
  std::vector<TriangulatedTrack> points(3);
  const double angles[3] = {3.0, 15.0, 40.0};
  for (uint32_t i = 0; i < 3; ++i) {
    points[i].track.elements = {{1, i}, {2, i}};
    points[i].reprojection_errors_px = {1.0, 3.0};
    points[i].max_intersection_angle_deg = angles[i];
  }
  FilterFunnel funnel;
  PairMatchStats stats;
  stats.num_features1 = 100;
  stats.num_no_candidate = 10;
  stats.num_ratio_rejected = 30;
  stats.num_mutual_rejected = 6;
  stats.num_putative = 54;
  stats.num_inliers = 50;
  funnel.Add(stats);
  const TiePointQuality q =
      ComputeTiePointQuality(points, inputs, {{1, "a"}, {2, "b"}}, funnel);
  EXPECT_EQ(q.num_points, 3);
  EXPECT_EQ(q.images.at(1).points_per_region,
            (std::vector<int>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  EXPECT_EQ(q.images.at(2).points_per_region,
            (std::vector<int>{2, 1, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(q.images.at(1).NumCoveredRegions(), 3);
  EXPECT_EQ(q.rays_histogram, (std::map<int, int>{{2, 3}}));
  // RMS of {1, 3, 1, 3, 1, 3} = sqrt(5).
  EXPECT_NEAR(q.rms_by_rays_px.at(2), std::sqrt(5.0), 1e-12);
  // Bins with upper edges 1, 2, 5, 10, 20, 30, 45, 90 and one beyond:
  // 3 -> (2, 5], 15 -> (10, 20], 40 -> (30, 45].
  EXPECT_EQ(q.angles.counts, (std::vector<int>{0, 0, 1, 0, 1, 0, 1, 0, 0}));
  EXPECT_DOUBLE_EQ(q.angles.median_deg, 15.0);
  const std::string json = q.ToJson();
  // Ratio test share: 30 of the 90 that had a candidate.
  EXPECT_NE(
      json.find("\"ratio_test\": {\"rejected\": 30, \"share\": 0.333333}"),
      std::string::npos)
      << json;
  EXPECT_NE(json.find("\"name\": \"b\""), std::string::npos);
}

}  // namespace
}  // namespace aat

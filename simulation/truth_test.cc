// SPDX-License-Identifier: BSD-3-Clause
// Tie measurements against the truth on a block small enough to check by
// hand: three nadir images 1000 m above the flat terrain at Z = 0 (c = 100
// mm, 10 um pixels, 1000 x 1000 px, so 1 px is 1 m on the ground), at x = 0,
// 40, 80 m. Point A is measured exactly in all three images; B in images 1
// and 2, 1 px off in image 2; C in images 1 and 3, 5 px off in image 3; D's
// reference in image 1 lies outside image 3; E has one ray.
#include "simulation/truth.h"

#include "tests/test_projects.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aat {
namespace {

struct HandTruth {
  Project project;
  SimulationTruth truth;
};

HandTruth MakeHandTruth() {
  HandTruth h;
  h.project =
      testing::OneCameraProject(1000, 1000, 100.0, {"img1", "img2", "img3"});
  h.truth.cameras = h.project.cameras;
  for (int i = 0; i < 3; ++i) {
    ExteriorOrientation eo;  // nadir: camera axes = mapping axes
    eo.center_in_mapping = {40.0 * i, 0.0, 1000.0};
    h.truth.eos[i + 1] = eo;
  }
  return h;
}

// The measurement of ground point (x, y, 0) in image `id`, shifted by
// `offset_px` (x right, image y up).
ImageMeasurement Measure(const HandTruth& h,
                         PointId point,
                         ImageId id,
                         double x,
                         double y,
                         const Eigen::Vector2d& offset_px = {0, 0}) {
  ImageMeasurement m;
  m.image_id = id;
  m.point_id = point;
  const Eigen::Vector3d c = h.truth.eos.at(id).center_in_mapping;
  m.xy_mm = Eigen::Vector2d(x - c.x(), y - c.y()) * 0.1 + 0.01 * offset_px;
  return m;
}

TEST(TieMeasurementAccuracy, ErrorsOfAHandBlock) {
  const HandTruth h = MakeHandTruth();
  const std::vector<ImageMeasurement> measurements = {
      Measure(h, 1, 2, 40, 10),  // A, listed out of image order
      Measure(h, 1, 1, 40, 10),
      Measure(h, 1, 3, 40, 10),
      Measure(h, 2, 1, 20, -15),
      Measure(h, 2, 2, 20, -15, {1, 0}),
      Measure(h, 3, 1, 30, 20),
      Measure(h, 3, 3, 30, 20, {3, -4}),
      Measure(h, 4, 1, -45, 0),
      Measure(h, 4, 3, 35, 0),
      Measure(h, 5, 2, 50, 0)};
  const MatchAccuracyReport r = EvaluateTieMeasurementAccuracy(
      h.project, h.truth, measurements, MatchAccuracyOptions());
  EXPECT_EQ(r.num_images, 3);
  // (1, 2) and (1, 3): every reference is in image 1.
  EXPECT_EQ(r.num_verified_pairs, 2);
  // A twice, B, C, D once.
  EXPECT_EQ(r.num_matches, 5);
  EXPECT_EQ(r.num_inliers, 3);
  EXPECT_EQ(r.num_outliers, 2);  // C (5 px), D (outside)
  EXPECT_EQ(r.num_outside, 1);
  EXPECT_NEAR(r.rms_px, std::sqrt(1.0 / 3.0), 1e-6);
  EXPECT_NEAR(r.median_px, 1.0, 1e-6);  // of 0, 0, 1, 5
  EXPECT_NEAR(r.OutlierShare(), 0.4, 1e-12);

  // The other side of the threshold: at 5 px, C is an inlier.
  MatchAccuracyOptions wide;
  wide.outlier_threshold_px = 5.0 + 1e-6;
  const MatchAccuracyReport w =
      EvaluateTieMeasurementAccuracy(h.project, h.truth, measurements, wide);
  EXPECT_EQ(w.num_inliers, 4);
  EXPECT_NEAR(w.rms_px, std::sqrt(26.0 / 4.0), 1e-6);
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The tie-point report on a block small enough to count by hand: nadir
// images 1000 m above flat ground (c = 100 mm, a 10 x 10 mm format, so
// image coordinates are ground offsets / 10), strip 1 images 1-3 at x = 0,
// 40, 80 m, strip 2 images 4-6 at x = 0, 40, 80 m, y = 70 m; four points
// measured exactly except in image 2, whose measurements are off by
// (3, -4) um.
#include "evaluation/tie_point_report.h"

#include "tests/test_projects.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aat {
namespace {

constexpr double kHeightM = 1000.0;

struct HandBlock {
  Project project;
  OrientedBlock block;
  BundleAdjustmentSummary summary;
  BundleAdjustmentResult result;
};

HandBlock MakeHandBlock() {
  HandBlock b;
  b.project = testing::OneCameraProject(
      1000, 1000, 100.0, {"img1", "img2", "img3", "img4", "img5", "img6"});
  b.block.cameras = b.project.cameras;
  const double xs[] = {0, 40, 80, 0, 40, 80};
  for (int i = 0; i < 6; ++i) {
    b.project.images[i].strip_id = i < 3 ? 1 : 2;
    ExteriorOrientation eo;  // nadir: camera axes = mapping axes
    eo.center_in_mapping = {xs[i], i < 3 ? 0.0 : 70.0, kHeightM};
    b.block.eos[i + 1] = eo;
  }
  // Point id, position, the images that measure it.
  const struct {
    PointId id;
    Eigen::Vector3d x;
    std::vector<ImageId> images;
  } points[] = {{1, {20, 0, 0}, {1, 2}},
                {2, {40, 10, 0}, {1, 2, 3}},
                {3, {20, 35, 0}, {1, 2, 4, 5}},
                {4, {60, 0, 0}, {3}}};
  for (const auto& p : points) {
    AdjustedPoint adjusted;
    adjusted.point_id = p.id;
    adjusted.position_in_mapping = p.x;
    b.result.points.push_back(adjusted);
    for (ImageId id : p.images) {
      ImageMeasurement m;
      m.image_id = id;
      m.point_id = p.id;
      const Eigen::Vector3d d = p.x - b.block.eos[id].center_in_mapping;
      m.xy_mm = Eigen::Vector2d(d.x(), d.y()) * (100.0 / kHeightM);
      if (id == 2) m.xy_mm += Eigen::Vector2d(0.003, -0.004);
      b.project.tie_measurements.push_back(m);
    }
  }
  return b;
}

TEST(TiePointReport, CountsRaysAnglesRegionsResidualsAndLinksOfAHandBlock) {
  const HandBlock b = MakeHandBlock();
  const TiePointReport r =
      ComputeTiePointReport(b.project, b.block, b.summary, b.result);

  // Point 4 has one ray: it is no tie point.
  EXPECT_EQ(r.num_points, 3);
  EXPECT_EQ(r.rays_histogram, (std::map<int, int>{{2, 1}, {3, 1}, {4, 1}}));
  // Largest angles: 2 atan(20 / 1000) (point 1), 2 atan(40 / hypot(1000,
  // 10)) (point 2, images 1 and 3), 2 atan(hypot(20, 35) / 1000) (point 3,
  // the diagonal of images 1-5): 2.29, 4.58, 4.62 deg, all in (2, 5].
  const double to_deg = 180.0 / M_PI;
  EXPECT_NEAR(r.angles.median_deg,
              2 * std::atan(40 / std::hypot(1000.0, 10.0)) * to_deg,
              1e-9);
  EXPECT_EQ(r.angles.counts, (std::vector<int>{0, 0, 3, 0, 0, 0, 0, 0, 0}));

  ASSERT_EQ(r.images.size(), 6u);
  // Image 1: points 1 (2, 0) mm and 2 (4, 1) mm in the middle right region
  // (row 1, column 2: index 5), point 3 (2, 3.5) mm top right (index 2).
  const ImageTiePoints& img1 = r.images[0];
  EXPECT_EQ(img1.name, "img1");
  EXPECT_EQ(img1.num_points, 3);
  EXPECT_EQ(img1.points_per_region,
            (std::vector<int>{0, 0, 1, 0, 0, 2, 0, 0, 0}));
  EXPECT_EQ(img1.num_covered_regions, 2);
  EXPECT_NEAR(img1.residual_rms_um, 0.0, 1e-6);
  // Image 2: residual (3, -4) um at each point: per coordinate sqrt(12.5).
  EXPECT_EQ(r.images[1].num_points, 3);
  EXPECT_NEAR(r.images[1].residual_rms_um, std::sqrt(12.5), 1e-6);
  // Image 3 measures points 2 and 4; image 6 none.
  EXPECT_EQ(r.images[2].num_points, 2);
  EXPECT_EQ(r.images[5].num_points, 0);
  for (const ImageTiePoints& image : r.images) EXPECT_TRUE(image.weak);

  // The 5 x 5 residual grid over all images: the ten measurements, the
  // only residuals image 2's three (3, -4) um. Region 1 (row 0, column 1)
  // holds image 2's point 3 at (-2, 3.5) mm alone.
  ASSERT_EQ(r.residual_grid, 5);
  ASSERT_EQ(r.residuals_by_region.size(), 25u);
  int count = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const RegionResidual& region : r.residuals_by_region) {
    count += region.count;
    sum += region.count * region.mean_um;
  }
  EXPECT_EQ(count, 10);
  EXPECT_NEAR((sum - Eigen::Vector2d(9, -12)).norm(), 0.0, 1e-6);
  EXPECT_EQ(r.residuals_by_region[1].count, 1);
  EXPECT_NEAR(
      (r.residuals_by_region[1].mean_um - Eigen::Vector2d(3, -4)).norm(),
      0.0,
      1e-6);

  // Shared points per pair; neighbours in a strip listed with none too.
  std::map<std::pair<ImageId, ImageId>, int> shared;
  for (const TiePointLink& link : r.links) {
    shared[{link.image_a, link.image_b}] = link.num_points;
    EXPECT_EQ(link.same_strip, (link.image_a <= 3) == (link.image_b <= 3));
    const bool neighbours =
        link.image_b == link.image_a + 1 && link.image_a != 3;
    EXPECT_EQ(link.weak, neighbours) << link.image_a << "-" << link.image_b;
  }
  EXPECT_EQ(shared,
            (std::map<std::pair<ImageId, ImageId>, int>{{{1, 2}, 3},
                                                        {{1, 3}, 1},
                                                        {{2, 3}, 1},
                                                        {{1, 4}, 1},
                                                        {{1, 5}, 1},
                                                        {{2, 4}, 1},
                                                        {{2, 5}, 1},
                                                        {{4, 5}, 1},
                                                        {{5, 6}, 0}}));
  ASSERT_EQ(r.strip_links.size(), 1u);
  EXPECT_EQ(r.strip_links[0].num_points, 1);  // point 3 only
  EXPECT_TRUE(r.strip_links[0].weak);
  ASSERT_EQ(r.warnings.size(), 3u);
  EXPECT_NE(r.warnings[1].find("img5-img6 (0)"), std::string::npos)
      << r.warnings[1];
  EXPECT_NE(r.warnings[2].find("strips 1-2 (1)"), std::string::npos)
      << r.warnings[2];
}

// The other side of each bound: with thresholds at what the block has,
// nothing is weak but the neighbours that share no point.
TEST(TiePointReport, ThresholdsMetAreNoWarnings) {
  const HandBlock b = MakeHandBlock();
  TiePointReportOptions options;
  options.min_image_points = 2;
  options.min_covered_regions = 1;
  options.min_link_points = 1;
  const TiePointReport r =
      ComputeTiePointReport(b.project, b.block, b.summary, b.result, options);
  int weak_images = 0;
  for (const ImageTiePoints& image : r.images) weak_images += image.weak;
  // Images 4 and 5 measure one point each, image 6 none.
  EXPECT_EQ(weak_images, 3);
  for (const TiePointLink& link : r.links) {
    EXPECT_EQ(link.weak, link.image_a == 5 && link.image_b == 6);
  }
  EXPECT_FALSE(r.strip_links[0].weak);
  ASSERT_EQ(r.warnings.size(), 2u);
}

// Observations the adjustment rejected as blunders are not the block's:
// image 2's ray of point 1 rejected leaves point 1 with one ray (no tie
// point), image 2 with two points and without its residual there.
TEST(TiePointReport, RejectedObservationsDoNotCount) {
  HandBlock b = MakeHandBlock();
  RejectedObservation rejected;
  rejected.group = ObservationGroup::TIE_IMAGE;
  rejected.image = "img2";
  rejected.point = TiePointLabel(1);
  b.summary.rejected.push_back(rejected);
  // A control point's observation of the same name is another point.
  rejected.group = ObservationGroup::CONTROL_IMAGE;
  rejected.image = "img1";
  b.summary.rejected.push_back(rejected);
  const TiePointReport r =
      ComputeTiePointReport(b.project, b.block, b.summary, b.result);
  EXPECT_EQ(r.num_points, 2);
  EXPECT_EQ(r.rays_histogram, (std::map<int, int>{{3, 1}, {4, 1}}));
  EXPECT_EQ(r.images[0].num_points, 3);
  EXPECT_EQ(r.images[1].num_points, 2);
  EXPECT_NEAR(r.images[1].residual_rms_um, std::sqrt(12.5), 1e-6);
}

// Strips are neighbours by their footprints, not by their ids: strip 2 as
// strip 7 is still strip 1's neighbour (weak, one shared point); a strip 3
// far away shares nothing with either and is no weak link.
TEST(TiePointReport, NeighbouringStripsByTheirFootprints) {
  HandBlock b = MakeHandBlock();
  for (Image& image : b.project.images) {
    if (image.strip_id == 2) image.strip_id = 7;
  }
  Image far = b.project.images.back();
  far.image_id = 7;
  far.name = "img7";
  far.strip_id = 3;
  b.project.images.push_back(far);
  ExteriorOrientation eo;
  eo.center_in_mapping = {0, 5000, kHeightM};
  b.block.eos[7] = eo;
  const TiePointReport r =
      ComputeTiePointReport(b.project, b.block, b.summary, b.result);
  ASSERT_EQ(r.strip_links.size(), 1u);
  EXPECT_EQ(r.strip_links[0].strip_a, 1);
  EXPECT_EQ(r.strip_links[0].strip_b, 7);
  EXPECT_TRUE(r.strip_links[0].weak);
  ASSERT_EQ(r.warnings.size(), 3u);
  EXPECT_NE(r.warnings[2].find("strips 1-7 (1)"), std::string::npos)
      << r.warnings[2];
}

}  // namespace
}  // namespace aat

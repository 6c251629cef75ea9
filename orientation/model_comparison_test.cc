// SPDX-License-Identifier: BSD-3-Clause
// The tie-point figures of a reconstruction (TiePointStatistics) on a
// hand-made COLMAP model whose figures are counted by hand.
#include "orientation/model_comparison.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

// Two nadir images 10 m apart (COLMAP's camera looks along +z), 100 px
// focal length, 100 x 100 px: at 10 m depth each sees 10 x 10 m.
ColmapTextModel TwoImages() {
  ColmapTextModel m;
  ColmapCamera camera;
  camera.model = "PINHOLE";
  camera.width = 100;
  camera.height = 100;
  camera.params = {100.0, 100.0, 50.0, 50.0};
  m.cameras[1] = camera;
  for (ImageId id : {ImageId{1}, ImageId{2}}) {
    ColmapModelImage image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = "img" + std::to_string(id);
    // cam_from_world: x_cam = x_world - centre; centres (0, 0) and (6, 0).
    image.tvec = Eigen::Vector3d(id == 1 ? 0.0 : -6.0, 0.0, 0.0);
    m.images[id] = image;
  }
  return m;
}

void AddPoint(ColmapTextModel* m,
              int64_t id,
              const Eigen::Vector3d& x,
              const std::vector<ImageId>& observed_in) {
  ColmapModelPoint p;
  p.point3d_id = id;
  p.position = x;
  for (ImageId image : observed_in) p.track.emplace_back(image, 0);
  m->points[id] = p;
}

TEST(TiePointStatistics, CountsTracksLinksAndVisibility) {
  ColmapTextModel m = TwoImages();
  // Overlap x in [1, 5]: seen by both.
  AddPoint(&m, 1, Eigen::Vector3d(3.0, 0.0, 10.0), {1, 2});
  AddPoint(&m, 2, Eigen::Vector3d(2.0, 1.0, 10.0), {1});
  // Only image 1 sees x = -3; only image 2 sees x = 9.
  AddPoint(&m, 3, Eigen::Vector3d(-3.0, 0.0, 10.0), {1});
  AddPoint(&m, 4, Eigen::Vector3d(9.0, -2.0, 10.0), {2});
  // Behind both cameras: visible nowhere but observed in image 2.
  AddPoint(&m, 5, Eigen::Vector3d(3.0, 0.0, -10.0), {2});
  const TiePointStatistics s = ComputeTiePointStatistics(m, 1);
  EXPECT_EQ(s.num_images, 2);
  EXPECT_EQ(s.num_points, 5);
  EXPECT_DOUBLE_EQ(s.points_per_image, 6.0 / 2.0);
  EXPECT_DOUBLE_EQ(s.mean_track_length, 6.0 / 5.0);
  EXPECT_EQ(s.num_linked_pairs, 1);
  EXPECT_EQ(s.num_points_3plus, 0);
  // Visible: 2, 2, 1, 1, and 1 for the observing image of point 5.
  EXPECT_DOUBLE_EQ(s.mean_visible, 7.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.observed_share, 6.0 / 7.0);
  ASSERT_EQ(s.points_by_visible.size(), 3u);
  EXPECT_EQ(s.points_by_visible[1], 3);
  EXPECT_EQ(s.points_by_visible[2], 2);
  EXPECT_DOUBLE_EQ(s.track_length_by_visible[2], 1.5);
  // Two common points needed: the pair is not linked.
  EXPECT_EQ(ComputeTiePointStatistics(m, 2).num_linked_pairs, 0);
  // A third image at (3, 0): points 1 and 2 with three rays.
  ColmapModelImage third = m.images.at(1);
  third.image_id = 3;
  third.tvec = Eigen::Vector3d(-3.0, 0.0, 0.0);
  m.images[3] = third;
  m.points[1].track.emplace_back(3, 0);
  m.points[2].track.emplace_back(3, 0);
  m.points[2].track.emplace_back(2, 1);
  const TiePointStatistics t = ComputeTiePointStatistics(m, 1);
  EXPECT_EQ(t.num_points_3plus, 2);
  EXPECT_DOUBLE_EQ(t.mean_track_length_3plus, 3.0);
  EXPECT_EQ(t.num_linked_pairs, 3);
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The retrack decision (pipeline/retrack.h) on a hand-made block: two strips
// flown in opposite directions, points observed in the first strip only.
// With a boresight error in the priors, the tracks stage's prediction of a
// point in the second strip is off by about twice the error times the focal
// length (the error turns with the heading), against the adjusted (true)
// projection; the decision is checked against that hand-derived offset.
#include "pipeline/retrack.h"

#include "matching/tracks.h"
#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace aat {
namespace {

constexpr double kFocalPx = 1000.0;

Camera TestCamera() {
  Camera c;
  c.camera_id = 1;
  c.camera_constant_mm = 10.0;
  c.pixel_pitch_mm = 0.01;
  c.width_px = 1000;
  c.height_px = 800;
  return c;
}

// Nadir, heading east (identity) or west (180 deg about the vertical).
ExteriorOrientation Nadir(double x, double y, bool west) {
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Vector3d(x, y, 100.0);
  eo.mapping_from_camera =
      west
          ? Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix()
          : Eigen::Matrix3d::Identity();
  return eo;
}

struct Block {
  Project project;
  std::map<ImageId, ExteriorOrientation> truth, prior;
  std::map<std::string, TracksStagePoint> stage;
  std::vector<ImageMeasurement> ties;
  std::vector<std::string> names;
  BundleAdjustmentResult result;
};

// Images 1, 2 east-bound at y = 0; 3, 4 west-bound at y = 20 (100 m above
// the ground, 1000 px focal length: 0.1 m per pixel, formats 100 x 80 m).
// The priors carry a rotation of `boresight_rad` about the camera's x axis.
Block MakeBlock(double boresight_rad) {
  Block b;
  b.project.cameras[1] = TestCamera();
  const std::array<std::tuple<double, double, bool>, 4> stations = {
      {{0.0, 0.0, false},
       {30.0, 0.0, false},
       {0.0, 20.0, true},
       {30.0, 20.0, true}}};
  const Eigen::Matrix3d boresight =
      Eigen::AngleAxisd(boresight_rad, Eigen::Vector3d::UnitX())
          .toRotationMatrix();
  for (size_t i = 0; i < stations.size(); ++i) {
    Image image;
    image.image_id = static_cast<ImageId>(i + 1);
    image.camera_id = 1;
    image.name = "img" + std::to_string(i + 1);
    b.project.images.push_back(image);
    const auto [x, y, west] = stations[i];
    b.truth[image.image_id] = Nadir(x, y, west);
    ExteriorOrientation prior = b.truth[image.image_id];
    prior.mapping_from_camera = prior.mapping_from_camera * boresight;
    b.prior[image.image_id] = prior;
    AdjustedImage adjusted;
    adjusted.image_id = image.image_id;
    adjusted.eo = b.truth[image.image_id];
    b.result.images.push_back(adjusted);
  }
  b.result.cameras[1] = b.project.cameras[1];
  const Camera& camera = b.project.cameras[1];
  PointId id = 1;
  for (double x = 5.0; x <= 25.0; x += 2.5) {
    for (double y = 2.0; y <= 18.0; y += 2.0) {
      const Eigen::Vector3d point(x, y, 0.0);
      // Observed in images 1 and 2 at the true pixels; the tracks stage
      // intersects them with the priors.
      std::vector<Eigen::Vector3d> centers, directions;
      for (ImageId image : {ImageId{1}, ImageId{2}}) {
        const auto pixel =
            PixelInImage({&camera, b.truth[image], nullptr}, point);
        EXPECT_TRUE(pixel.has_value());
        ImageMeasurement m;
        m.image_id = image;
        m.point_id = id;
        m.xy_mm = camera.ImageFromPixel(*pixel);
        b.ties.push_back(m);
        centers.push_back(b.prior[image].center_in_mapping);
        directions.push_back(
            RayInMapping({&camera, b.prior[image], nullptr}, *pixel));
      }
      TracksStagePoint stage;
      EXPECT_TRUE(
          IntersectRays(centers, directions, &stage.position_in_mapping));
      stage.rms_px = 0.5;  // search radius 3 x 0.5 -> the 3 px minimum
      b.names.push_back(std::to_string(id));
      b.stage[b.names.back()] = stage;
      AdjustedPoint adjusted;
      adjusted.point_id = id;
      adjusted.position_in_mapping = point;
      b.result.points.push_back(adjusted);
      ++id;
    }
  }
  return b;
}

RetrackDecision Decide(const Block& b, RetrackOptions options = {}) {
  return DecideRetrack(b.project,
                       b.prior,
                       b.stage,
                       b.ties,
                       b.names,
                       b.result,
                       AreaMatchingOptions(),
                       options);
}

TEST(Retrack, PredictionsAcrossStripsMissedByTwiceTheBoresightError) {
  // 0.3 deg: 2 x 0.00524 x 1000 px = 10.5 px in the other strip.
  const double boresight = 0.3 * M_PI / 180.0;
  const Block b = MakeBlock(boresight);
  const RetrackDecision d = Decide(b);
  std::printf("[ retrack ] %s\n", d.BriefReport().c_str());
  // 81 points, each seen by both images of the other strip.
  EXPECT_EQ(d.num_points, 81);
  EXPECT_EQ(d.num_projections, 162);
  EXPECT_EQ(d.num_missed, 162);
  EXPECT_NEAR(d.median_offset_px, 2.0 * std::tan(boresight) * kFocalPx, 0.5);
  EXPECT_TRUE(d.retrack);
}

TEST(Retrack, KeptWhereThePriorsPredictWithinTheRadius) {
  // 0.05 deg: 1.7 px, inside the 3 px radius.
  const RetrackDecision small = Decide(MakeBlock(0.05 * M_PI / 180.0));
  EXPECT_EQ(small.num_projections, 162);
  EXPECT_EQ(small.num_missed, 0);
  EXPECT_NEAR(small.median_offset_px,
              2.0 * std::tan(0.05 * M_PI / 180.0) * kFocalPx,
              0.3);
  EXPECT_FALSE(small.retrack);
  // Exact priors: nothing moved.
  const RetrackDecision exact = Decide(MakeBlock(0.0));
  EXPECT_LT(exact.median_offset_px, 1e-6);
  EXPECT_FALSE(exact.retrack);
}

TEST(Retrack, TheShareDecides) {
  Block b = MakeBlock(0.3 * M_PI / 180.0);
  // The second strip's predictions miss; three quarters of the projections
  // are now points the first strip's priors predict exactly (their stage
  // point is the adjusted one, seen in the other images).
  const size_t n = b.result.points.size();
  for (size_t i = 0; i < n; ++i) {
    if (i % 4 != 0) {
      b.stage[b.names[i]].position_in_mapping =
          b.result.points[i].position_in_mapping;
    }
  }
  // Exact stage points still miss through the prior EOs of the other strip
  // (their boresight error alone: 5.2 px).
  RetrackDecision d = Decide(b);
  EXPECT_EQ(d.num_missed, d.num_projections);
  // Priors of the second strip exact: only the stage points of the first
  // strip's priors miss, a quarter of the points.
  b.prior[3] = b.truth[3];
  b.prior[4] = b.truth[4];
  d = Decide(b);
  const int expected = 2 * static_cast<int>((n + 3) / 4);
  EXPECT_EQ(d.num_missed, expected);
  EXPECT_FALSE(d.retrack);  // 25 % < 50 %
  RetrackOptions low;
  low.min_missed_share = 0.2;
  EXPECT_TRUE(Decide(b, low).retrack);
  low.enabled = false;
  EXPECT_FALSE(Decide(b, low).retrack);
}

TEST(Retrack, NotForRollingShutterCameras) {
  Block b = MakeBlock(0.3 * M_PI / 180.0);
  b.project.cameras[1].rolling_shutter_readout_s = 0.03;
  const RetrackDecision d = Decide(b);
  EXPECT_FALSE(d.retrack);
  EXPECT_NE(d.BriefReport().find("rolling-shutter"), std::string::npos);
}

}  // namespace
}  // namespace aat

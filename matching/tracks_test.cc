// SPDX-License-Identifier: BSD-3-Clause
#include "matching/tracks.h"

#include "core/rotation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace aat {
namespace {

// Keypoint k of image i is written (i, k).
//   pair (1,2): (1,0)-(2,0), (1,1)-(2,1), (1,2)-(2,2)
//   pair (2,3): (2,0)-(3,0), (2,1)-(3,5)
//   pair (1,3): (1,0)-(3,0)                 (closes a loop: no conflict)
//               (1,1)-(3,6)                 (conflict: (3,5) and (3,6))
//   pair (3,4): (3,7)-(4,0)
// Components of a plain union-find:
//   A = {(1,0),(2,0),(3,0)}                 3 images, clean
//   B = {(1,1),(2,1),(3,5),(3,6)}           image 3 twice
//   C = {(1,2),(2,2)}                       clean
//   D = {(3,7),(4,0)}                       clean
std::vector<PairMatches> HandMadeMatches() {
  return {
      {1, 2, {{0, 0}, {1, 1}, {2, 2}}},
      {2, 3, {{0, 0}, {1, 5}}},
      {1, 3, {{0, 0}, {1, 6}}},
      {3, 4, {{7, 0}}},
  };
}

TEST(BuildTracks, DropConflictingTracks) {
  TrackBuildingOptions options;
  options.conflict_policy = TrackConflictPolicy::DROP;
  TrackBuildingReport report;
  const auto tracks = BuildTracks(HandMadeMatches(), options, &report);
  // A, C, D survive; B is dropped.
  ASSERT_EQ(tracks.size(), 3u);
  EXPECT_EQ(report.num_matches, 8);
  EXPECT_EQ(report.num_conflicting_tracks, 1);
  EXPECT_EQ(report.num_refused_links, 0);
  EXPECT_EQ(tracks[0].elements,
            (std::vector<TrackElement>{{1, 0}, {2, 0}, {3, 0}}));
  EXPECT_EQ(tracks[1].elements, (std::vector<TrackElement>{{1, 2}, {2, 2}}));
  EXPECT_EQ(tracks[2].elements, (std::vector<TrackElement>{{3, 7}, {4, 0}}));
}

TEST(BuildTracks, SplitConflictingTracks) {
  TrackBuildingOptions options;
  options.conflict_policy = TrackConflictPolicy::SPLIT;
  TrackBuildingReport report;
  const auto tracks = BuildTracks(HandMadeMatches(), options, &report);
  // Links in pair order (1,2), (1,3), (2,3), (3,4):
  //   (1,3): (1,1)-(3,6) merges {1,2} with {3} -> B' = {(1,1),(2,1),(3,6)};
  //   (2,3): (2,1)-(3,5) would add a second keypoint of image 3: refused;
  //   (3,5) stays alone (length 1, not a track).
  // Tracks: A, B', C, D = 4; one refused link, one short component.
  ASSERT_EQ(tracks.size(), 4u);
  EXPECT_EQ(report.num_refused_links, 1);
  EXPECT_EQ(report.num_conflicting_tracks, 0);
  EXPECT_EQ(report.num_short_tracks, 1);
  EXPECT_EQ(tracks[1].elements,
            (std::vector<TrackElement>{{1, 1}, {2, 1}, {3, 6}}));
  for (const FeatureTrack& t : tracks) {
    for (size_t i = 1; i < t.elements.size(); ++i) {
      EXPECT_NE(t.elements[i].image_id, t.elements[i - 1].image_id);
    }
  }
}

TEST(BuildTracks, MinTrackLength) {
  TrackBuildingOptions options;
  options.min_track_length = 3;
  TrackBuildingReport report;
  const auto tracks = BuildTracks(HandMadeMatches(), options, &report);
  // Only A and B' have three rays.
  EXPECT_EQ(tracks.size(), 2u);
  TrackBuildingOptions broken;
  broken.min_track_length = 1;
  EXPECT_FALSE(broken.Check());
}

// Three nadir cameras 100 m apart at 1000 m, a point on the ground.
struct TriangulationFixture {
  Camera camera;
  std::vector<ExteriorOrientation> eos;
  std::vector<std::vector<Keypoint>> keypoints;
  std::map<ImageId, TriangulationInput> inputs;

  TriangulationFixture() {
    camera.width_px = 1000;
    camera.height_px = 1000;
    camera.pixel_pitch_mm = 0.01;
    camera.camera_constant_mm = 10.0;
    for (int i = 0; i < 3; ++i) {
      ExteriorOrientation eo;
      eo.center_in_mapping = Eigen::Vector3d(100.0 * i, 0.0, 1000.0);
      eos.push_back(eo);
    }
    keypoints.resize(3);
  }
  // Adds the projection of X (plus an offset in px) to image i; returns
  // its index.
  uint32_t Observe(int i,
                   const Eigen::Vector3d& x,
                   const Eigen::Vector2d& offset_px = Eigen::Vector2d::Zero()) {
    Eigen::Vector2d xy_mm;
    EXPECT_TRUE(camera.Project(eos[i].CameraFromMapping(x), &xy_mm));
    const Eigen::Vector2d pixel = camera.PixelFromImage(xy_mm) + offset_px;
    Keypoint kp;
    kp.x_px = static_cast<float>(pixel.x());
    kp.y_px = static_cast<float>(pixel.y());
    keypoints[i].push_back(kp);
    return static_cast<uint32_t>(keypoints[i].size() - 1);
  }
  void Finish() {
    for (int i = 0; i < 3; ++i) {
      inputs[i + 1] = TriangulationInput{&camera, eos[i], &keypoints[i]};
    }
  }
};

TEST(TriangulateTracks, Nominal) {
  TriangulationFixture f;
  const Eigen::Vector3d x(50.0, 20.0, 3.0);
  FeatureTrack track;
  for (int i = 0; i < 3; ++i) {
    track.elements.push_back({static_cast<ImageId>(i + 1), f.Observe(i, x)});
  }
  f.Finish();
  TriangulationReport report;
  const auto points =
      TriangulateTracks({track}, f.inputs, TriangulationOptions(), &report);
  ASSERT_EQ(points.size(), 1u);
  // float keypoints: ~1e-5 px -> mm-level at 1000 m.
  EXPECT_LT((points[0].position_in_mapping - x).norm(), 0.01);
  EXPECT_LT(points[0].RmsErrorPx(), 1e-3);
  // Largest angle between the rays of cameras 0 and 2.
  const double expected =
      std::acos((f.eos[0].center_in_mapping - x)
                    .normalized()
                    .dot((f.eos[2].center_in_mapping - x).normalized())) *
      180.0 / 3.14159265358979323846;
  EXPECT_NEAR(points[0].max_intersection_angle_deg, expected, 1e-4);
}

TEST(TriangulateTracks, RemovesBlunderAndRejectsByAngle) {
  TriangulationFixture f;
  const Eigen::Vector3d x(50.0, 20.0, 3.0);
  // Track 1: three rays, the third 40 px off across the base (a
  // y-parallax, which two rays cannot absorb): removed, two remain.
  FeatureTrack t1;
  t1.elements = {{1, f.Observe(0, x)},
                 {2, f.Observe(1, x)},
                 {3, f.Observe(2, x, {0.0, 40.0})}};
  // Track 2: two rays from cameras 0 and 1 at 100 m base, 1000 m distance:
  // about 5.7 deg, rejected with a 10 deg minimum.
  FeatureTrack t2;
  const Eigen::Vector3d y(-30.0, -40.0, 0.0);
  t2.elements = {{1, f.Observe(0, y)}, {2, f.Observe(1, y)}};
  f.Finish();
  TriangulationOptions options;
  options.min_intersection_angle_deg = 10.0;
  options.max_reprojection_error_px = 2.0;
  TriangulationReport report;
  auto points = TriangulateTracks({t1, t2}, f.inputs, options, &report);
  // t1 after removal has cameras 0 and 1 too: also below 10 deg.
  EXPECT_EQ(points.size(), 0u);
  EXPECT_EQ(report.num_removed_observations, 1);
  EXPECT_EQ(report.num_rejected_angle, 2);
  options.min_intersection_angle_deg = 1.0;
  points = TriangulateTracks({t1, t2}, f.inputs, options, &report);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].track.elements.size(), 2u);
  EXPECT_LT((points[0].position_in_mapping - x).norm(), 0.01);
}

TEST(IntersectRays, ParallelRaysFail) {
  Eigen::Vector3d x;
  EXPECT_FALSE(
      IntersectRays({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)},
                    {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 1)},
                    &x));
}

}  // namespace
}  // namespace aat

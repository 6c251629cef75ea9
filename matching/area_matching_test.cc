// SPDX-License-Identifier: BSD-3-Clause
#include "matching/area_matching.h"

#include "matching/synthetic_views.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

namespace aat {
namespace {

using testing::SyntheticPlaneScene;
using testing::SyntheticView;

// Tie points seen by views 0 and 1 (keypoints at their true pixels), to be
// found in the other views, whose true pixels the plane gives exactly.
struct AreaFixture {
  SyntheticPlaneScene scene;
  SyntheticPlaneScene other_scene{99};  // different ground texture
  std::vector<SyntheticView> views;
  std::vector<std::vector<Keypoint>> keypoints;
  std::vector<TriangulatedTrack> points;

  AreaFixture() {
    const Camera camera = SyntheticPlaneScene::MakeCamera();
    // 300 m above the plane: 0.25 m per px on a texture of 0.3 m.
    views.push_back(scene.Render(
        camera, SyntheticPlaneScene::MakeEo({0, 0, 300}, 0, 0, 0), 1.0, 1));
    views.push_back(scene.Render(
        camera, SyntheticPlaneScene::MakeEo({60, 0, 300}, 1, -2, 5), 1.0, 2));
    // Next strip, turned by 90 degrees.
    views.push_back(scene.Render(
        camera, SyntheticPlaneScene::MakeEo({10, 50, 300}, 3, 0, 90), 1.0, 3));
    // Higher (scale 0.9), tilted by 8 degrees and turned by -30.
    views.push_back(scene.Render(
        camera, SyntheticPlaneScene::MakeEo({30, 25, 330}, 0, 8, -30), 1.0, 4));
    // View 2's pose over another texture: nothing of the points is there.
    views.push_back(other_scene.Render(camera, views[2].eo, 1.0, 5));
    keypoints.resize(views.size());
    for (int row = 120; row <= 780; row += 30) {
      for (int col = 120; col <= 1080; col += 30) {
        const Eigen::Vector2d in0(col + 0.37, row + 0.61);
        const auto ground =
            SyntheticPlaneScene::GroundOfPixel(camera, views[0].eo, in0);
        const auto in1 =
            SyntheticPlaneScene::TransferPixel(views[0], views[1], in0);
        if (!ground || !in1 || in1->x() < 20 || in1->y() < 20 ||
            in1->x() > camera.width_px - 21 ||
            in1->y() > camera.height_px - 21) {
          continue;
        }
        TriangulatedTrack p;
        p.position_in_mapping = *ground;
        for (int v : {0, 1}) {
          const Eigen::Vector2d& pixel = v == 0 ? in0 : *in1;
          Keypoint kp;
          kp.x_px = static_cast<float>(pixel.x());
          kp.y_px = static_cast<float>(pixel.y());
          keypoints[v].push_back(kp);
          p.track.elements.push_back(
              {static_cast<ImageId>(v + 1),
               static_cast<uint32_t>(keypoints[v].size() - 1)});
          p.reprojection_errors_px.push_back(0.0);
        }
        points.push_back(p);
      }
    }
  }

  // Images 1.. of `which` views, with the views' EOs (or `eo_of`).
  std::map<ImageId, TriangulationInput> Inputs(
      const std::vector<int>& which,
      const std::map<int, ExteriorOrientation>& eo_of = {}) const {
    std::map<ImageId, TriangulationInput> inputs;
    for (int v : which) {
      const auto eo = eo_of.find(v);
      inputs[v + 1] =
          TriangulationInput{&views[v].camera,
                             eo == eo_of.end() ? views[v].eo : eo->second,
                             &keypoints[v]};
    }
    return inputs;
  }
  ImageSource Source() const {
    return [this](ImageId id) { return views[id - 1].image; };
  }
};

struct Accuracy {
  int found = 0;
  // True pixel inside the format with the search's margin (the template
  // half size + the radius, + 4 px, times the scale, about 1 here).
  int visible = 0;
  double rms_px = 0.0;
  double max_px = 0.0;
};

Accuracy AccuracyIn(const AreaFixture& f,
                    const std::vector<AreaMatch>& matches,
                    int view) {
  Accuracy a;
  const SyntheticView& target = f.views[view];
  for (const TriangulatedTrack& p : f.points) {
    Eigen::Vector2d xy_mm;
    if (!target.camera.Project(
            target.eo.CameraFromMapping(p.position_in_mapping), &xy_mm)) {
      continue;
    }
    const Eigen::Vector2d pixel = target.camera.PixelFromImage(xy_mm);
    const double margin = 10 + 3 + 4;
    if (pixel.x() > margin && pixel.y() > margin &&
        pixel.x() < target.camera.width_px - 1 - margin &&
        pixel.y() < target.camera.height_px - 1 - margin) {
      ++a.visible;
    }
  }
  double sum = 0.0;
  for (const AreaMatch& m : matches) {
    if (m.image_id != static_cast<ImageId>(view + 1)) continue;
    Eigen::Vector2d xy_mm;
    EXPECT_TRUE(target.camera.Project(
        target.eo.CameraFromMapping(f.points[m.point].position_in_mapping),
        &xy_mm));
    const double e = (m.pixel - target.camera.PixelFromImage(xy_mm)).norm();
    sum += e * e;
    a.max_px = std::max(a.max_px, e);
    ++a.found;
  }
  if (a.found > 0) a.rms_px = std::sqrt(sum / a.found);
  return a;
}

TEST(MatchTracksByArea, FindsTheMissingRaysToATenthOfAPixel) {
  const AreaFixture f;
  ASSERT_GT(f.points.size(), 400u);
  // View 2's centre 0.5 m off in its EO (2 px of prediction error).
  ExteriorOrientation off = f.views[2].eo;
  off.center_in_mapping += Eigen::Vector3d(0.4, -0.3, 0.0);
  AreaMatchingOptions options;
  options.num_threads = 2;
  AreaMatchingReport report;
  const std::vector<AreaMatch> matches =
      MatchTracksByArea(f.points,
                        f.Inputs({0, 1, 2, 3}, {{2, off}}),
                        f.Source(),
                        options,
                        &report);
  for (int view : {2, 3}) {
    const Accuracy a = AccuracyIn(f, matches, view);
    SCOPED_TRACE("view " + std::to_string(view) + ": " +
                 std::to_string(a.found) + " of " + std::to_string(a.visible) +
                 " found, RMS " + std::to_string(a.rms_px) + " px, max " +
                 std::to_string(a.max_px) + " px");
    EXPECT_GT(a.visible, 150);
    EXPECT_GE(a.found, 0.9 * a.visible);
    // A few predictions (2 px off in view 2) cross the margin.
    EXPECT_LE(a.found, a.visible + 10);
    EXPECT_LT(a.rms_px, 0.1);
    EXPECT_LT(a.max_px, 0.4);
  }
  for (const AreaMatch& m : matches) {
    EXPECT_TRUE(m.image_id == 3 || m.image_id == 4);
    EXPECT_GE(m.correlation, options.min_correlation);
    // The most similar view is view 0 or 1; both observe every point.
    EXPECT_TRUE(m.reference_image_id == 1 || m.reference_image_id == 2);
  }
  EXPECT_EQ(report.num_added, static_cast<int>(matches.size()));
  EXPECT_NEAR(report.mean_length_before, 2.0, 1e-12);
  EXPECT_GT(report.mean_length_after, 3.5);
  EXPECT_EQ(report.num_unreadable_images, 0);
}

// A search must not change what another search uses: the templates are
// shared by every target, and where a target sees the points smaller the
// search low-passes the template (into a buffer of its own). View 3 (scale
// 0.9) is searched first, as image 3, then view 2 (same scale) as image 4;
// view 2's matches must be those it gets alone, to the bit, and the same
// with two threads (the shared template once was blurred in place, so the
// result depended on the order and the threads).
TEST(MatchTracksByArea, ASearchDoesNotChangeTheTemplatesOfAnother) {
  const AreaFixture f;
  std::map<ImageId, TriangulationInput> inputs = f.Inputs({0, 1});
  inputs[3] = {&f.views[3].camera, f.views[3].eo, &f.keypoints[3]};
  inputs[4] = {&f.views[2].camera, f.views[2].eo, &f.keypoints[2]};
  const ImageSource source = [&f](ImageId id) {
    return id == 3   ? f.views[3].image
           : id == 4 ? f.views[2].image
                     : f.views[id - 1].image;
  };
  AreaMatchingOptions options;
  options.num_threads = 1;
  options.max_rounds = 1;
  auto in_image_4 = [](const std::vector<AreaMatch>& matches) {
    std::vector<std::pair<int, Eigen::Vector2d>> out;
    for (const AreaMatch& m : matches) {
      if (m.image_id == 4) out.emplace_back(m.point, m.pixel);
    }
    return out;
  };
  const auto together =
      in_image_4(MatchTracksByArea(f.points, inputs, source, options));
  options.num_threads = 2;
  const auto two_threads =
      in_image_4(MatchTracksByArea(f.points, inputs, source, options));
  inputs.erase(3);
  options.num_threads = 1;
  const auto alone =
      in_image_4(MatchTracksByArea(f.points, inputs, source, options));
  ASSERT_GT(alone.size(), 150u);
  EXPECT_EQ(together, alone);
  EXPECT_EQ(two_threads, alone);
}

TEST(MatchTracksByArea, TriesTheSecondReferenceWhereTheFirstFails) {
  AreaFixture f;
  // View 1 sees another ground (an occlusion, a change): its patches find
  // nothing, and the searches it would serve must fall back to view 0.
  f.views[1].image =
      f.other_scene.Render(f.views[1].camera, f.views[1].eo, 1.0, 6).image;
  AreaMatchingOptions options;
  options.max_rounds = 1;
  AreaMatchingReport report;
  const std::vector<AreaMatch> matches = MatchTracksByArea(
      f.points, f.Inputs({0, 1, 2, 3}), f.Source(), options, &report);
  for (int view : {2, 3}) {
    const Accuracy a = AccuracyIn(f, matches, view);
    SCOPED_TRACE("view " + std::to_string(view) + ": " +
                 std::to_string(a.found) + " of " + std::to_string(a.visible));
    EXPECT_GE(a.found, 0.9 * a.visible);
    EXPECT_LT(a.rms_px, 0.1);
  }
  for (const AreaMatch& m : matches) EXPECT_EQ(m.reference_image_id, 1u);
}

TEST(MatchTracksByArea, MatchesCoarseFeaturesOnTheirPyramidLevel) {
  AreaFixture f;
  // Detail only at a coarse scale (blur sigma 3 px), as SIFT reports with
  // keypoints of scale 10 px: templates every 4 px (level 2).
  for (SyntheticView& v : f.views) {
    cv::GaussianBlur(v.image, v.image, cv::Size(), 3.0);
  }
  for (std::vector<Keypoint>& image : f.keypoints) {
    for (Keypoint& kp : image) kp.scale_px = 10.0f;
  }
  AreaMatchingReport report;
  const std::vector<AreaMatch> matches =
      MatchTracksByArea(f.points,
                        f.Inputs({0, 1, 2, 3}),
                        f.Source(),
                        AreaMatchingOptions(),
                        &report);
  for (int view : {2, 3}) {
    const Accuracy a = AccuracyIn(f, matches, view);
    SCOPED_TRACE("view " + std::to_string(view) + ": " +
                 std::to_string(a.found) + " of " + std::to_string(a.visible) +
                 " found, RMS " + std::to_string(a.rms_px) + " px");
    // The margin of a level-2 template is 4 x larger: fewer are visible.
    EXPECT_GE(a.found, 0.5 * a.visible);
    EXPECT_GT(a.found, 100);
    EXPECT_LT(a.rms_px, 0.2);
    EXPECT_LT(a.max_px, 0.6);
  }
  for (const AreaMatch& m : matches) {
    EXPECT_GT(m.scale_px, 7.0f);  // the reference's scale, in the target
    EXPECT_LT(m.scale_px, 14.0f);
  }
}

TEST(MatchTracksByArea, FindsNothingWhereTheGroundIsDifferent) {
  const AreaFixture f;
  AreaMatchingOptions options;
  AreaMatchingReport report;
  const std::vector<AreaMatch> matches = MatchTracksByArea(
      f.points, f.Inputs({0, 1, 4}), f.Source(), options, &report);
  EXPECT_GT(report.num_searches, 150);
  // Uncorrelated texture: at most a chance hit in a hundred searches.
  EXPECT_LE(matches.size(), report.num_searches / 100u);
  EXPECT_GT(report.num_low_correlation + report.num_ambiguous +
                report.num_not_converged,
            0.9 * report.num_searches);
}

TEST(MatchTracksByArea, SkipsFlatPatchesAndUnreadableImages) {
  AreaFixture f;
  // View 0's and 1's patches flattened: no texture to match.
  f.views[0].image.setTo(100);
  f.views[1].image.setTo(100);
  AreaMatchingReport report;
  EXPECT_TRUE(MatchTracksByArea(f.points,
                                f.Inputs({0, 1, 2}),
                                f.Source(),
                                AreaMatchingOptions(),
                                &report)
                  .empty());
  EXPECT_EQ(report.num_textureless, report.num_searches);
  EXPECT_GT(report.num_searches, 150);
  const ImageSource none = [](ImageId) { return cv::Mat(); };
  EXPECT_TRUE(
      MatchTracksByArea(
          f.points, f.Inputs({0, 1, 2}), none, AreaMatchingOptions(), &report)
          .empty());
  // The target and the references its searches use (view 0, maybe view 1).
  EXPECT_GE(report.num_unreadable_images, 2);
  EXPECT_LE(report.num_unreadable_images, 3);
  EXPECT_EQ(report.num_added, 0);
}

TEST(AddAreaMatches, AppendsKeypointsAndTrackElements) {
  const AreaFixture f;
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  keypoints[3] = {Keypoint()};
  const std::vector<AreaMatch> matches = {
      {1, 3, Eigen::Vector2d(10.5, 20.25), 0.9, 1},
      {1, 4, Eigen::Vector2d(7.0, 8.0), 0.9, 1}};
  const std::vector<FeatureTrack> tracks =
      AddAreaMatches(f.points, matches, &keypoints);
  ASSERT_EQ(tracks.size(), f.points.size());
  ASSERT_EQ(tracks[1].elements.size(), 4u);
  EXPECT_EQ(tracks[0].elements.size(), 2u);
  EXPECT_EQ(tracks[1].elements[2].image_id, 3u);
  EXPECT_EQ(tracks[1].elements[2].point2d_index, 1u);
  EXPECT_EQ(tracks[1].elements[3].point2d_index, 0u);
  EXPECT_FLOAT_EQ(keypoints[3][1].x_px, 10.5f);
  EXPECT_FLOAT_EQ(keypoints[3][1].y_px, 20.25f);
  EXPECT_FLOAT_EQ(keypoints[4][0].y_px, 8.0f);
}

TEST(AreaMatchingOptions, Check) {
  EXPECT_TRUE(AreaMatchingOptions().Check());
  AreaMatchingOptions o;
  o.min_correlation = 1.5;
  EXPECT_FALSE(o.Check());
  o = AreaMatchingOptions();
  o.max_affine_scale = 0.5;
  EXPECT_FALSE(o.Check());
  o = AreaMatchingOptions();
  o.patch_radius_px = 1;
  EXPECT_FALSE(o.Check());
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// Track completion against a constructed truth: every keypoint is the
// projection of a known ground point (or a known distractor), so each
// observation the completion adds can be checked to be the same point.
#include "matching/track_completion.h"

#include "core/camera.h"
#include "core/scene.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <vector>

namespace aat {
namespace {

constexpr int kImages = 4;
constexpr int kPoints = 60;

// Four nadir cameras 60 m apart in a row at 500 m, all seeing a 60 x 60 m
// patch of ground; kPoints ground points, each with a descriptor of its own.
struct CompletionFixture {
  Camera camera;
  std::vector<ExteriorOrientation> eos;
  std::vector<std::vector<Keypoint>> keypoints;
  std::vector<std::vector<std::array<uint8_t, 128>>> descriptor_rows;
  // Truth: the ground point of every keypoint (-1 for a distractor).
  std::vector<std::vector<int>> point_of_keypoint;
  // The keypoint of ground point p in image i, -1 when not detected there.
  std::vector<std::vector<int>> keypoint_of_point;
  std::vector<std::array<uint8_t, 128>> point_descriptor;
  std::vector<Eigen::Vector3d> points;
  std::mt19937 rng{5};

  CompletionFixture() {
    camera.width_px = 2000;
    camera.height_px = 2000;
    camera.pixel_pitch_mm = 0.005;
    camera.camera_constant_mm = 10.0;  // f = 2000 px, 0.25 m per px
    for (int i = 0; i < kImages; ++i) {
      ExteriorOrientation eo;
      eo.center_in_mapping = Eigen::Vector3d(60.0 * i - 90.0, 0.0, 500.0);
      eos.push_back(eo);
    }
    keypoints.resize(kImages);
    descriptor_rows.resize(kImages);
    point_of_keypoint.resize(kImages);
    keypoint_of_point.assign(kImages, std::vector<int>(kPoints, -1));
    std::uniform_real_distribution<double> xy(-30.0, 30.0), z(0.0, 5.0);
    for (int p = 0; p < kPoints; ++p) {
      points.emplace_back(xy(rng), xy(rng), z(rng));
      point_descriptor.push_back(RandomDescriptor());
    }
  }

  // Sparse, as SIFT's: a third of the bins set.
  std::array<uint8_t, 128> RandomDescriptor() {
    std::uniform_int_distribution<int> v(0, 120);
    std::bernoulli_distribution set(1.0 / 3.0);
    std::array<uint8_t, 128> d;
    for (uint8_t& x : d) x = static_cast<uint8_t>(set(rng) ? v(rng) : 0);
    return d;
  }
  // The descriptor of point p as another image sees it (a few grey levels
  // of noise per bin).
  std::array<uint8_t, 128> Seen(int p) {
    std::uniform_int_distribution<int> noise(-4, 4);
    std::array<uint8_t, 128> d = point_descriptor[p];
    for (uint8_t& x : d)
      x = static_cast<uint8_t>(std::clamp(x + noise(rng), 0, 255));
    return d;
  }
  Eigen::Vector2d Pixel(int i, const Eigen::Vector3d& x) const {
    Eigen::Vector2d xy_mm;
    EXPECT_TRUE(camera.Project(eos[i].CameraFromMapping(x), &xy_mm));
    return camera.PixelFromImage(xy_mm);
  }
  uint32_t AddKeypoint(int i,
                       const Eigen::Vector2d& pixel,
                       const std::array<uint8_t, 128>& descriptor,
                       int point) {
    Keypoint kp;
    kp.x_px = static_cast<float>(pixel.x());
    kp.y_px = static_cast<float>(pixel.y());
    keypoints[i].push_back(kp);
    descriptor_rows[i].push_back(descriptor);
    point_of_keypoint[i].push_back(point);
    const uint32_t k = static_cast<uint32_t>(keypoints[i].size() - 1);
    if (point >= 0) keypoint_of_point[i][point] = static_cast<int>(k);
    return k;
  }
  // Detected: the projection plus a fifth of a pixel of noise.
  uint32_t Detect(int i, int p) {
    std::normal_distribution<double> n(0.0, 0.2);
    return AddKeypoint(
        i, Pixel(i, points[p]) + Eigen::Vector2d(n(rng), n(rng)), Seen(p), p);
  }
  cv::Mat Descriptors(ImageId id) const {
    const auto& rows = descriptor_rows[id - 1];
    cv::Mat d(static_cast<int>(rows.size()), 128, CV_8UC1);
    for (int r = 0; r < d.rows; ++r) {
      std::copy(rows[r].begin(), rows[r].end(), d.ptr<uint8_t>(r));
    }
    return d;
  }
  std::map<ImageId, TriangulationInput> Inputs() const {
    std::map<ImageId, TriangulationInput> inputs;
    for (int i = 0; i < kImages; ++i) {
      inputs[i + 1] = TriangulationInput{&camera, eos[i], &keypoints[i]};
    }
    return inputs;
  }
  FeatureTrack Track(int p, const std::vector<int>& images) const {
    FeatureTrack t;
    for (int i : images) {
      t.elements.push_back({static_cast<ImageId>(i + 1),
                            static_cast<uint32_t>(keypoint_of_point[i][p])});
    }
    return t;
  }
};

TrackCompletionOptions On() {
  TrackCompletionOptions options;
  options.enabled = true;
  return options;
}

// Every element of the completed tracks is a keypoint of one ground point.
void ExpectEveryTrackIsOnePoint(const CompletionFixture& f,
                                const std::vector<FeatureTrack>& tracks) {
  for (const FeatureTrack& t : tracks) {
    std::set<int> truth;
    std::set<ImageId> seen;
    for (const TrackElement& e : t.elements) {
      truth.insert(f.point_of_keypoint[e.image_id - 1][e.point2d_index]);
      EXPECT_TRUE(seen.insert(e.image_id).second) << "image twice in a track";
    }
    EXPECT_EQ(truth.size(), 1u);
    EXPECT_EQ(truth.count(-1), 0u) << "a distractor joined a track";
  }
}

TEST(CompleteTracks, AddsTheMissingObservationsAndMergesSplitTracks) {
  CompletionFixture f;
  // Every point is detected in every image; distractors at random.
  for (int i = 0; i < kImages; ++i) {
    for (int p = 0; p < kPoints; ++p) f.Detect(i, p);
    std::uniform_real_distribution<double> u(0.0, 1999.0);
    for (int k = 0; k < 400; ++k) {
      f.AddKeypoint(
          i, Eigen::Vector2d(u(f.rng), u(f.rng)), f.RandomDescriptor(), -1);
    }
  }
  // Points 0..29: tracks in images 0, 1 only. Points 30..59: split into a
  // track in images 0, 1 and another in images 2, 3 (the pairwise matching
  // never linked 1 with 2).
  std::vector<FeatureTrack> tracks;
  for (int p = 0; p < kPoints; ++p) {
    tracks.push_back(f.Track(p, {0, 1}));
    if (p >= 30) tracks.push_back(f.Track(p, {2, 3}));
  }
  const auto inputs = f.Inputs();
  const std::vector<TriangulatedTrack> points =
      TriangulateTracks(tracks, inputs, TriangulationOptions());
  ASSERT_EQ(points.size(), tracks.size());
  TrackCompletionReport report;
  const std::vector<FeatureTrack> completed = CompleteTracks(
      points,
      inputs,
      [&f](ImageId id) { return f.Descriptors(id); },
      On(),
      &report);
  ExpectEveryTrackIsOnePoint(f, completed);
  // One four-ray track per point: 60 added observations (30 points x 2
  // images), 30 merges.
  ASSERT_EQ(completed.size(), static_cast<size_t>(kPoints));
  for (const FeatureTrack& t : completed) EXPECT_EQ(t.elements.size(), 4u);
  EXPECT_EQ(report.num_added, 60);
  EXPECT_EQ(report.num_merged, 30);
  EXPECT_DOUBLE_EQ(report.mean_length_before, 2.0);
  EXPECT_DOUBLE_EQ(report.mean_length_after, 4.0);
}

TEST(CompleteTracks, RefusesDissimilarAmbiguousAndFarCandidates) {
  CompletionFixture f;
  for (int p = 0; p < kPoints; ++p) {
    f.Detect(0, p);
    f.Detect(1, p);
  }
  std::normal_distribution<double> n(0.0, 0.2);
  for (int p = 0; p < kPoints; ++p) {
    const Eigen::Vector2d at = f.Pixel(2, f.points[p]);
    switch (p % 4) {
      case 0:  // detected: must be added
        f.Detect(2, p);
        break;
      case 1:  // not detected, a dissimilar keypoint 1.5 px away
        f.AddKeypoint(
            2, at + Eigen::Vector2d(1.5, 0.0), f.RandomDescriptor(), -1);
        break;
      case 2:  // repetitive texture: two look-alikes within the radius
        f.AddKeypoint(2, at + Eigen::Vector2d(-1.5, 0.5), f.Seen(p), -1);
        f.AddKeypoint(2, at + Eigen::Vector2d(1.5, -0.5), f.Seen(p), -1);
        break;
      case 3:  // the look-alike is 12 px away: outside the radius
        f.AddKeypoint(2, at + Eigen::Vector2d(12.0, 0.0), f.Seen(p), -1);
        break;
    }
  }
  std::vector<FeatureTrack> tracks;
  for (int p = 0; p < kPoints; ++p) tracks.push_back(f.Track(p, {0, 1}));
  const auto inputs = f.Inputs();
  const auto points = TriangulateTracks(tracks, inputs, TriangulationOptions());
  ASSERT_EQ(points.size(), tracks.size());
  TrackCompletionReport report;
  const auto completed = CompleteTracks(
      points,
      inputs,
      [&f](ImageId id) { return f.Descriptors(id); },
      On(),
      &report);
  ExpectEveryTrackIsOnePoint(f, completed);
  EXPECT_EQ(report.num_added, kPoints / 4);
  EXPECT_EQ(report.num_merged, 0);
  int three_ray = 0;
  for (const FeatureTrack& t : completed) {
    if (t.elements.size() == 3u) ++three_ray;
  }
  EXPECT_EQ(three_ray, kPoints / 4);

  // Disabled: the tracks as given.
  TrackCompletionOptions off;
  off.enabled = false;
  const auto unchanged = CompleteTracks(
      points, inputs, [&f](ImageId id) { return f.Descriptors(id); }, off);
  ASSERT_EQ(unchanged.size(), tracks.size());
  for (size_t i = 0; i < tracks.size(); ++i) {
    EXPECT_EQ(unchanged[i].elements, tracks[i].elements);
  }
}

TEST(TrackCompletionOptions, Check) {
  EXPECT_TRUE(TrackCompletionOptions().Check());
  TrackCompletionOptions o;
  o.max_search_radius_px = 1.0;  // below the minimum
  EXPECT_FALSE(o.Check());
  o = TrackCompletionOptions();
  o.max_ratio = 1.5;
  EXPECT_FALSE(o.Check());
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The extract and match items of a distributed run (matching/
// remote_stages.h) against the same work done in one process: a worker's
// handler, fed only the bytes MatchInputs makes, must give exactly the
// result of MatchImagePair on rank 0 (same seeds), also after the images it
// held have been dropped and sent again; the extraction handler exactly
// ExtractFeatures' features, and an unreadable image its error.
#include "matching/remote_stages.h"

#include "core/distributed.h"
#include "matching/synthetic_views.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <map>
#include <random>
#include <vector>

namespace aat {
namespace {

using testing::SyntheticPlaneScene;
using testing::SyntheticView;

bool SameFeatures(const FeatureSet& a, const FeatureSet& b) {
  if (a.width_px != b.width_px || a.height_px != b.height_px ||
      a.size() != b.size()) {
    return false;
  }
  for (size_t i = 0; i < a.size(); ++i) {
    const Keypoint &p = a.keypoints[i], &q = b.keypoints[i];
    if (p.x_px != q.x_px || p.y_px != q.y_px || p.scale_px != q.scale_px ||
        p.orientation_rad != q.orientation_rad || p.response != q.response) {
      return false;
    }
  }
  return a.descriptors.size() == b.descriptors.size() &&
         a.descriptors.type() == b.descriptors.type() &&
         cv::countNonZero(a.descriptors != b.descriptors) == 0;
}

class RemoteStagesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SyntheticPlaneScene scene;
    const Camera camera = SyntheticPlaneScene::MakeCamera();
    const Eigen::Vector3d centres[3] = {
        {0, 0, 500}, {150, 5, 505}, {70, 120, 498}};
    FeatureExtractionOptions options;
    options.max_num_features = 1500;
    views_ = new std::vector<SyntheticView>;
    features_ = new std::vector<FeatureSet>;
    for (int k = 0; k < 3; ++k) {
      views_->push_back(scene.Render(
          camera,
          SyntheticPlaneScene::MakeEo(centres[k], 0.5 * k, -0.3 * k, 1.0 * k)));
      features_->push_back(ExtractFeatures(views_->back().image, options));
    }
  }
  static void TearDownTestSuite() {
    delete views_;
    delete features_;
  }
  static std::vector<SyntheticView>* views_;
  static std::vector<FeatureSet>* features_;
};
std::vector<SyntheticView>* RemoteStagesTest::views_ = nullptr;
std::vector<FeatureSet>* RemoteStagesTest::features_ = nullptr;

TEST_F(RemoteStagesTest, WorkersMatchExactlyAsRankZeroAcrossTheirCaches) {
  // 60 images (more than a worker keeps), image i showing view (i-1) % 3;
  // two workers; 160 pairs of different views in a random order, half of
  // them with a prior.
  constexpr int kImages = 60;
  auto view_of = [](ImageId id) { return (id - 1) % 3; };
  TaskRegistry registry;
  AddWorkspaceTasks(&registry);
  std::unique_ptr<TaskHandler> workers[2] = {registry.at(kMatchTask)(),
                                             registry.at(kMatchTask)()};
  MatchInputs inputs(2);
  MatchingOptions options;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(1, kImages);
  int with_features = 0, without_features = 0, resent = 0, matched = 0;
  std::map<std::pair<int, ImageId>, int> times_sent;
  for (int p = 0; p < 160; ++p) {
    ImageId id1 = pick(rng), id2 = pick(rng);
    while (view_of(id2) == view_of(id1)) id2 = pick(rng);
    if (id1 > id2) std::swap(id1, id2);
    const int worker = static_cast<int>(rng() % 2);
    const SyntheticView &v1 = (*views_)[view_of(id1)],
                        &v2 = (*views_)[view_of(id2)];
    std::optional<EpipolarPrior> prior;
    if (p % 2 == 0) {
      prior = PredictEpipolarGeometry(
          v1.camera, v1.eo, v2.camera, v2.eo, 500.0, -50.0, 50.0, options);
    }
    std::vector<ImageId> asked;
    bool missing = true;
    const std::optional<std::string> input = inputs.Encode(
        worker,
        id1,
        id2,
        v1.camera,
        v2.camera,
        prior ? &*prior : nullptr,
        options,
        [&](ImageId id) -> std::optional<FeatureSet> {
          asked.push_back(id);
          return (*features_)[view_of(id)];
        },
        &missing);
    ASSERT_TRUE(input.has_value());
    EXPECT_FALSE(missing);
    for (const ImageId id : asked) {
      if (times_sent[{worker, id}]++ > 0) ++resent;
    }
    (asked.empty() ? without_features : with_features)++;
    // The worker's answer, through bytes only.
    const PairMatchResult remote =
        DecodeMatchOutput(workers[worker]->Accept(*input)());
    // Rank 0's own.
    const auto m1 =
        PrepareSeeded(id1, v1.camera, (*features_)[view_of(id1)], options);
    const auto m2 =
        PrepareSeeded(id2, v2.camera, (*features_)[view_of(id2)], options);
    cv::theRNG().state = PairSeed(id1, id2);
    const PairMatchResult local =
        MatchImagePair(*m1, *m2, prior ? &*prior : nullptr, options);
    ASSERT_EQ(remote.success, local.success) << "pair " << p;
    EXPECT_EQ(remote.putative, local.putative) << "pair " << p;
    EXPECT_EQ(remote.geometry.inlier_matches, local.geometry.inlier_matches);
    EXPECT_EQ(remote.geometry.config, local.geometry.config);
    EXPECT_EQ(remote.geometry.fundamental, local.geometry.fundamental);
    EXPECT_EQ(remote.geometry.essential, local.geometry.essential);
    EXPECT_EQ(remote.geometry.qvec, local.geometry.qvec);
    EXPECT_EQ(remote.geometry.tvec, local.geometry.tvec);
    EXPECT_EQ(remote.stats.num_putative, local.stats.num_putative);
    EXPECT_EQ(remote.stats.num_inliers, local.stats.num_inliers);
    EXPECT_EQ(remote.guided, local.guided);
    EXPECT_EQ(remote.exhaustive, local.exhaustive);
    matched += local.success;
  }
  // The pairs matched (the comparison is not between two failures), the
  // workers' caches were used, and images dropped from them were sent again.
  EXPECT_GT(matched, 120);
  EXPECT_GT(without_features, 20);
  EXPECT_GT(with_features, 20);
  EXPECT_GT(resent, 0);
}

TEST_F(RemoteStagesTest, AnItemWithAnImageTheWorkerDoesNotHoldIsRefused) {
  TaskRegistry registry;
  AddWorkspaceTasks(&registry);
  const auto worker = registry.at(kMatchTask)();
  MatchInputs inputs(2);
  const SyntheticView &v1 = (*views_)[0], &v2 = (*views_)[1];
  auto features = [&](ImageId id) -> std::optional<FeatureSet> {
    return (*features_)[id - 1];
  };
  bool missing = false;
  // Worker 0's record says it holds images 1 and 2 after this item...
  ASSERT_TRUE(inputs.Encode(0,
                            1,
                            2,
                            v1.camera,
                            v2.camera,
                            nullptr,
                            MatchingOptions(),
                            features,
                            &missing));
  // ...so the next item for it carries no features; a worker that never
  // received the first refuses it rather than matching nothing.
  const auto second = inputs.Encode(0,
                                    1,
                                    2,
                                    v1.camera,
                                    v2.camera,
                                    nullptr,
                                    MatchingOptions(),
                                    features,
                                    &missing);
  ASSERT_TRUE(second);
  EXPECT_THROW(worker->Accept(*second), std::runtime_error);
  // An image without features: nothing is sent, and the record is
  // unchanged (the next item for worker 1 carries both images).
  const auto none = inputs.Encode(
      1,
      1,
      2,
      v1.camera,
      v2.camera,
      nullptr,
      MatchingOptions(),
      [&](ImageId id) -> std::optional<FeatureSet> {
        if (id == 2) return std::nullopt;
        return (*features_)[0];
      },
      &missing);
  EXPECT_FALSE(none);
  EXPECT_TRUE(missing);
  std::vector<ImageId> asked;
  ASSERT_TRUE(inputs.Encode(
      1,
      1,
      2,
      v1.camera,
      v2.camera,
      nullptr,
      MatchingOptions(),
      [&](ImageId id) -> std::optional<FeatureSet> {
        asked.push_back(id);
        return (*features_)[id - 1];
      },
      &missing));
  EXPECT_EQ(asked, (std::vector<ImageId>{1, 2}));
}

TEST_F(RemoteStagesTest, ExtractionOnAWorkerGivesTheSameFeatures) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "aat_remote_stages_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "view.png").string();
  ASSERT_TRUE(cv::imwrite(path, (*views_)[2].image));
  FeatureExtractionOptions options;
  options.max_num_features = 2000;
  TaskRegistry registry;
  AddWorkspaceTasks(&registry);
  const auto worker = registry.at(kExtractTask)();
  const ExtractOutput out =
      DecodeExtractOutput(worker->Accept(EncodeExtractInput(path, options))());
  ASSERT_TRUE(out.features) << out.error;
  EXPECT_GT(out.features->size(), 1000u);
  EXPECT_TRUE(SameFeatures(
      *out.features, ExtractFeatures(ReadImageForExtraction(path), options)));
  // An image that cannot be read: its error, naming the file.
  const ExtractOutput bad = DecodeExtractOutput(worker->Accept(
      EncodeExtractInput((dir / "none.png").string(), options))());
  EXPECT_FALSE(bad.features);
  EXPECT_NE(bad.error.find("none.png"), std::string::npos) << bad.error;
  std::filesystem::remove_all(dir);
}

TEST(RemoteStages, CameraAndFeaturesRoundTrip) {
  Camera c = SyntheticPlaneScene::MakeCamera(3);
  c.k2 = 1e-3;
  c.k3 = -2e-5;
  c.p2 = 3e-6;
  c.sigma.setLinSpaced(1.0, 2.0);
  c.nominal = true;
  c.rolling_shutter_readout_s = 0.03;
  const Camera d = DecodeCamera(EncodeCamera(c));
  EXPECT_EQ(d.camera_id, c.camera_id);
  EXPECT_EQ(d.name, c.name);
  EXPECT_EQ(d.Params(), c.Params());
  EXPECT_EQ(d.pixel_pitch_mm, c.pixel_pitch_mm);
  EXPECT_EQ(d.width_px, c.width_px);
  EXPECT_EQ(d.height_px, c.height_px);
  EXPECT_EQ(d.sigma, c.sigma);
  EXPECT_EQ(d.nominal, c.nominal);
  EXPECT_EQ(d.rolling_shutter_readout_s, c.rolling_shutter_readout_s);
  FeatureSet f;
  f.width_px = 10;
  f.height_px = 20;
  f.keypoints = {{1, 2, 3, 4, 5}, {6, 7, 8, 9, 10}};
  f.descriptors = cv::Mat(2, 128, CV_8UC1);
  cv::randu(f.descriptors, 0, 256);
  EXPECT_TRUE(SameFeatures(DecodeFeatureSet(EncodeFeatureSet(f)), f));
  // Truncated: an error, not a short feature set.
  const std::string bytes = EncodeFeatureSet(f);
  EXPECT_THROW(DecodeFeatureSet(bytes.substr(0, bytes.size() - 1)),
               std::runtime_error);
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "matching/matcher.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "core/logging.h"
#include "matching/features.h"
#include "matching/synthetic_views.h"

namespace aat {
namespace {

using testing::SyntheticPlaneScene;
using testing::SyntheticView;

struct Accuracy {
  int num = 0;
  int num_outliers = 0;  // over 2 px from truth
  double rms_inliers_px = 0.0;
  double rms_all_px = 0.0;
};

// For each match: the true position in image 2 of keypoint 1 (ray onto the
// plane, projected) against keypoint 2.
Accuracy MeasureAccuracy(const SyntheticView& a, const SyntheticView& b,
                         const FeatureSet& fa, const FeatureSet& fb,
                         const std::vector<FeatureMatch>& matches) {
  Accuracy acc;
  double sum_in = 0.0, sum_all = 0.0;
  for (const FeatureMatch& m : matches) {
    const auto truth = SyntheticPlaneScene::TransferPixel(
        a, b, fa.keypoints[m.index1].Pixel());
    if (!truth) continue;
    const double e = (fb.keypoints[m.index2].Pixel() - *truth).norm();
    ++acc.num;
    sum_all += e * e;
    if (e > 2.0) {
      ++acc.num_outliers;
    } else {
      sum_in += e * e;
    }
  }
  if (acc.num > 0) {
    acc.rms_all_px = std::sqrt(sum_all / acc.num);
    acc.rms_inliers_px =
        std::sqrt(sum_in / std::max(1, acc.num - acc.num_outliers));
  }
  return acc;
}

class MatcherTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new SyntheticPlaneScene();
    const Camera camera = SyntheticPlaneScene::MakeCamera();
    // 500 m above the plane (GSD 0.42 m), 200 m base along X: 60 % overlap;
    // a few degrees of tilt and kappa make the mapping non-affine.
    view1_ = new SyntheticView(scene_->Render(
        camera, SyntheticPlaneScene::MakeEo({0, 0, 500}, 1.0, -0.5, 2.0), 1.0,
        1));
    view2_ = new SyntheticView(scene_->Render(
        camera, SyntheticPlaneScene::MakeEo({200, 5, 505}, -1.5, 1.0, -3.0),
        1.0, 2));
  }
  static void TearDownTestSuite() {
    delete view1_;
    delete view2_;
    delete scene_;
  }
  static SyntheticPlaneScene* scene_;
  static SyntheticView* view1_;
  static SyntheticView* view2_;
};
SyntheticPlaneScene* MatcherTest::scene_ = nullptr;
SyntheticView* MatcherTest::view1_ = nullptr;
SyntheticView* MatcherTest::view2_ = nullptr;

TEST(MatchingOptions, Check) {
  EXPECT_TRUE(MatchingOptions().Check());
  auto broken = [](auto modify) {
    MatchingOptions o;
    modify(&o);
    return o.Check();
  };
  EXPECT_FALSE(broken([](auto* o) { o->max_ratio = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_ratio = 1.1; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_trees = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_checks = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_threads = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_guided_neighbours = 1; }));
  EXPECT_FALSE(broken([](auto* o) { o->prior_position_sigma_m = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->prior_attitude_sigma_rad = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_sigmas = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_band_px = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_epipolar_error_px = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->ransac_confidence = 1; }));
  EXPECT_FALSE(broken([](auto* o) { o->ransac_max_iterations = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_num_inliers = 4; }));
}

TEST(NormalizedFromPixel, RoundTrip) {
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  for (const Eigen::Vector2d& pixel :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(600, 450),
        Eigen::Vector2d(1199, 899), Eigen::Vector2d(17.3, 811.9)}) {
    const Eigen::Vector2d n = NormalizedFromPixel(camera, pixel);
    EXPECT_LT((PixelFromNormalized(camera, n) - pixel).norm(), 1e-6);
  }
}

TEST(PredictEpipolarGeometry, TrueCorrespondencesSatisfyPriorE) {
  // With exact EOs every true correspondence lies on the prior epipolar
  // line: |n2^T E n1| / |(E n1)_xy| * f ~ 0.
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  SyntheticView a, b;
  a.camera = b.camera = camera;
  a.eo = SyntheticPlaneScene::MakeEo({0, 0, 500}, 1.0, -0.5, 2.0);
  b.eo = SyntheticPlaneScene::MakeEo({200, 5, 505}, -1.5, 1.0, -3.0);
  const EpipolarPrior prior = PredictEpipolarGeometry(
      camera, a.eo, camera, b.eo, 500.0, -10.0, 10.0, MatchingOptions());
  for (double col = 700; col < 1200; col += 97) {
    for (double row = 0; row < 900; row += 131) {
      const auto p2 = SyntheticPlaneScene::TransferPixel(a, b, {col, row});
      ASSERT_TRUE(p2.has_value());
      const Eigen::Vector2d n1 = NormalizedFromPixel(camera, {col, row});
      const Eigen::Vector2d n2 = NormalizedFromPixel(camera, *p2);
      const Eigen::Vector3d line = prior.essential * n1.homogeneous();
      EXPECT_LT(
          std::abs(n2.homogeneous().dot(line)) / line.head<2>().norm() * 1200.0,
          1e-6);
    }
  }
  // Band: 3 sigma of f sqrt(2 (sa^2 + (sX/D)^2)) + 3 px.
  const double sa = MgonToRad(10.0), sx = 0.1 / 500.0;
  EXPECT_NEAR(prior.band_px,
              3.0 * 1200.0 * std::sqrt(2.0 * (sa * sa + sx * sx)) + 3.0, 1e-9);
}

TEST_F(MatcherTest, GuidedMatchesAreAccurateAgainstTruth) {
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 4000;
  auto t0 = std::chrono::steady_clock::now();
  FeatureSet f1 = ExtractFeatures(view1_->image, extraction);
  FeatureSet f2 = ExtractFeatures(view2_->image, extraction);
  const double extract_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count() /
      2.0;
  MatchingOptions options;
  const MatchableImage m1 = PrepareForMatching(1, view1_->camera, f1, options);
  const MatchableImage m2 = PrepareForMatching(2, view2_->camera, f2, options);
  // Prior EOs off by about their sigma: 0.1 m and 10 mgon.
  ExteriorOrientation eo1 = view1_->eo, eo2 = view2_->eo;
  eo1.center_in_mapping += Eigen::Vector3d(0.08, -0.05, 0.1);
  eo2.mapping_from_camera =
      RotationFromOpk(MgonToRad(8.0), MgonToRad(-6.0), MgonToRad(5.0)) *
      eo2.mapping_from_camera;
  const EpipolarPrior prior = PredictEpipolarGeometry(
      view1_->camera, eo1, view2_->camera, eo2, 500.0, -20.0, 20.0, options);
  const PairMatchResult guided = MatchImagePair(m1, m2, &prior, options);
  const PairMatchResult unguided = MatchImagePair(m1, m2, nullptr, options);
  ASSERT_TRUE(guided.success) << guided.BriefReport();
  ASSERT_TRUE(unguided.success) << unguided.BriefReport();
  const Accuracy putative =
      MeasureAccuracy(*view1_, *view2_, f1, f2, guided.putative);
  const Accuracy verified =
      MeasureAccuracy(*view1_, *view2_, f1, f2, guided.geometry.inlier_matches);
  const Accuracy verified_unguided = MeasureAccuracy(
      *view1_, *view2_, f1, f2, unguided.geometry.inlier_matches);
  LOG(WARNING) << "extraction " << extract_s << " s/image, " << f1.size() << "/"
               << f2.size() << " keypoints";
  LOG(WARNING) << "guided: " << guided.BriefReport();
  LOG(WARNING) << "unguided: " << unguided.BriefReport();
  LOG(WARNING) << "putative guided: n " << putative.num << " outliers "
               << putative.num_outliers << " rms(in) "
               << putative.rms_inliers_px;
  LOG(WARNING) << "verified guided: n " << verified.num << " outliers "
               << verified.num_outliers << " rms(in) "
               << verified.rms_inliers_px << " rms(all) "
               << verified.rms_all_px;
  LOG(WARNING) << "verified unguided: n " << verified_unguided.num
               << " outliers " << verified_unguided.num_outliers << " rms(in) "
               << verified_unguided.rms_inliers_px;
  // The targets: RMS <= 0.2 px, < 0.5 % over 2 px after
  // verification.
  EXPECT_GT(verified.num, 500);
  EXPECT_LE(verified.rms_inliers_px, 0.2);
  EXPECT_LT(verified.num_outliers, 0.005 * verified.num);
  // Guidance does not lose correct matches nor add wrong ones, and its
  // putative set is nearly clean before any verification.
  EXPECT_GE(verified.num, 0.95 * verified_unguided.num);
  EXPECT_LE(verified.num_outliers, verified_unguided.num_outliers + 5);
  EXPECT_LT(putative.num_outliers, 0.01 * putative.num);
}

TEST_F(MatcherTest, ReducedLevelDetectionWithRefinement) {
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 4000;
  extraction.detection_level = 1;
  FeatureSet f1 = ExtractFeatures(view1_->image, extraction);
  FeatureSet f2 = ExtractFeatures(view2_->image, extraction);
  MatchingOptions options;
  const MatchableImage m1 = PrepareForMatching(1, view1_->camera, f1, options);
  const MatchableImage m2 = PrepareForMatching(2, view2_->camera, f2, options);
  const PairMatchResult result = MatchImagePair(m1, m2, nullptr, options);
  ASSERT_TRUE(result.success) << result.BriefReport();
  const Accuracy verified =
      MeasureAccuracy(*view1_, *view2_, f1, f2, result.geometry.inlier_matches);
  LOG(WARNING) << "level 1: " << f1.size() << " keypoints; "
               << result.BriefReport() << "; rms(in) "
               << verified.rms_inliers_px << " outliers "
               << verified.num_outliers;
  EXPECT_GT(verified.num, 200);
  EXPECT_LE(verified.rms_inliers_px, 0.3);
  EXPECT_LT(verified.num_outliers, 0.005 * verified.num + 1);
}

TEST_F(MatcherTest, WrongPriorFindsNothingInsideTheBand) {
  // A prior rotated by 2 degrees (far outside a 3-sigma band of 10 mgon)
  // leaves few candidates and the pair fails or keeps only a few matches.
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 2000;
  MatchingOptions options;
  const MatchableImage m1 = PrepareForMatching(
      1, view1_->camera, ExtractFeatures(view1_->image, extraction), options);
  const MatchableImage m2 = PrepareForMatching(
      2, view2_->camera, ExtractFeatures(view2_->image, extraction), options);
  ExteriorOrientation eo2 = view2_->eo;
  eo2.mapping_from_camera =
      RotationFromOpk(0.035, 0.0, 0.0) * eo2.mapping_from_camera;
  const EpipolarPrior prior =
      PredictEpipolarGeometry(view1_->camera, view1_->eo, view2_->camera, eo2,
                              500.0, -20.0, 20.0, options);
  const PairMatchResult result = MatchImagePair(m1, m2, &prior, options);
  const PairMatchResult good = MatchImagePair(m1, m2, nullptr, options);
  EXPECT_LT(result.stats.num_inliers, 0.1 * good.stats.num_inliers)
      << result.BriefReport();
}

}  // namespace
}  // namespace aat

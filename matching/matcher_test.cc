// SPDX-License-Identifier: BSD-3-Clause
#include "matching/matcher.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/units.h"
#include "matching/features.h"
#include "matching/synthetic_views.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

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
Accuracy MeasureAccuracy(const SyntheticView& a,
                         const SyntheticView& b,
                         const FeatureSet& fa,
                         const FeatureSet& fb,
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
    view1_ = new SyntheticView(
        scene_->Render(camera,
                       SyntheticPlaneScene::MakeEo({0, 0, 500}, 1.0, -0.5, 2.0),
                       1.0,
                       1));
    view2_ = new SyntheticView(scene_->Render(
        camera,
        SyntheticPlaneScene::MakeEo({200, 5, 505}, -1.5, 1.0, -3.0),
        1.0,
        2));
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
  EXPECT_FALSE(broken([](auto* o) { o->max_guided_band_share = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_guided_band_share = 1.1; }));
}

TEST(NormalizedFromPixel, RoundTrip) {
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0, 0),
                                       Eigen::Vector2d(600, 450),
                                       Eigen::Vector2d(1199, 899),
                                       Eigen::Vector2d(17.3, 811.9)}) {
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
              3.0 * 1200.0 * std::sqrt(2.0 * (sa * sa + sx * sx)) + 3.0,
              1e-9);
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
  const EpipolarPrior prior = PredictEpipolarGeometry(view1_->camera,
                                                      view1_->eo,
                                                      view2_->camera,
                                                      eo2,
                                                      500.0,
                                                      -20.0,
                                                      20.0,
                                                      options);
  // The guided search alone (MatchImagePair falls back to the exhaustive
  // search, see WrongHeadingFallsBackToExhaustiveSearch).
  const TwoViewGeometry result = VerifyMatches(
      m1, m2, MatchDescriptors(m1, m2, &prior, options, nullptr), options);
  const PairMatchResult good = MatchImagePair(m1, m2, nullptr, options);
  EXPECT_LT(result.inlier_matches.size(), 0.1 * good.stats.num_inliers);
}

TEST(PriorGuidanceApplies, BandAgainstTheShorterImageSide) {
  // 1200 x 900 px, f = 1200 px, D = 500 m: band = 3 f sqrt(2 (sa^2 +
  // (sX/D)^2)) + 3 px against 0.1 * 900 = 90 px.
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  const ExteriorOrientation eo1 =
      SyntheticPlaneScene::MakeEo({0, 0, 500}, 0, 0, 0);
  const ExteriorOrientation eo2 =
      SyntheticPlaneScene::MakeEo({200, 0, 500}, 0, 0, 0);
  MatchingOptions options;  // 10 mgon, 0.1 m: band 4.3 px
  EXPECT_TRUE(PriorGuidanceApplies(
      PredictEpipolarGeometry(camera, eo1, camera, eo2, 500, -20, 20, options),
      camera,
      camera,
      options));
  // Consumer-grade attitude, 3 deg: band 3 * 1200 * sqrt(2) * 0.05236 + 3 =
  // 269.6 px.
  options.prior_attitude_sigma_rad = DegToRad(3.0);
  const EpipolarPrior consumer =
      PredictEpipolarGeometry(camera, eo1, camera, eo2, 500, -20, 20, options);
  EXPECT_NEAR(consumer.band_px, 269.6, 0.1);
  EXPECT_FALSE(PriorGuidanceApplies(consumer, camera, camera, options));
  // A band of 269.6 px is 0.2996 of 900 px.
  options.max_guided_band_share = 0.30;
  EXPECT_TRUE(PriorGuidanceApplies(consumer, camera, camera, options));
  options.max_guided_band_share = 0.29;
  EXPECT_FALSE(PriorGuidanceApplies(consumer, camera, camera, options));
  options.max_guided_band_share = 1.0;
  options.use_prior_guidance = false;
  EXPECT_FALSE(PriorGuidanceApplies(consumer, camera, camera, options));
}

// The exhaustive search against a plain double loop over all descriptor
// pairs with integer distances: the same mutual nearest neighbours, ratio
// test and maximum angle, match for match.
TEST_F(MatcherTest, ExhaustiveSearchIsTheExactNearestNeighbour) {
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 1500;
  MatchingOptions options;
  const MatchableImage m1 = PrepareForMatching(
      1, view1_->camera, ExtractFeatures(view1_->image, extraction), options);
  const MatchableImage m2 = PrepareForMatching(
      2, view2_->camera, ExtractFeatures(view2_->image, extraction), options);
  const int n1 = static_cast<int>(m1.features.size());
  const int n2 = static_cast<int>(m2.features.size());
  ASSERT_GT(n1, 1000);
  ASSERT_GT(n2, 1000);
  std::vector<int64_t> d(static_cast<size_t>(n1) * n2);
  for (int i = 0; i < n1; ++i) {
    const uint8_t* a = m1.features.descriptors.ptr<uint8_t>(i);
    for (int j = 0; j < n2; ++j) {
      const uint8_t* b = m2.features.descriptors.ptr<uint8_t>(j);
      int64_t sum = 0;
      for (int k = 0; k < 128; ++k) sum += (a[k] - b[k]) * (a[k] - b[k]);
      d[static_cast<size_t>(i) * n2 + j] = sum;
    }
  }
  const double max_d2 =
      2.0 * 512.0 * 512.0 * (1.0 - std::cos(options.max_descriptor_angle_rad));
  const double ratio2 = options.max_ratio * options.max_ratio;
  // Best of `count` distances dist(k), the lowest index on ties; -1 when it
  // fails the maximum distance or the ratio test.
  auto best = [&](int count, auto dist) {
    int first = -1;
    for (int k = 0; k < count; ++k) {
      if (first < 0 || dist(k) < dist(first)) first = k;
    }
    int64_t second = std::numeric_limits<int64_t>::max();
    for (int k = 0; k < count; ++k) {
      if (k != first) second = std::min(second, dist(k));
    }
    if (dist(first) > max_d2 || !(dist(first) < ratio2 * second)) return -1;
    return first;
  };
  std::vector<FeatureMatch> truth;
  for (int i = 0; i < n1; ++i) {
    const int j = best(n2, [&](int k) { return d[size_t(i) * n2 + k]; });
    if (j < 0) continue;
    if (best(n1, [&](int k) { return d[size_t(k) * n2 + j]; }) != i) continue;
    truth.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j)});
  }
  PairMatchStats stats;
  const std::vector<FeatureMatch> matches =
      MatchDescriptors(m1, m2, nullptr, options, &stats);
  ASSERT_GT(truth.size(), 300u);
  EXPECT_EQ(matches, truth);
  EXPECT_EQ(stats.num_putative, static_cast<int>(truth.size()));
  EXPECT_EQ(stats.num_no_candidate + stats.num_ratio_rejected +
                stats.num_mutual_rejected + stats.num_putative,
            n1);
  // Deterministic: a second search gives the same matches.
  EXPECT_EQ(MatchDescriptors(m1, m2, nullptr, options, nullptr), matches);
}

TEST_F(MatcherTest, ExhaustiveMatchesAreAccurateAgainstTruth) {
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 4000;
  FeatureSet f1 = ExtractFeatures(view1_->image, extraction);
  FeatureSet f2 = ExtractFeatures(view2_->image, extraction);
  MatchingOptions options;
  const MatchableImage m1 = PrepareForMatching(1, view1_->camera, f1, options);
  const MatchableImage m2 = PrepareForMatching(2, view2_->camera, f2, options);
  const PairMatchResult result = MatchImagePair(m1, m2, nullptr, options);
  ASSERT_TRUE(result.success) << result.BriefReport();
  EXPECT_TRUE(result.exhaustive);
  EXPECT_FALSE(result.guided);
  const Accuracy putative =
      MeasureAccuracy(*view1_, *view2_, f1, f2, result.putative);
  const Accuracy verified =
      MeasureAccuracy(*view1_, *view2_, f1, f2, result.geometry.inlier_matches);
  LOG(WARNING) << "exhaustive: " << result.BriefReport() << "; putative "
               << putative.num << " outliers " << putative.num_outliers
               << "; verified rms(in) " << verified.rms_inliers_px
               << " outliers " << verified.num_outliers;
  // As the guided search (GuidedMatchesAreAccurateAgainstTruth): RMS <= 0.2
  // px, < 0.5 % over 2 px after verification; before it, the ratio test and
  // cross check leave few wrong matches over the whole image.
  EXPECT_GT(verified.num, 500);
  EXPECT_LE(verified.rms_inliers_px, 0.2);
  EXPECT_LT(verified.num_outliers, 0.005 * verified.num);
  EXPECT_LT(putative.num_outliers, 0.1 * putative.num);
}

TEST_F(MatcherTest, WrongHeadingFallsBackToExhaustiveSearch) {
  // Image 2's prior heading off by 180 deg (a strip flown backwards with
  // the metadata of the direction of travel), its band narrow: the guided
  // attempt fails and the exhaustive search finds the pair's true matches.
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 4000;
  FeatureSet f1 = ExtractFeatures(view1_->image, extraction);
  FeatureSet f2 = ExtractFeatures(view2_->image, extraction);
  MatchingOptions options;
  const MatchableImage m1 = PrepareForMatching(1, view1_->camera, f1, options);
  const MatchableImage m2 = PrepareForMatching(2, view2_->camera, f2, options);
  ExteriorOrientation eo2 = view2_->eo;
  eo2.mapping_from_camera =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      eo2.mapping_from_camera;
  const EpipolarPrior prior = PredictEpipolarGeometry(view1_->camera,
                                                      view1_->eo,
                                                      view2_->camera,
                                                      eo2,
                                                      500.0,
                                                      -20.0,
                                                      20.0,
                                                      options);
  ASSERT_TRUE(PriorGuidanceApplies(prior, m1.camera, m2.camera, options));
  const PairMatchResult result = MatchImagePair(m1, m2, &prior, options);
  ASSERT_TRUE(result.success) << result.BriefReport();
  EXPECT_TRUE(result.guided);
  EXPECT_TRUE(result.exhaustive);
  const Accuracy verified =
      MeasureAccuracy(*view1_, *view2_, f1, f2, result.geometry.inlier_matches);
  EXPECT_GT(verified.num, 300);
  EXPECT_LE(verified.rms_inliers_px, 0.2);
  EXPECT_LT(verified.num_outliers, 0.005 * verified.num);
  // The same as without any prior.
  const PairMatchResult unguided = MatchImagePair(m1, m2, nullptr, options);
  EXPECT_EQ(result.geometry.inlier_matches, unguided.geometry.inlier_matches);
}

}  // namespace
}  // namespace aat

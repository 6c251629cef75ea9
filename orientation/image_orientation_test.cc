// SPDX-License-Identifier: BSD-3-Clause
#include "orientation/image_orientation.h"

#include "adjustment/synthetic_block_for_tests.h"
#include "core/units.h"
#include "orientation/datum.h"
#include "orientation/model_comparison.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <iostream>
#include <random>

namespace aat {
namespace {

// The synthetic block's tie measurements as keypoints and pairwise matches
// (the matcher's output), with `outlier_share` of wrong matches per pair.
struct SyntheticMatches {
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  std::vector<PairMatches> pairs;
};

SyntheticMatches MatchesOf(const testing::SyntheticBlock& block,
                           double outlier_share,
                           unsigned seed = 3) {
  SyntheticMatches out;
  const Camera& camera = block.project.cameras.at(1);
  // point id -> (image, keypoint index)
  std::map<PointId, std::vector<std::pair<ImageId, uint32_t>>> seen;
  for (const ImageMeasurement& m : block.tie_measurements) {
    std::vector<Keypoint>& kps = out.keypoints[m.image_id];
    const Eigen::Vector2d px = camera.PixelFromImage(m.xy_mm);
    Keypoint k;
    k.x_px = static_cast<float>(px.x());
    k.y_px = static_cast<float>(px.y());
    seen[m.point_id].emplace_back(m.image_id,
                                  static_cast<uint32_t>(kps.size()));
    kps.push_back(k);
  }
  std::map<std::pair<ImageId, ImageId>, std::vector<FeatureMatch>> by_pair;
  for (const auto& [id, obs] : seen) {
    for (size_t i = 0; i < obs.size(); ++i) {
      for (size_t j = i + 1; j < obs.size(); ++j) {
        by_pair[{obs[i].first, obs[j].first}].push_back(
            {obs[i].second, obs[j].second});
      }
    }
  }
  std::mt19937 rng(seed);
  for (auto& [ids, matches] : by_pair) {
    const size_t n1 = out.keypoints[ids.first].size();
    const size_t n2 = out.keypoints[ids.second].size();
    const int wrong = static_cast<int>(outlier_share * matches.size());
    for (int w = 0; w < wrong; ++w) {
      matches.push_back({static_cast<uint32_t>(rng() % n1),
                         static_cast<uint32_t>(rng() % n2)});
    }
    out.pairs.push_back({ids.first, ids.second, matches});
  }
  return out;
}

std::map<ImageId, OrientationImage> InputsOf(const SyntheticMatches& matches,
                                             const Camera* camera) {
  std::map<ImageId, OrientationImage> images;
  for (const auto& [id, kps] : matches.keypoints) {
    images[id] = OrientationImage{camera, &kps};
  }
  return images;
}

double AngleGon(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RadToGon(Eigen::AngleAxisd(a.transpose() * b).angle());
}

// Poses compared with the truth after the similarity fitted to the true
// projection centres (orientation/model_comparison.h): RMS of the centres
// (m), largest rotation error (gon).
std::pair<double, double> CompareWithTruth(
    const ImageOrientationResult& result,
    const std::map<ImageId, ExteriorOrientation>& truth) {
  std::map<std::string, ExteriorOrientation> model, reference;
  for (const auto& [id, eo] : result.poses) {
    model[std::to_string(id)] = eo;
    reference[std::to_string(id)] = truth.at(id);
  }
  // The truth is "ours": the model is fitted onto it.
  const ModelComparison c = CompareOrientations(reference, model);
  EXPECT_TRUE(c.Success()) << c.failure;
  return {c.centre_rms_m, c.max_rotation_gon};
}

TEST(ImageOrientation, RecoversTheBlockUpToASimilarity) {
  testing::SyntheticBlockOptions block_options;
  block_options.num_tie_points = 1500;
  const testing::SyntheticBlock block =
      testing::MakeSyntheticBlock(block_options);
  const SyntheticMatches matches = MatchesOf(block, 0.0);
  const Camera& camera = block.truth_camera;
  const ImageOrientationResult result = OrientImagesFromMatches(
      InputsOf(matches, &camera), matches.pairs, ImageOrientationOptions());
  ASSERT_TRUE(result.Success()) << result.failure;
  EXPECT_EQ(result.poses.size(), block.project.images.size())
      << result.BriefReport();
  EXPECT_TRUE(result.unregistered.empty());
  // Image noise 6 um = 0.3 px: the model is that precise.
  EXPECT_LT(result.rms_reprojection_error_px, 0.5);
  EXPECT_GT(result.rms_reprojection_error_px, 0.2);
  const auto [centre_rms_m, max_angle_gon] =
      CompareWithTruth(result, block.truth_eo);
  std::cout << result.BriefReport() << "\n  centres RMS " << centre_rms_m
            << " m, largest rotation error " << max_angle_gon << " gon\n";
  // Flying height 765 m, ground pixel 10 cm: initial values of the
  // integrated adjustment well inside its convergence region.
  EXPECT_LT(centre_rms_m, 0.1) << result.BriefReport();
  EXPECT_LT(max_angle_gon, 0.01) << result.BriefReport();
}

TEST(ImageOrientation, WrongMatchesAndAWrongCameraConstant) {
  testing::SyntheticBlockOptions block_options;
  block_options.num_tie_points = 1500;
  // Relief of a fifth of the flying height: c is determined by the images.
  block_options.terrain_relief_m = 150.0;
  const testing::SyntheticBlock block =
      testing::MakeSyntheticBlock(block_options);
  const SyntheticMatches matches = MatchesOf(block, 0.15);
  // A nominal camera 3 % off in c: registration must survive it and the
  // estimate must move towards the truth.
  Camera camera = block.truth_camera;
  camera.camera_constant_mm *= 1.03;
  camera.nominal = true;
  // Known from its EXIF focal length alone: no principal point or
  // distortion of a factory calibration.
  camera.principal_point_mm.setZero();
  const ImageOrientationResult result = OrientImagesFromMatches(
      InputsOf(matches, &camera), matches.pairs, ImageOrientationOptions());
  ASSERT_TRUE(result.Success()) << result.failure;
  EXPECT_EQ(result.poses.size(), block.project.images.size())
      << result.BriefReport();
  EXPECT_LT(result.rms_reprojection_error_px, 0.6) << result.BriefReport();
  const auto [centre_rms_m, max_angle_gon] =
      CompareWithTruth(result, block.truth_eo);
  std::cout << result.BriefReport() << "\n  centres RMS " << centre_rms_m
            << " m, largest rotation error " << max_angle_gon << " gon, c "
            << result.cameras.at(1).camera_constant_mm << " mm (truth "
            << block.truth_camera.camera_constant_mm << ", start "
            << camera.camera_constant_mm << ")\n";
  EXPECT_LT(centre_rms_m, 2.0) << result.BriefReport();
  // The estimate moves most of the way from the start to the truth.
  EXPECT_LT(std::abs(result.cameras.at(1).camera_constant_mm -
                     block.truth_camera.camera_constant_mm),
            0.3 * std::abs(camera.camera_constant_mm -
                           block.truth_camera.camera_constant_mm));
  // The principal point (3 px off, not estimated here) and the c error
  // tilt the model a little: initial values, well inside the adjustment's
  // convergence region.
  EXPECT_LT(max_angle_gon, 0.3) << result.BriefReport();
}

TEST(ImageOrientation, AnImageWithoutMatchesStaysUnregistered) {
  testing::SyntheticBlockOptions block_options;
  const testing::SyntheticBlock block =
      testing::MakeSyntheticBlock(block_options);
  SyntheticMatches matches = MatchesOf(block, 0.0);
  const ImageId cut = 5;
  std::vector<PairMatches> kept;
  for (const PairMatches& p : matches.pairs) {
    if (p.image_id1 != cut && p.image_id2 != cut) kept.push_back(p);
  }
  const Camera& camera = block.truth_camera;
  const ImageOrientationResult result = OrientImagesFromMatches(
      InputsOf(matches, &camera), kept, ImageOrientationOptions());
  ASSERT_TRUE(result.Success()) << result.failure;
  ASSERT_EQ(result.unregistered.size(), 1u);
  EXPECT_EQ(result.unregistered[0], cut);
  EXPECT_EQ(result.poses.count(cut), 0u);
}

TEST(ImageOrientation, NoMatchesIsAFailureNotAModel) {
  const Camera camera = testing::MakeSyntheticBlock({}).truth_camera;
  std::vector<Keypoint> kps(10);
  std::map<ImageId, OrientationImage> images;
  images[1] = OrientationImage{&camera, &kps};
  images[2] = OrientationImage{&camera, &kps};
  const ImageOrientationResult result =
      OrientImagesFromMatches(images, {}, ImageOrientationOptions());
  EXPECT_FALSE(result.Success());
  EXPECT_TRUE(result.poses.empty());
}

TEST(ImageOrientation, DatumFromControlPoints) {
  testing::SyntheticBlockOptions block_options;
  block_options.num_tie_points = 1500;
  block_options.num_gcps = 5;
  const testing::SyntheticBlock block =
      testing::MakeSyntheticBlock(block_options);
  const SyntheticMatches matches = MatchesOf(block, 0.05);
  const Camera& camera = block.truth_camera;
  const ImageOrientationResult result = OrientImagesFromMatches(
      InputsOf(matches, &camera), matches.pairs, ImageOrientationOptions());
  ASSERT_TRUE(result.Success()) << result.failure;
  std::set<PointId> control;
  for (const GroundPoint& g : block.project.ground_points) {
    if (g.role == GroundPointRole::CONTROL) control.insert(g.point_id);
  }
  const std::vector<IntersectedGroundPoint> points = IntersectGroundPoints(
      block.project, control, result.poses, result.cameras);
  ASSERT_GE(points.size(), 3u);
  std::vector<Eigen::Vector3d> model, target;
  for (const IntersectedGroundPoint& p : points) {
    EXPECT_TRUE(control.count(p.point_id));
    model.push_back(p.position);
    target.push_back(
        block.project.ground_points.at(p.point_id - 1).position_in_mapping);
  }
  const SimilarityFit fit =
      FitSimilarity(model, target, SimilarityFitOptions());
  ASSERT_TRUE(fit.Success()) << fit.failure;
  EXPECT_LT(fit.rms_m, 0.3);
  double centre_sq = 0.0, max_angle = 0.0;
  for (const auto& [id, eo] : result.poses) {
    const ExteriorOrientation e = fit.transform.Apply(eo);
    centre_sq += (e.center_in_mapping - block.truth_eo.at(id).center_in_mapping)
                     .squaredNorm();
    max_angle = std::max(max_angle,
                         AngleGon(e.mapping_from_camera,
                                  block.truth_eo.at(id).mapping_from_camera));
  }
  EXPECT_LT(std::sqrt(centre_sq / result.poses.size()), 1.0);
  EXPECT_LT(max_angle, 0.05);
}

Similarity SomeSimilarity() {
  Similarity s;
  s.scale = 37.5;
  s.rotation = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  s.translation = Eigen::Vector3d(500000, 5400000, 300);
  return s;
}

TEST(Datum, FitSimilarityRecoversTheTransformAndFlagsAnOutlier) {
  const Similarity truth = SomeSimilarity();
  std::vector<Eigen::Vector3d> model, target;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    model.emplace_back(u(rng), u(rng), 0.1 * u(rng));
    target.push_back(truth.Apply(model.back()));
  }
  target[7] += Eigen::Vector3d(0, 0, 25.0);
  SimilarityFitOptions options;
  options.max_residual_m = 1.0;
  const SimilarityFit fit = FitSimilarity(model, target, options);
  ASSERT_TRUE(fit.Success()) << fit.failure;
  EXPECT_NEAR(fit.transform.scale, truth.scale, 1e-9);
  EXPECT_LT((fit.transform.rotation - truth.rotation).norm(), 1e-9);
  EXPECT_LT((fit.transform.translation - truth.translation).norm(), 1e-6);
  EXPECT_EQ(fit.num_inliers, 11);
  EXPECT_FALSE(fit.inlier[7]);
  EXPECT_NEAR(fit.residual_m[7], 25.0, 1e-6);
}

TEST(Datum, CollinearPointsAreDegenerateUnlessRotationsAreGiven) {
  const Similarity truth = SomeSimilarity();
  std::vector<Eigen::Vector3d> model, target;
  std::vector<Eigen::Matrix3d> model_r, target_r;
  for (int i = 0; i < 6; ++i) {
    model.emplace_back(i, 0.5 * i, 0.0);
    target.push_back(truth.Apply(model.back()));
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(1, 2, 3).normalized())
            .toRotationMatrix();
    model_r.push_back(r);
    target_r.push_back(truth.rotation * r);
  }
  EXPECT_FALSE(FitSimilarity(model, target, SimilarityFitOptions()).Success());
  EXPECT_FALSE(FitSimilarity({model[0], model[1]},
                             {target[0], target[1]},
                             SimilarityFitOptions())
                   .Success());
  const SimilarityFit fit = FitSimilarityWithRotations(
      model, target, model_r, target_r, SimilarityFitOptions());
  ASSERT_TRUE(fit.Success()) << fit.failure;
  EXPECT_NEAR(fit.transform.scale, truth.scale, 1e-9);
  EXPECT_LT((fit.transform.rotation - truth.rotation).norm(), 1e-9);
  EXPECT_LT((fit.transform.translation - truth.translation).norm(), 1e-6);
}

}  // namespace
}  // namespace aat

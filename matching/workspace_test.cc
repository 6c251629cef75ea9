// SPDX-License-Identifier: BSD-3-Clause
// The match stage (MatchWorkspacePairs) after a heading correction: only the
// guided pairs of the corrected image are matched again; every other pair
// keeps its verified matches, and a pair matched exhaustively (a prior too
// uncertain to guide) keeps them whatever its EOs.
#include "matching/workspace.h"

#include "core/units.h"
#include "matching/database.h"
#include "matching/heading_check.h"
#include "matching/synthetic_views.h"
#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

namespace aat {
namespace {

namespace fs = std::filesystem;
using testing::SyntheticPlaneScene;
using testing::SyntheticView;

// Three views of one strip along X (500 m above the plane, bases 150 m:
// 70 % and 40 % overlap), exact EOs.
class WorkspaceMatchTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const SyntheticPlaneScene scene;
    const Camera camera = SyntheticPlaneScene::MakeCamera();
    FeatureExtractionOptions extraction;
    extraction.max_num_features = 1500;
    views_ = new std::vector<SyntheticView>;
    features_ = new std::vector<FeatureSet>;
    for (int i = 0; i < 3; ++i) {
      views_->push_back(
          scene.Render(camera,
                       SyntheticPlaneScene::MakeEo(
                           {150.0 * i, 3.0 * i, 500.0}, 0.5 * i, -0.5, 1.0 - i),
                       1.0,
                       i + 1));
      features_->push_back(ExtractFeatures(views_->back().image, extraction));
    }
  }
  static void TearDownTestSuite() {
    delete views_;
    delete features_;
  }

  void SetUp() override {
    const Camera camera = SyntheticPlaneScene::MakeCamera();
    project_.cameras[camera.camera_id] = camera;
    for (int i = 0; i < 3; ++i) {
      Image image;
      image.image_id = i + 1;
      image.name = std::string(1, static_cast<char>('a' + i)) + ".png";
      image.camera_id = camera.camera_id;
      project_.images.push_back(image);
      truth_[i + 1] = (*views_)[i].eo;
    }
    paths_ = std::make_unique<WorkspacePaths>(dir_.path());
    db_ = std::make_unique<Database>(paths_->database);
    db_->WriteCamera(camera);
    for (int i = 0; i < 3; ++i) {
      db_->WriteImage(i + 1, project_.images[i].name, camera.camera_id);
      db_->WriteFeatures(i + 1, (*features_)[i]);
      db_->WriteStageHash("extract", i + 1, "features " + std::to_string(i));
    }
    WritePairsFile(
        paths_->pairs,
        {{"a.png", "b.png"}, {"a.png", "c.png"}, {"b.png", "c.png"}});
  }

  MatchStageReport Match(const std::map<ImageId, ExteriorOrientation>& eos,
                         const MatchingOptions& options) {
    std::ostringstream log;
    return MatchWorkspacePairs(
        project_, *paths_, eos, options, 0.0, 20.0, false, db_.get(), log);
  }

  // Verified matches of every pair.
  std::map<std::pair<ImageId, ImageId>, TwoViewGeometry> Geometries() const {
    std::map<std::pair<ImageId, ImageId>, TwoViewGeometry> out;
    for (const auto& pair : db_->ReadTwoViewGeometryPairs()) {
      out[pair] = *db_->ReadTwoViewGeometry(pair.first, pair.second);
    }
    return out;
  }

  // Share of the verified matches of a pair within 2 px of the true
  // correspondence (the first keypoint's ray onto the plane, projected).
  double ShareCorrect(ImageId id1,
                      ImageId id2,
                      const TwoViewGeometry& geometry) const {
    const SyntheticView& a = (*views_)[id1 - 1];
    const SyntheticView& b = (*views_)[id2 - 1];
    int correct = 0;
    for (const FeatureMatch& m : geometry.inlier_matches) {
      const auto truth = SyntheticPlaneScene::TransferPixel(
          a, b, (*features_)[id1 - 1].keypoints[m.index1].Pixel());
      correct +=
          truth &&
          ((*features_)[id2 - 1].keypoints[m.index2].Pixel() - *truth).norm() <=
              2.0;
    }
    return geometry.inlier_matches.empty()
               ? 0.0
               : static_cast<double>(correct) / geometry.inlier_matches.size();
  }

  static std::vector<SyntheticView>* views_;
  static std::vector<FeatureSet>* features_;
  testing::TempDir dir_;
  Project project_;
  std::map<ImageId, ExteriorOrientation> truth_;
  std::unique_ptr<WorkspacePaths> paths_;
  std::unique_ptr<Database> db_;
};
std::vector<SyntheticView>* WorkspaceMatchTest::views_ = nullptr;
std::vector<FeatureSet>* WorkspaceMatchTest::features_ = nullptr;

TEST_F(WorkspaceMatchTest, HeadingCorrectionRematchesOnlyTheCorrectedImage) {
  // Image c's prior heading is off by 180 deg; its band is narrow (exact
  // EOs, default sigmas), so its pairs are tried guided, fail and are
  // matched exhaustively.
  std::map<ImageId, ExteriorOrientation> priors = truth_;
  priors[3] = RotateAboutVertical(truth_[3], M_PI);
  const MatchingOptions options;
  const MatchStageReport first = Match(priors, options);
  EXPECT_EQ(first.num_verified, 3) << first.BriefReport();
  const auto before = Geometries();
  ASSERT_EQ(before.size(), 3u);
  for (const auto& [pair, geometry] : before) {
    EXPECT_GT(geometry.inlier_matches.size(), 100u);
    EXPECT_GT(ShareCorrect(pair.first, pair.second, geometry), 0.99);
  }
  // The heading check on these pairs finds image c's error, and only it.
  std::vector<VerifiedPair> verified;
  for (const auto& [pair, g] : before) {
    verified.push_back({pair.first,
                        pair.second,
                        g.qvec,
                        g.tvec,
                        static_cast<int>(g.inlier_matches.size())});
  }
  const HeadingCheckReport report =
      CheckPriorHeadings(priors, verified, HeadingCheckOptions());
  ASSERT_EQ(report.NumCorrected(), 1);
  for (const HeadingCheck& check : report.images) {
    if (check.correction_rad == 0.0) continue;
    EXPECT_EQ(check.image_id, 3);
    EXPECT_NEAR(std::abs(check.correction_rad), M_PI, 1e-9);
    priors[3] = RotateAboutVertical(priors[3], check.correction_rad);
  }
  // Matched again: the two pairs of image c (now guided by the right prior);
  // a-b is skipped and keeps its matches, row for row.
  const MatchStageReport second = Match(priors, options);
  EXPECT_EQ(second.num_skipped, 1) << second.BriefReport();
  EXPECT_EQ(second.NumMatched(), 2);
  EXPECT_EQ(second.num_verified, 2);
  const auto after = Geometries();
  const std::pair<ImageId, ImageId> ab(1, 2);
  EXPECT_EQ(after.at(ab).inlier_matches, before.at(ab).inlier_matches);
  EXPECT_EQ(after.at(ab).essential, before.at(ab).essential);
  for (const auto& [pair, geometry] : after) {
    EXPECT_GT(ShareCorrect(pair.first, pair.second, geometry), 0.99);
  }
  // Resumed with the same priors: nothing to do.
  EXPECT_EQ(Match(priors, options).num_skipped, 3);
}

TEST_F(WorkspaceMatchTest, ExhaustivePairsKeepTheirMatchesWhateverTheEos) {
  // Consumer-grade attitude (3 deg): band 270 px of a 900 px side, no
  // guidance; a heading correction of image c changes nothing.
  MatchingOptions options;
  options.prior_attitude_sigma_rad = DegToRad(3.0);
  std::map<ImageId, ExteriorOrientation> priors = truth_;
  priors[3] = RotateAboutVertical(truth_[3], M_PI);
  const MatchStageReport first = Match(priors, options);
  EXPECT_EQ(first.num_verified, 3) << first.BriefReport();
  const auto before = Geometries();
  priors[3] = truth_[3];
  const MatchStageReport second = Match(priors, options);
  EXPECT_EQ(second.num_skipped, 3) << second.BriefReport();
  const auto after = Geometries();
  ASSERT_EQ(after.size(), 3u);
  for (const auto& [pair, geometry] : after) {
    EXPECT_EQ(geometry.inlier_matches, before.at(pair).inlier_matches);
    EXPECT_GT(ShareCorrect(pair.first, pair.second, geometry), 0.99);
  }
}

// The match stage's memory follows the pair list, not the block: a strip of
// 30 images, each paired with its next two, holds only the images of the
// pairs in progress (each dropped after its last pair), and verifies every
// pair.
TEST_F(WorkspaceMatchTest, PreparedImagesAreDroppedAfterTheirLastPair) {
  constexpr int kImages = 30;
  const Camera camera = SyntheticPlaneScene::MakeCamera();
  std::vector<std::pair<std::string, std::string>> pairs;
  for (int i = 3; i < kImages; ++i) {
    Image image;
    image.image_id = i + 1;
    image.name = "s" + std::to_string(i) + ".png";
    image.camera_id = camera.camera_id;
    project_.images.push_back(image);
    // The features of view i % 3: each image of the strip as one of the
    // three views.
    db_->WriteImage(i + 1, image.name, camera.camera_id);
    db_->WriteFeatures(i + 1, (*features_)[i % 3]);
    db_->WriteStageHash("extract", i + 1, "features " + std::to_string(i % 3));
  }
  for (int i = 0; i + 1 < kImages; ++i) {
    for (int j = i + 1; j <= std::min(i + 2, kImages - 1); ++j) {
      pairs.emplace_back(project_.images[i].name, project_.images[j].name);
    }
  }
  WritePairsFile(paths_->pairs, pairs);
  MatchingOptions options;
  options.num_threads = 2;
  const MatchStageReport report = Match({}, options);  // exhaustive
  EXPECT_EQ(report.num_pairs, 2 * kImages - 3);
  EXPECT_EQ(report.num_verified, report.num_pairs) << report.BriefReport();
  // Three images per pair window, one more per thread at most.
  EXPECT_GE(report.max_prepared_images, 3);
  EXPECT_LE(report.max_prepared_images, 5);
}

// A workspace database is claimed by its first project and refused to
// another project's images, to another workspace format and when it has
// images but no record (an older aat, COLMAP); the refused one is left as
// it was.
TEST(ClaimWorkspaceDatabase, RefusesForeignWorkspaces) {
  testing::TempDir dir;
  Project project;
  project.images_dir = dir / "images";
  fs::create_directories(project.images_dir);
  Project other = project;
  other.images_dir = dir / "other/images";
  auto refusal = [](const std::string& path, const Project& p) -> std::string {
    Database db(path);
    try {
      ClaimWorkspaceDatabase(&db, p);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  const std::string path = dir / "database.db";
  EXPECT_EQ(refusal(path, project), "");  // new: claimed
  EXPECT_EQ(refusal(path, project), "");  // its own project again
  {
    // The same folder by another spelling is the same project.
    Project same = project;
    same.images_dir = dir / "images/../images/";
    EXPECT_EQ(refusal(path, same), "");
  }
  std::string what = refusal(path, other);
  EXPECT_NE(what.find(path +
                      ": the workspace of another project (images "
                      "folder " +
                      fs::weakly_canonical(project.images_dir).string() +
                      "; this project's: "),
            std::string::npos)
      << what;
  {
    Database db(path);
    db.WriteWorkspaceValue("format", "99");
  }
  what = refusal(path, project);
  EXPECT_NE(what.find(path + ": workspace format 99 (this aat reads format " +
                      std::to_string(kWorkspaceFormat) + ")"),
            std::string::npos)
      << what;
  // Images but no record: a database of an older aat (or of COLMAP).
  const std::string old_path = dir / "old.db";
  {
    Database db(old_path);
    const Camera camera = SyntheticPlaneScene::MakeCamera();
    db.WriteCamera(camera);
    db.WriteImage(1, "a.png", camera.camera_id);
  }
  what = refusal(old_path, project);
  EXPECT_NE(what.find(old_path + ": a database with images but without aat's "
                                 "workspace record"),
            std::string::npos)
      << what;
  Database db(old_path, Database::OpenMode::kReadOnly);
  EXPECT_EQ(db.NumImages(), 1);
  EXPECT_FALSE(db.ReadWorkspaceValue("format"));
}

}  // namespace
}  // namespace aat

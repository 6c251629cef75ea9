// SPDX-License-Identifier: BSD-3-Clause
#include "matching/database.h"

#include "core/logging.h"
#include "matching/features.h"
#include "matching/matcher.h"
#include "matching/synthetic_views.h"
#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace aat {
namespace {

FeatureSet SmallFeatureSet(int n) {
  FeatureSet f;
  f.width_px = 1200;
  f.height_px = 900;
  f.descriptors = cv::Mat(n, 128, CV_8UC1);
  for (int i = 0; i < n; ++i) {
    Keypoint kp;
    kp.x_px = 10.25f * i;
    kp.y_px = 3.5f + i;
    kp.scale_px = 1.5f + i;
    kp.orientation_rad = 0.1f * i - 0.3f;
    f.keypoints.push_back(kp);
    for (int c = 0; c < 128; ++c)
      f.descriptors.at<uint8_t>(i, c) = (i * 7 + c) % 256;
  }
  return f;
}

TEST(Database, PairIdIsColmaps) {
  // COLMAP 3.8: pair_id = 2147483647 * min + max.
  EXPECT_EQ(Database::PairId(1, 2), 2147483647ull + 2);
  EXPECT_EQ(Database::PairId(7, 3), 2147483647ull * 3 + 7);
  EXPECT_EQ(Database::ImagePairFromPairId(Database::PairId(7, 3)),
            std::make_pair(ImageId(3), ImageId(7)));
}

TEST(Database, RoundTrip) {
  testing::TempDir dir;
  const Camera camera = testing::SyntheticPlaneScene::MakeCamera();
  {
    Database db(dir / "database.db");
    db.WriteCamera(camera);
    db.WriteImage(1, "a.tif", camera.camera_id);
    db.WriteImage(2, "b.tif", camera.camera_id);
    db.WriteFeatures(1, SmallFeatureSet(5));
    db.WriteFeatures(2, SmallFeatureSet(3));
    db.WriteMatches(2, 1, {{0, 1}, {2, 4}});
    TwoViewGeometry g;
    g.config = TwoViewConfig::CALIBRATED;
    g.essential << 0, -1, 0, 1, 0, 0, 0, 0, 0;
    g.inlier_matches = {{0, 1}};
    db.WriteTwoViewGeometry(2, 1, g);
    db.WriteStageHash("extract", 1, "abc");
  }
  Database db(dir / "database.db");
  EXPECT_EQ(db.NumImages(), 2);
  const auto features = db.ReadFeatures(1);
  ASSERT_TRUE(features.has_value());
  const FeatureSet expected = SmallFeatureSet(5);
  ASSERT_EQ(features->size(), 5u);
  EXPECT_EQ(features->width_px, 1200);
  for (int i = 0; i < 5; ++i) {
    EXPECT_FLOAT_EQ(features->keypoints[i].x_px, expected.keypoints[i].x_px);
    EXPECT_FLOAT_EQ(features->keypoints[i].y_px, expected.keypoints[i].y_px);
    EXPECT_NEAR(
        features->keypoints[i].scale_px, expected.keypoints[i].scale_px, 1e-5);
    EXPECT_NEAR(features->keypoints[i].orientation_rad,
                expected.keypoints[i].orientation_rad,
                1e-5);
  }
  EXPECT_EQ(cv::norm(features->descriptors, expected.descriptors, cv::NORM_L1),
            0.0);
  // Matches given as (2, 1) are stored as (1, 2) with swapped columns.
  EXPECT_EQ(db.ReadMatches(2, 1), (std::vector<FeatureMatch>{{0, 1}, {2, 4}}));
  EXPECT_EQ(db.ReadMatches(1, 2), (std::vector<FeatureMatch>{{1, 0}, {4, 2}}));
  const auto g12 = db.ReadTwoViewGeometry(1, 2);
  ASSERT_TRUE(g12.has_value());
  EXPECT_EQ(g12->config, TwoViewConfig::CALIBRATED);
  EXPECT_EQ(g12->inlier_matches, (std::vector<FeatureMatch>{{1, 0}}));
  EXPECT_EQ(g12->essential(1, 0), -1.0);  // transposed
  EXPECT_EQ(db.ReadTwoViewGeometryPairs().size(), 1u);
  EXPECT_EQ(db.ReadStageHash("extract", 1), "abc");
  EXPECT_EQ(db.ReadStageHash("extract", 2), "");
  // The keypoint blob is COLMAP's: x + 0.5, 6 float32 columns.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "database.db").c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(
      raw,
      "SELECT rows, cols, data FROM keypoints WHERE image_id = 1",
      -1,
      &stmt,
      nullptr);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(stmt, 0), 5);
  EXPECT_EQ(sqlite3_column_int(stmt, 1), 6);
  const float* data = static_cast<const float*>(sqlite3_column_blob(stmt, 2));
  EXPECT_FLOAT_EQ(data[6 * 1 + 0], 10.25f + 0.5f);
  EXPECT_FLOAT_EQ(data[6 * 1 + 1], 4.5f + 0.5f);
  sqlite3_finalize(stmt);
  sqlite3_close(raw);
}

TEST(Database, UncommittedTransactionLeavesNothing) {
  testing::TempDir dir;
  Database db(dir / "database.db");
  const Camera camera = testing::SyntheticPlaneScene::MakeCamera();
  db.WriteCamera(camera);
  db.WriteImage(1, "a.tif", camera.camera_id);
  try {
    Database::Transaction transaction(&db);
    db.WriteFeatures(1, SmallFeatureSet(4));
    throw std::runtime_error("killed before the hash was written");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(db.ReadFeatures(1).has_value());
  {
    Database::Transaction transaction(&db);
    db.WriteFeatures(1, SmallFeatureSet(4));
    db.WriteStageHash("extract", 1, "h");
    transaction.Commit();
  }
  EXPECT_EQ(db.NumKeypoints(1), 4);
}

TEST(ColmapCamera, MatchesOpenCvProjection) {
  // aat's camera with distortion against cv::projectPoints with the COLMAP
  // parameters (OpenCV's model is COLMAP's OPENCV/FULL_OPENCV), 0.5 px apart.
  Camera camera = testing::SyntheticPlaneScene::MakeCamera();
  camera.k1 = -0.05;
  camera.k2 = 0.01;
  camera.k3 = -0.002;
  camera.p1 = 3e-4;
  camera.p2 = -2e-4;
  const std::vector<double> p = ToFullOpenCvColmapCamera(camera).params;
  ASSERT_EQ(p.size(), 12u);
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
  const cv::Mat dist = (cv::Mat_<double>(1, 5) << p[4], p[5], p[6], p[7], p[8]);
  for (const Eigen::Vector3d& cv_point : {Eigen::Vector3d(0.1, -0.2, 1.0),
                                          Eigen::Vector3d(-0.4, 0.3, 1.0),
                                          Eigen::Vector3d(0.45, 0.33, 1.0)}) {
    std::vector<cv::Point3d> object = {
        {cv_point.x(), cv_point.y(), cv_point.z()}};
    std::vector<cv::Point2d> image;
    cv::projectPoints(
        object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist, image);
    // Photogrammetric camera frame: diag(1, -1, -1).
    Eigen::Vector2d xy_mm;
    ASSERT_TRUE(camera.Project(
        Eigen::Vector3d(cv_point.x(), -cv_point.y(), -cv_point.z()), &xy_mm));
    const Eigen::Vector2d ours = camera.PixelFromImage(xy_mm);
    EXPECT_NEAR(ours.x() + 0.5, image[0].x, 1e-6);
    EXPECT_NEAR(ours.y() + 0.5, image[0].y, 1e-6);
  }
  const Camera back =
      FromColmapCamera({ColmapModelName(kColmapFullOpenCvModelId),
                        camera.width_px,
                        camera.height_px,
                        p},
                       camera.pixel_pitch_mm);
  EXPECT_LT((back.Params() - camera.Params()).norm(), 1e-12);
}

// Writes our features and verified matches of the synthetic pair, a COLMAP
// text model with the true poses and no points, and runs COLMAP's
// point_triangulator on them. COLMAP must triangulate from our database,
// and its points must lie where the truth says (which fails if the pixel
// convention or the camera conversion is off by half a pixel: 0.2 m here).
TEST(Database, ColmapTriangulatesOurMatches) {
  const std::string colmap = "/usr/bin/colmap";
  if (!std::filesystem::exists(colmap)) {
    GTEST_SKIP() << "colmap not installed at " << colmap;
  }
  testing::TempDir dir;
  testing::SyntheticPlaneScene scene;
  const Camera camera = testing::SyntheticPlaneScene::MakeCamera();
  std::vector<testing::SyntheticView> views = {
      scene.Render(
          camera,
          testing::SyntheticPlaneScene::MakeEo({0, 0, 500}, 1, -0.5, 2)),
      scene.Render(
          camera,
          testing::SyntheticPlaneScene::MakeEo({200, 5, 505}, -1.5, 1, -3))};
  FeatureExtractionOptions extraction;
  extraction.max_num_features = 2000;
  MatchingOptions matching;
  std::vector<FeatureSet> features;
  {
    Database db(dir / "database.db");
    db.WriteCamera(camera);
    for (int i = 0; i < 2; ++i) {
      db.WriteImage(
          i + 1, "image" + std::to_string(i + 1) + ".png", camera.camera_id);
      features.push_back(ExtractFeatures(views[i].image, extraction));
      db.WriteFeatures(i + 1, features.back());
    }
    const MatchableImage m1 =
        PrepareForMatching(1, camera, features[0], matching);
    const MatchableImage m2 =
        PrepareForMatching(2, camera, features[1], matching);
    const PairMatchResult result = MatchImagePair(m1, m2, nullptr, matching);
    ASSERT_TRUE(result.success);
    db.WriteMatches(1, 2, result.putative);
    db.WriteTwoViewGeometry(1, 2, result.geometry);
  }
  // Text model with the true poses: cam_from_world R = diag(1,-1,-1) R_m^T,
  // t = -R C.
  const std::string model_in = dir / "model_in";
  const std::string model_out = dir / "model_out";
  std::filesystem::create_directories(model_in);
  std::filesystem::create_directories(model_out);
  std::ostringstream cameras, images;
  cameras << std::setprecision(17) << "1 FULL_OPENCV " << camera.width_px << " "
          << camera.height_px;
  for (double v : ToFullOpenCvColmapCamera(camera).params) cameras << " " << v;
  cameras << "\n";
  images << std::setprecision(17);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix3d r = CvCameraFromMapping(views[i].eo);
    const Eigen::Vector3d t = -r * views[i].eo.center_in_mapping;
    const Eigen::Quaterniond q(r);
    images << i + 1 << " " << q.w() << " " << q.x() << " " << q.y() << " "
           << q.z() << " " << t.x() << " " << t.y() << " " << t.z()
           << " 1 image" << i + 1 << ".png\n\n";
  }
  testing::WriteTextFile(model_in + "/cameras.txt", cameras.str());
  testing::WriteTextFile(model_in + "/images.txt", images.str());
  testing::WriteTextFile(model_in + "/points3D.txt", "");
  std::string output;
  const int rc = testing::RunCommand(
      colmap + " point_triangulator --database_path " + (dir / "database.db") +
          " --image_path " + dir.path() + " --input_path " + model_in +
          " --output_path " + model_out +
          " --Mapper.tri_ignore_two_view_tracks 0"
          " --Mapper.ba_refine_focal_length 0"
          " --Mapper.ba_refine_principal_point 0"
          " --Mapper.ba_refine_extra_params 0",
      &output);
  ASSERT_EQ(rc, 0) << output;
  const std::string model_txt = dir / "model_txt";
  std::filesystem::create_directories(model_txt);
  ASSERT_EQ(testing::RunCommand(colmap + " model_converter --input_path " +
                                    model_out + " --output_path " + model_txt +
                                    " --output_type TXT",
                                &output),
            0)
      << output;
  // points3D.txt: ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)...
  std::istringstream points(testing::ReadTextFile(model_txt + "/points3D.txt"));
  std::string line;
  int n = 0;
  std::vector<double> errors;
  while (std::getline(points, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    int64_t id;
    double x, y, z, r, g, b, err;
    in >> id >> x >> y >> z >> r >> g >> b >> err;
    int image_id;
    int index;
    while (in >> image_id >> index) {
      if (image_id != 1) continue;
      const auto truth = testing::SyntheticPlaneScene::GroundOfPixel(
          camera, views[0].eo, features[0].keypoints[index].Pixel());
      ASSERT_TRUE(truth.has_value());
      errors.push_back((*truth - Eigen::Vector3d(x, y, z)).norm());
    }
    ++n;
  }
  LOG(WARNING) << "COLMAP triangulated " << n << " points from our database";
  ASSERT_GT(n, 300);
  std::nth_element(
      errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  const double median = errors[errors.size() / 2];
  LOG(WARNING) << "median distance to truth " << median << " m";
  // GSD 0.42 m; keypoint noise ~0.1 px -> a few cm; a half-pixel error would
  // give ~0.2 m.
  EXPECT_LT(median, 0.08);
}

}  // namespace
}  // namespace aat

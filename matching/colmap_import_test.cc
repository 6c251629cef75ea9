// SPDX-License-Identifier: BSD-3-Clause
// Import of a COLMAP database's verified matches (matching/colmap_import.h):
// a database numbered in another order than the project, with a folder in one
// name, an image the project does not know and a degenerate pair; the
// imported workspace must carry every keypoint and match under the project's
// ids. Inconsistent databases are rejected naming the file and the field,
// and the COLMAP database is never written.
#include "matching/colmap_import.h"

#include "core/logging.h"
#include "matching/database.h"
#include "tests/test_projects.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace aat {
namespace {

Camera TestCamera(int width = 1600, int height = 1200) {
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = 35.0;
  camera.pixel_pitch_mm = 0.01;
  camera.width_px = width;
  camera.height_px = height;
  return camera;
}

// Keypoints tagged by image: x = 100 * tag + i.
FeatureSet Features(int tag, int n) {
  FeatureSet f;
  f.descriptors = cv::Mat(n, 128, CV_8UC1, cv::Scalar(tag));
  for (int i = 0; i < n; ++i) {
    Keypoint kp;
    kp.x_px = 100.0f * tag + i;
    kp.y_px = 7.0f * i;
    kp.scale_px = 2.0f;
    f.keypoints.push_back(kp);
  }
  return f;
}

Project TestProject() {
  return testing::OneCameraProject(
      1600, 1200, 35.0, {"a.tif", "b.tif", "c.tif", "d.tif"});
}

TwoViewGeometry Geometry(TwoViewConfig config,
                         std::vector<FeatureMatch> matches) {
  TwoViewGeometry g;
  g.config = config;
  g.inlier_matches = std::move(matches);
  return g;
}

// COLMAP's numbering: c.tif 1, sub/a.tif 2, b.tif 3, x.tif 4 (not in the
// project); d.tif has no image row.
void WriteColmapDatabase(const std::string& path,
                         const Camera& camera = TestCamera()) {
  Database db(path);
  db.WriteCamera(camera);
  db.WriteImage(1, "c.tif", 1);
  db.WriteImage(2, "sub/a.tif", 1);
  db.WriteImage(3, "b.tif", 1);
  db.WriteImage(4, "x.tif", 1);
  db.WriteFeatures(1, Features(3, 5));  // c
  db.WriteFeatures(2, Features(1, 6));  // a
  db.WriteFeatures(3, Features(2, 4));  // b
  db.WriteFeatures(4, Features(9, 4));  // x
  // c-a: COLMAP (1, 2), the project's (3, 1): columns swap.
  db.WriteMatches(1, 2, {{0, 5}, {1, 4}, {2, 3}, {4, 0}});
  db.WriteTwoViewGeometry(
      1, 2, Geometry(TwoViewConfig::CALIBRATED, {{0, 5}, {1, 4}, {4, 0}}));
  // a-b: COLMAP (2, 3), the project's (1, 2).
  db.WriteTwoViewGeometry(
      2, 3, Geometry(TwoViewConfig::UNCALIBRATED, {{5, 3}, {2, 0}}));
  // c-b degenerate, b-x with an unknown image.
  db.WriteTwoViewGeometry(1, 3, Geometry(TwoViewConfig::DEGENERATE, {}));
  db.WriteTwoViewGeometry(3, 4, Geometry(TwoViewConfig::CALIBRATED, {{0, 1}}));
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ColmapImport, RenumbersImagesByName) {
  testing::TempDir dir;
  WriteColmapDatabase(dir / "colmap.db");
  const std::string before = FileBytes(dir / "colmap.db");
  const Project project = TestProject();
  ColmapImportReport report;
  {
    const Database colmap(dir / "colmap.db", Database::OpenMode::kReadOnly);
    Database workspace(dir / "workspace.db");
    report = ImportColmapMatches(colmap, project, &workspace);
  }
  EXPECT_EQ(report.num_database_images, 4);
  EXPECT_EQ(report.num_images, 3);
  EXPECT_EQ(report.num_unknown_images, 1);
  EXPECT_EQ(report.num_project_images_missing, 1);  // d.tif
  EXPECT_EQ(report.num_keypoints, 5 + 6 + 4);
  EXPECT_EQ(report.num_pairs, 2);
  EXPECT_EQ(report.num_pairs_not_verified, 1);
  EXPECT_EQ(report.num_pairs_unknown_image, 1);
  EXPECT_EQ(report.num_matches, 5);
  // The COLMAP database is unchanged (opened read-only, no aat_ tables).
  EXPECT_EQ(FileBytes(dir / "colmap.db"), before);

  const Database workspace(dir / "workspace.db");
  const std::vector<std::pair<ImageId, std::string>> images =
      workspace.ReadImages();
  ASSERT_EQ(images.size(), 4u);
  for (const Image& image : project.images) {
    EXPECT_EQ(images[image.image_id - 1].second, image.name);
  }
  // Keypoints by project id: a (1) has tag 1, b (2) tag 2, c (3) tag 3.
  for (ImageId id : {1, 2, 3}) {
    const std::vector<Keypoint> kps = workspace.ReadKeypoints(id);
    ASSERT_FALSE(kps.empty()) << id;
    EXPECT_FLOAT_EQ(kps[0].x_px, 100.0f * id);
    EXPECT_FLOAT_EQ(kps[1].y_px, 7.0f);
  }
  EXPECT_EQ(workspace.NumKeypoints(4), 0);
  EXPECT_EQ(workspace.ReadTwoViewGeometryPairs(),
            (std::vector<std::pair<ImageId, ImageId>>{{1, 2}, {1, 3}}));
  // a-b in COLMAP's order, c-a swapped to a-c.
  const auto ab = workspace.ReadTwoViewGeometry(1, 2);
  ASSERT_TRUE(ab.has_value());
  EXPECT_EQ(ab->config, TwoViewConfig::UNCALIBRATED);
  EXPECT_EQ(ab->inlier_matches, (std::vector<FeatureMatch>{{5, 3}, {2, 0}}));
  const auto ac = workspace.ReadTwoViewGeometry(1, 3);
  ASSERT_TRUE(ac.has_value());
  EXPECT_EQ(ac->inlier_matches,
            (std::vector<FeatureMatch>{{5, 0}, {4, 1}, {0, 4}}));
  const auto stats = workspace.ReadMatchStats(1, 3);
  ASSERT_TRUE(stats.has_value());
  EXPECT_EQ(stats->num_putative, 4);
  EXPECT_EQ(stats->num_inliers, 3);
  EXPECT_EQ(stats->num_features1 + stats->num_features2, 5 + 6);
}

TEST(ColmapImport, CameraOfAnotherSizeIsAnError) {
  testing::TempDir dir;
  WriteColmapDatabase(dir / "colmap.db", TestCamera(800, 600));
  const Database colmap(dir / "colmap.db", Database::OpenMode::kReadOnly);
  Database workspace(dir / "workspace.db");
  try {
    ImportColmapMatches(colmap, TestProject(), &workspace);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(dir / "colmap.db"), std::string::npos) << what;
    EXPECT_NE(what.find("cameras.width/height"), std::string::npos) << what;
    EXPECT_NE(what.find("800 x 600"), std::string::npos) << what;
  }
  // Nothing was written.
  EXPECT_EQ(workspace.NumImages(), 0);
}

TEST(ColmapImport, MatchBeyondTheKeypointsIsAnError) {
  testing::TempDir dir;
  WriteColmapDatabase(dir / "colmap.db");
  {
    Database db(dir / "colmap.db");
    db.WriteTwoViewGeometry(
        2, 3, Geometry(TwoViewConfig::CALIBRATED, {{1, 1}, {2, 4}}));
  }
  const Database colmap(dir / "colmap.db", Database::OpenMode::kReadOnly);
  Database workspace(dir / "workspace.db");
  try {
    ImportColmapMatches(colmap, TestProject(), &workspace);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("two_view_geometries.data"), std::string::npos) << what;
    EXPECT_NE(what.find("'sub/a.tif' - 'b.tif'"), std::string::npos) << what;
  }
}

// Runs `sql` on the database at `path` (a change no Database call makes).
void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
}

// The import's error for `sql` run on the test database (the InputError's
// message; a test failure and "" for none).
std::string ImportErrorAfter(const testing::TempDir& dir,
                             const std::string& sql) {
  WriteColmapDatabase(dir / "colmap.db");
  ExecSql(dir / "colmap.db", sql);
  try {
    ImportColmapDatabase(dir / "colmap.db", TestProject(), dir / "ws.db");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError after " << sql;
  return "";
}

// Found by fuzz/fuzz_colmap_import: a keypoint or descriptor blob whose size
// disagrees with its rows and cols reached a THROW_CHECK of Database.
TEST(ColmapImport, BlobsOfTheWrongSizeAreErrors) {
  testing::TempDir dir;
  // sub/a.tif (COLMAP image 2) has 6 keypoints: 6 x 128 descriptor bytes.
  std::string what = ImportErrorAfter(
      dir, "UPDATE descriptors SET data = zeroblob(693) WHERE image_id = 2;");
  EXPECT_NE(what.find(dir / "colmap.db"), std::string::npos) << what;
  EXPECT_NE(what.find("field 'descriptors.data': image_id 2: 693 bytes for "
                      "6 rows of 128"),
            std::string::npos)
      << what;
  what = ImportErrorAfter(
      dir, "UPDATE descriptors SET rows = 5, cols = 64 WHERE image_id = 2;");
  EXPECT_NE(what.find("field 'descriptors.cols': image_id 2: 64"),
            std::string::npos)
      << what;
  what = ImportErrorAfter(
      dir, "UPDATE descriptors SET rows = 5 WHERE image_id = 2;");
  EXPECT_NE(what.find("field 'descriptors.rows': image_id 2: 5 for 6"),
            std::string::npos)
      << what;
  what = ImportErrorAfter(dir,
                          "UPDATE keypoints SET cols = 3 WHERE image_id = 2;");
  EXPECT_NE(what.find("field 'keypoints.cols': image_id 2: 3"),
            std::string::npos)
      << what;
  // rows * cols overflows int64 (the blob holds 6 x 6 floats).
  what = ImportErrorAfter(
      dir,
      "UPDATE keypoints SET rows = 3074457345618258603 WHERE image_id = 2;");
  EXPECT_NE(what.find("field 'keypoints.data': image_id 2:"), std::string::npos)
      << what;
}

// Found by fuzz/fuzz_colmap_import (UBSan): a blob of 1 to 7 bytes read as
// doubles gave an empty vector and a memcpy to its null data.
TEST(ColmapImport, BlobsOfAPartValueAreErrors) {
  testing::TempDir dir;
  std::string what = ImportErrorAfter(
      dir, "UPDATE keypoints SET data = zeroblob(3) WHERE image_id = 2;");
  EXPECT_NE(what.find("field 'keypoints.data': 3 bytes, not a whole number "
                      "of 4-byte values"),
            std::string::npos)
      << what;
  what =
      ImportErrorAfter(dir, "UPDATE two_view_geometries SET F = zeroblob(13);");
  EXPECT_NE(
      what.find("field 'two_view_geometries.F': 13 bytes, not a whole number "
                "of 8-byte values"),
      std::string::npos)
      << what;
}

TEST(ColmapImport, TwoDatabaseImagesOfOneProjectImageIsAnError) {
  testing::TempDir dir;
  WriteColmapDatabase(dir / "colmap.db");
  {
    Database db(dir / "colmap.db");
    db.WriteImage(5, "other/a.tif", 1);
  }
  const Database colmap(dir / "colmap.db", Database::OpenMode::kReadOnly);
  Database workspace(dir / "workspace.db");
  EXPECT_THROW(ImportColmapMatches(colmap, TestProject(), &workspace),
               InputError);
}

TEST(ColmapImport, ReadOnlyOpenRejectsWhatIsNotAColmapDatabase) {
  testing::TempDir dir;
  EXPECT_THROW(Database(dir / "missing.db", Database::OpenMode::kReadOnly),
               std::runtime_error);
  testing::WriteTextFile(dir / "text.db", "not a database\n");
  EXPECT_THROW(Database(dir / "text.db", Database::OpenMode::kReadOnly),
               std::runtime_error);
  { Database db(dir / "colmap.db"); }
  // A database without COLMAP's tables (an aat file with them dropped would
  // do; an empty SQLite file is simplest).
  std::filesystem::remove(dir / "colmap.db");
  { std::ofstream(dir / "empty.db"); }
  try {
    Database db(dir / "empty.db", Database::OpenMode::kReadOnly);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a COLMAP database"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace aat

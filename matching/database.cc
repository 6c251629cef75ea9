// SPDX-License-Identifier: BSD-3-Clause
#include "matching/database.h"

#include "core/fault_injection.h"
#include "core/logging.h"

#include <Eigen/Geometry>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace aat {
namespace {

// COLMAP's pixel convention minus ours (DESIGN.md section 2).
constexpr double kColmapPixelOffset = 0.5;

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path)
      : path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(path + ": SQLite: " + sqlite3_errmsg(db) +
                               " in: " + sql);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement& Bind(int index, int64_t value) {
    Check(sqlite3_bind_int64(stmt_, index, value));
    return *this;
  }
  Statement& BindDouble(int index, double value) {
    Check(sqlite3_bind_double(stmt_, index, value));
    return *this;
  }
  Statement& Bind(int index, const std::string& value) {
    Check(sqlite3_bind_text(stmt_, index, value.c_str(), -1, SQLITE_TRANSIENT));
    return *this;
  }
  Statement& BindBlob(int index, const void* data, size_t size) {
    Check(sqlite3_bind_blob(stmt_,
                            index,
                            size == 0 ? "" : data,
                            static_cast<int>(size),
                            SQLITE_TRANSIENT));
    return *this;
  }
  // True while rows come.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(
        path_ + ": SQLite: " + sqlite3_errmsg(sqlite3_db_handle(stmt_)));
  }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string Text(int col) const {
    const unsigned char* text = sqlite3_column_text(stmt_, col);
    return text ? reinterpret_cast<const char*>(text) : "";
  }
  template <typename T>
  std::vector<T> Blob(int col) const {
    const void* data = sqlite3_column_blob(stmt_, col);
    const int bytes = sqlite3_column_bytes(stmt_, col);
    if (bytes % sizeof(T) != 0) {
      const char* table = sqlite3_column_table_name(stmt_, col);
      const char* name = sqlite3_column_name(stmt_, col);
      ThrowInputError(
          path_,
          0,
          std::string(table ? table : "?") + "." + (name ? name : "?"),
          std::to_string(bytes) + " bytes, not a whole number of " +
              std::to_string(sizeof(T)) + "-byte values");
    }
    std::vector<T> out(bytes / sizeof(T));
    if (!out.empty()) std::memcpy(out.data(), data, out.size() * sizeof(T));
    return out;
  }
  bool IsNull(int col) const {
    return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) {
      throw std::runtime_error(path_ + ": SQLite bind failed: " +
                               sqlite3_errmsg(sqlite3_db_handle(stmt_)));
    }
  }
  sqlite3_stmt* stmt_ = nullptr;
  std::string path_;
};

std::vector<double> MatrixBlob(const Eigen::Matrix3d& m) {
  std::vector<double> out(9);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[3 * r + c] = m(r, c);
  }
  return out;
}

Eigen::Matrix3d MatrixFromBlob(const std::vector<double>& blob) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  if (blob.size() != 9) return m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = blob[3 * r + c];
  }
  return m;
}

std::vector<uint32_t> MatchesBlob(const std::vector<FeatureMatch>& matches,
                                  bool swap) {
  std::vector<uint32_t> out(2 * matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    out[2 * i] = swap ? matches[i].index2 : matches[i].index1;
    out[2 * i + 1] = swap ? matches[i].index1 : matches[i].index2;
  }
  return out;
}

std::vector<FeatureMatch> MatchesFromBlob(const std::vector<uint32_t>& blob,
                                          bool swap) {
  std::vector<FeatureMatch> out(blob.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].index1 = swap ? blob[2 * i + 1] : blob[2 * i];
    out[i].index2 = swap ? blob[2 * i] : blob[2 * i + 1];
  }
  return out;
}

}  // namespace

Database::Database(const std::string& path, OpenMode mode) : path_(path) {
  const int flags = mode == OpenMode::kReadOnly
                        ? SQLITE_OPEN_READONLY
                        : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(path + ": cannot open database: " + message);
  }
  sqlite3_busy_timeout(db_, 60000);
  if (mode == OpenMode::kReadOnly) {
    std::string missing;
    try {
      for (const char* table : {"cameras",
                                "images",
                                "keypoints",
                                "descriptors",
                                "matches",
                                "two_view_geometries"}) {
        Statement s(db_,
                    "SELECT 1 FROM sqlite_master WHERE type = 'table' AND "
                    "name = ?;",
                    path_);
        s.Bind(1, std::string(table));
        if (!s.Step()) {
          missing = table;
          break;
        }
      }
    } catch (...) {  // not an SQLite file
      sqlite3_close(db_);
      db_ = nullptr;
      throw;
    }
    if (!missing.empty()) {
      sqlite3_close(db_);
      db_ = nullptr;
      throw std::runtime_error(path + ": not a COLMAP database (no table '" +
                               missing + "')");
    }
    return;
  }
  Exec("PRAGMA foreign_keys = ON;");
  CreateTables();
}

Database::~Database() {
  if (db_ != nullptr) sqlite3_close(db_);
}

void Database::Exec(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : "?";
    sqlite3_free(error);
    throw std::runtime_error(path_ + ": SQLite: " + message + " in: " + sql);
  }
}

void Database::CreateTables() const {
  // Verbatim COLMAP 3.8 (src/base/database.cc, Create*Table).
  Exec(
      "CREATE TABLE IF NOT EXISTS cameras"
      "   (camera_id            INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
      "    model                INTEGER                             NOT NULL,"
      "    width                INTEGER                             NOT NULL,"
      "    height               INTEGER                             NOT NULL,"
      "    params               BLOB,"
      "    prior_focal_length   INTEGER                             NOT "
      "NULL);");
  Exec(
      "CREATE TABLE IF NOT EXISTS images"
      "   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
      "    name       TEXT                                NOT NULL UNIQUE,"
      "    camera_id  INTEGER                             NOT NULL,"
      "    prior_qw   REAL,"
      "    prior_qx   REAL,"
      "    prior_qy   REAL,"
      "    prior_qz   REAL,"
      "    prior_tx   REAL,"
      "    prior_ty   REAL,"
      "    prior_tz   REAL,"
      "CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < "
      "2147483647),"
      "FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));");
  Exec("CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);");
  Exec(
      "CREATE TABLE IF NOT EXISTS keypoints"
      "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
      "    rows      INTEGER               NOT NULL,"
      "    cols      INTEGER               NOT NULL,"
      "    data      BLOB,"
      "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);");
  Exec(
      "CREATE TABLE IF NOT EXISTS descriptors"
      "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
      "    rows      INTEGER               NOT NULL,"
      "    cols      INTEGER               NOT NULL,"
      "    data      BLOB,"
      "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);");
  Exec(
      "CREATE TABLE IF NOT EXISTS matches"
      "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
      "    rows     INTEGER               NOT NULL,"
      "    cols     INTEGER               NOT NULL,"
      "    data     BLOB);");
  Exec(
      "CREATE TABLE IF NOT EXISTS two_view_geometries"
      "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
      "    rows     INTEGER               NOT NULL,"
      "    cols     INTEGER               NOT NULL,"
      "    data     BLOB,"
      "    config   INTEGER               NOT NULL,"
      "    F        BLOB,"
      "    E        BLOB,"
      "    H        BLOB,"
      "    qvec     BLOB,"
      "    tvec     BLOB);");
  // aat's own bookkeeping.
  Exec(
      "CREATE TABLE IF NOT EXISTS aat_stage_hashes"
      "   (stage TEXT NOT NULL, item INTEGER NOT NULL, hash TEXT NOT NULL,"
      "    PRIMARY KEY(stage, item));");
  Exec(
      "CREATE TABLE IF NOT EXISTS aat_workspace"
      "   (key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);");
  Exec(
      "CREATE TABLE IF NOT EXISTS aat_match_stats"
      "   (pair_id INTEGER PRIMARY KEY NOT NULL,"
      "    num_features1 INTEGER, num_features2 INTEGER,"
      "    num_no_candidate INTEGER, num_ratio_rejected INTEGER,"
      "    num_mutual_rejected INTEGER, num_putative INTEGER,"
      "    num_inliers INTEGER, seconds REAL);");
}

uint64_t Database::PairId(ImageId image_id1, ImageId image_id2) {
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return kMaxNumImages * image_id1 + image_id2;
}

std::pair<ImageId, ImageId> Database::ImagePairFromPairId(uint64_t pair_id) {
  const ImageId image_id2 = static_cast<ImageId>(pair_id % kMaxNumImages);
  const ImageId image_id1 =
      static_cast<ImageId>((pair_id - image_id2) / kMaxNumImages);
  return {image_id1, image_id2};
}

Database::Transaction::Transaction(Database* database) : database_(database) {
  database_->Exec("BEGIN IMMEDIATE TRANSACTION;");
}

Database::Transaction::~Transaction() {
  if (!done_) {
    try {
      database_->Exec("ROLLBACK;");
    } catch (const std::exception& e) {
      LOG(ERROR) << e.what();
    }
  }
}

void Database::Transaction::Commit() {
  THROW_CHECK(!done_);
  FaultPoint(database_->path(), "COMMIT");
  database_->Exec("COMMIT;");
  done_ = true;
}

void Database::WriteCamera(const Camera& camera) {
  WriteColmapCamera(camera.camera_id,
                    kColmapFullOpenCvModelId,
                    camera.width_px,
                    camera.height_px,
                    ToFullOpenCvColmapCamera(camera).params);
}

void Database::WriteColmapCamera(CameraId camera_id,
                                 int model_id,
                                 int width_px,
                                 int height_px,
                                 const std::vector<double>& params) {
  THROW_CHECK_LT(static_cast<uint64_t>(camera_id), kMaxNumImages);
  Statement s(db_,
              "INSERT OR REPLACE INTO cameras(camera_id, model, width, "
              "height, params, prior_focal_length) VALUES(?, ?, ?, ?, ?, 1);",
              path_);
  s.Bind(1, camera_id)
      .Bind(2, model_id)
      .Bind(3, width_px)
      .Bind(4, height_px)
      .BindBlob(5, params.data(), params.size() * sizeof(double));
  s.Step();
}

void Database::WriteImage(ImageId image_id,
                          const std::string& name,
                          CameraId camera_id) {
  THROW_CHECK_LT(static_cast<uint64_t>(image_id), kMaxNumImages);
  // An UPSERT keeps the keypoints (INSERT OR REPLACE would delete the row
  // and cascade to them).
  Statement s(db_,
              "INSERT INTO images(image_id, name, camera_id) VALUES(?, ?, ?) "
              "ON CONFLICT(image_id) DO UPDATE SET name = excluded.name, "
              "camera_id = excluded.camera_id;",
              path_);
  s.Bind(1, image_id).Bind(2, name).Bind(3, camera_id);
  s.Step();
}

int Database::NumImages() const {
  Statement s(db_, "SELECT COUNT(*) FROM images;", path_);
  s.Step();
  return static_cast<int>(s.Int(0));
}

std::vector<std::pair<ImageId, std::string>> Database::ReadImages() const {
  Statement s(
      db_, "SELECT image_id, name FROM images ORDER BY image_id;", path_);
  std::vector<std::pair<ImageId, std::string>> out;
  while (s.Step()) out.emplace_back(static_cast<ImageId>(s.Int(0)), s.Text(1));
  return out;
}

std::optional<Database::ColmapCameraRow> Database::ReadCamera(
    CameraId camera_id) const {
  Statement s(db_,
              "SELECT model, width, height, params FROM cameras WHERE "
              "camera_id = ?;",
              path_);
  s.Bind(1, camera_id);
  if (!s.Step()) return std::nullopt;
  ColmapCameraRow row;
  row.model_id = static_cast<int>(s.Int(0));
  row.width_px = static_cast<int>(s.Int(1));
  row.height_px = static_cast<int>(s.Int(2));
  row.params = s.Blob<double>(3);
  return row;
}

void Database::WriteFeatures(ImageId image_id, const FeatureSet& features) {
  const size_t n = features.keypoints.size();
  THROW_CHECK_EQ(static_cast<size_t>(features.descriptors.rows), n);
  std::vector<float> keypoints(6 * n);
  for (size_t i = 0; i < n; ++i) {
    const Keypoint& kp = features.keypoints[i];
    const float c = kp.scale_px * std::cos(kp.orientation_rad);
    const float s = kp.scale_px * std::sin(kp.orientation_rad);
    float* row = &keypoints[6 * i];
    row[0] = static_cast<float>(kp.x_px + kColmapPixelOffset);
    row[1] = static_cast<float>(kp.y_px + kColmapPixelOffset);
    row[2] = c;
    row[3] = -s;
    row[4] = s;
    row[5] = c;
  }
  {
    Statement s(db_,
                "INSERT OR REPLACE INTO keypoints(image_id, rows, cols, data) "
                "VALUES(?, ?, 6, ?);",
                path_);
    s.Bind(1, image_id)
        .Bind(2, static_cast<int64_t>(n))
        .BindBlob(3, keypoints.data(), keypoints.size() * sizeof(float));
    s.Step();
  }
  cv::Mat descriptors = features.descriptors;
  if (n > 0) {
    THROW_CHECK_EQ(descriptors.type(), CV_8UC1);
    THROW_CHECK_EQ(descriptors.cols, 128);
    if (!descriptors.isContinuous()) descriptors = descriptors.clone();
  }
  Statement s(db_,
              "INSERT OR REPLACE INTO descriptors(image_id, rows, cols, data) "
              "VALUES(?, ?, 128, ?);",
              path_);
  s.Bind(1, image_id)
      .Bind(2, static_cast<int64_t>(n))
      .BindBlob(3, n > 0 ? descriptors.data : nullptr, n * 128);
  s.Step();
}

std::vector<Keypoint> Database::ReadKeypoints(ImageId image_id) const {
  Statement s(
      db_, "SELECT rows, cols, data FROM keypoints WHERE image_id = ?;", path_);
  s.Bind(1, image_id);
  std::vector<Keypoint> out;
  if (!s.Step()) return out;
  const int64_t rows = s.Int(0);
  const int64_t cols = s.Int(1);
  const std::vector<float> data = s.Blob<float>(2);
  const std::string image = "image_id " + std::to_string(image_id) + ": ";
  if (cols != 2 && cols != 4 && cols != 6) {
    ThrowInputError(path_,
                    0,
                    "keypoints.cols",
                    image + std::to_string(cols) + " (expected 2, 4 or 6)");
  }
  // Compared as data.size() / cols: rows * cols may overflow.
  if (rows < 0 || data.size() % cols != 0 ||
      static_cast<uint64_t>(rows) != data.size() / cols) {
    ThrowInputError(path_,
                    0,
                    "keypoints.data",
                    image + std::to_string(data.size()) + " values for " +
                        std::to_string(rows) + " rows of " +
                        std::to_string(cols));
  }
  out.resize(rows);
  for (int64_t i = 0; i < rows; ++i) {
    const float* row = &data[cols * i];
    Keypoint& kp = out[i];
    kp.x_px = static_cast<float>(row[0] - kColmapPixelOffset);
    kp.y_px = static_cast<float>(row[1] - kColmapPixelOffset);
    if (cols == 4) {  // x, y, scale, orientation
      kp.scale_px = row[2];
      kp.orientation_rad = row[3];
    } else if (cols == 6) {
      kp.scale_px = std::sqrt(row[2] * row[2] + row[4] * row[4]);
      kp.orientation_rad = std::atan2(row[4], row[2]);
    }
  }
  return out;
}

int Database::NumKeypoints(ImageId image_id) const {
  Statement s(db_, "SELECT rows FROM keypoints WHERE image_id = ?;", path_);
  s.Bind(1, image_id);
  return s.Step() ? static_cast<int>(s.Int(0)) : 0;
}

std::optional<FeatureSet> Database::ReadFeatures(ImageId image_id) const {
  FeatureSet features;
  {
    Statement s(db_, "SELECT 1 FROM keypoints WHERE image_id = ?;", path_);
    s.Bind(1, image_id);
    if (!s.Step()) return std::nullopt;
  }
  features.keypoints = ReadKeypoints(image_id);
  Statement s(db_,
              "SELECT rows, cols, data FROM descriptors WHERE image_id = ?;",
              path_);
  s.Bind(1, image_id);
  if (!s.Step()) return std::nullopt;
  const int64_t rows = s.Int(0);
  const int64_t cols = s.Int(1);
  const std::vector<uint8_t> data = s.Blob<uint8_t>(2);
  const std::string image = "image_id " + std::to_string(image_id) + ": ";
  if (cols != 128) {
    ThrowInputError(path_,
                    0,
                    "descriptors.cols",
                    image + std::to_string(cols) + " (expected 128)");
  }
  if (rows < 0 || static_cast<uint64_t>(rows) != features.keypoints.size()) {
    ThrowInputError(path_,
                    0,
                    "descriptors.rows",
                    image + std::to_string(rows) + " for " +
                        std::to_string(features.keypoints.size()) +
                        " keypoints");
  }
  if (data.size() != features.keypoints.size() * 128) {
    ThrowInputError(path_,
                    0,
                    "descriptors.data",
                    image + std::to_string(data.size()) + " bytes for " +
                        std::to_string(rows) + " rows of 128");
  }
  features.descriptors = cv::Mat(static_cast<int>(rows), 128, CV_8UC1);
  if (rows > 0)
    std::memcpy(features.descriptors.data, data.data(), data.size());
  // Image size from the image's camera.
  Statement c(db_,
              "SELECT cameras.width, cameras.height FROM images JOIN cameras "
              "ON images.camera_id = cameras.camera_id WHERE image_id = ?;",
              path_);
  c.Bind(1, image_id);
  if (c.Step()) {
    features.width_px = static_cast<int>(c.Int(0));
    features.height_px = static_cast<int>(c.Int(1));
  }
  return features;
}

void Database::WriteMatches(ImageId image_id1,
                            ImageId image_id2,
                            const std::vector<FeatureMatch>& matches) {
  const bool swap = image_id1 > image_id2;
  const std::vector<uint32_t> blob = MatchesBlob(matches, swap);
  Statement s(db_,
              "INSERT OR REPLACE INTO matches(pair_id, rows, cols, data) "
              "VALUES(?, ?, 2, ?);",
              path_);
  s.Bind(1, static_cast<int64_t>(PairId(image_id1, image_id2)))
      .Bind(2, static_cast<int64_t>(matches.size()))
      .BindBlob(3, blob.data(), blob.size() * sizeof(uint32_t));
  s.Step();
}

std::vector<FeatureMatch> Database::ReadMatches(ImageId image_id1,
                                                ImageId image_id2) const {
  Statement s(db_, "SELECT data FROM matches WHERE pair_id = ?;", path_);
  s.Bind(1, static_cast<int64_t>(PairId(image_id1, image_id2)));
  if (!s.Step()) return {};
  return MatchesFromBlob(s.Blob<uint32_t>(0), image_id1 > image_id2);
}

void Database::WriteTwoViewGeometry(ImageId image_id1,
                                    ImageId image_id2,
                                    const TwoViewGeometry& geometry) {
  const bool swap = image_id1 > image_id2;
  TwoViewGeometry g = geometry;
  if (swap) {
    // The geometry of (2, 1): transposed matrices, inverse relative pose.
    g.essential.transposeInPlace();
    g.fundamental.transposeInPlace();
    if (g.homography.determinant() != 0.0)
      g.homography = g.homography.inverse();
    const Eigen::Quaterniond q(g.qvec[0], g.qvec[1], g.qvec[2], g.qvec[3]);
    const Eigen::Quaterniond qi = q.conjugate();
    g.tvec = -(qi * g.tvec);
    g.qvec = Eigen::Vector4d(qi.w(), qi.x(), qi.y(), qi.z());
  }
  const std::vector<uint32_t> blob = MatchesBlob(geometry.inlier_matches, swap);
  const std::vector<double> f = MatrixBlob(g.fundamental);
  const std::vector<double> e = MatrixBlob(g.essential);
  const std::vector<double> h = MatrixBlob(g.homography);
  Statement s(db_,
              "INSERT OR REPLACE INTO two_view_geometries(pair_id, rows, "
              "cols, data, config, F, E, H, qvec, tvec) VALUES(?, ?, 2, ?, ?, "
              "?, ?, ?, ?, ?);",
              path_);
  s.Bind(1, static_cast<int64_t>(PairId(image_id1, image_id2)))
      .Bind(2, static_cast<int64_t>(geometry.inlier_matches.size()))
      .BindBlob(3, blob.data(), blob.size() * sizeof(uint32_t))
      .Bind(4, static_cast<int64_t>(g.config))
      .BindBlob(5, f.data(), f.size() * sizeof(double))
      .BindBlob(6, e.data(), e.size() * sizeof(double))
      .BindBlob(7, h.data(), h.size() * sizeof(double))
      .BindBlob(8, g.qvec.data(), 4 * sizeof(double))
      .BindBlob(9, g.tvec.data(), 3 * sizeof(double));
  s.Step();
}

std::optional<TwoViewGeometry> Database::ReadTwoViewGeometry(
    ImageId image_id1, ImageId image_id2) const {
  Statement s(db_,
              "SELECT data, config, F, E, H, qvec, tvec FROM "
              "two_view_geometries WHERE pair_id = ?;",
              path_);
  s.Bind(1, static_cast<int64_t>(PairId(image_id1, image_id2)));
  if (!s.Step()) return std::nullopt;
  const bool swap = image_id1 > image_id2;
  TwoViewGeometry g;
  g.inlier_matches = MatchesFromBlob(s.Blob<uint32_t>(0), swap);
  g.config = static_cast<TwoViewConfig>(s.Int(1));
  g.fundamental = MatrixFromBlob(s.Blob<double>(2));
  g.essential = MatrixFromBlob(s.Blob<double>(3));
  g.homography = MatrixFromBlob(s.Blob<double>(4));
  const std::vector<double> q = s.Blob<double>(5);
  const std::vector<double> t = s.Blob<double>(6);
  if (q.size() == 4) g.qvec = Eigen::Vector4d(q[0], q[1], q[2], q[3]);
  if (t.size() == 3) g.tvec = Eigen::Vector3d(t[0], t[1], t[2]);
  if (swap) {
    g.essential.transposeInPlace();
    g.fundamental.transposeInPlace();
    if (g.homography.determinant() != 0.0)
      g.homography = g.homography.inverse();
    const Eigen::Quaterniond qi =
        Eigen::Quaterniond(g.qvec[0], g.qvec[1], g.qvec[2], g.qvec[3])
            .conjugate();
    g.tvec = -(qi * g.tvec);
    g.qvec = Eigen::Vector4d(qi.w(), qi.x(), qi.y(), qi.z());
  }
  return g;
}

std::vector<std::pair<ImageId, ImageId>> Database::ReadTwoViewGeometryPairs()
    const {
  Statement s(
      db_, "SELECT pair_id FROM two_view_geometries ORDER BY pair_id;", path_);
  std::vector<std::pair<ImageId, ImageId>> out;
  while (s.Step()) out.push_back(ImagePairFromPairId(s.Int(0)));
  return out;
}

void Database::DeletePair(ImageId image_id1, ImageId image_id2) {
  const int64_t pair_id = PairId(image_id1, image_id2);
  for (const char* table :
       {"matches", "two_view_geometries", "aat_match_stats"}) {
    Statement s(db_,
                std::string("DELETE FROM ") + table + " WHERE pair_id = ?;",
                path_);
    s.Bind(1, pair_id);
    s.Step();
  }
}

void Database::WriteMatchStats(ImageId image_id1,
                               ImageId image_id2,
                               const PairMatchStats& st) {
  Statement s(db_,
              "INSERT OR REPLACE INTO aat_match_stats VALUES(?, ?, ?, ?, ?, "
              "?, ?, ?, ?);",
              path_);
  const bool swap = image_id1 > image_id2;
  s.Bind(1, static_cast<int64_t>(PairId(image_id1, image_id2)))
      .Bind(2, swap ? st.num_features2 : st.num_features1)
      .Bind(3, swap ? st.num_features1 : st.num_features2)
      .Bind(4, st.num_no_candidate)
      .Bind(5, st.num_ratio_rejected)
      .Bind(6, st.num_mutual_rejected)
      .Bind(7, st.num_putative)
      .Bind(8, st.num_inliers);
  s.BindDouble(9, st.seconds);
  s.Step();
}

std::optional<PairMatchStats> Database::ReadMatchStats(
    ImageId image_id1, ImageId image_id2) const {
  Statement s(db_,
              "SELECT num_features1, num_features2, num_no_candidate, "
              "num_ratio_rejected, num_mutual_rejected, num_putative, "
              "num_inliers, seconds FROM aat_match_stats WHERE pair_id = ?;",
              path_);
  s.Bind(1, static_cast<int64_t>(PairId(image_id1, image_id2)));
  if (!s.Step()) return std::nullopt;
  PairMatchStats st;
  const bool swap = image_id1 > image_id2;
  st.num_features1 = static_cast<int>(s.Int(swap ? 1 : 0));
  st.num_features2 = static_cast<int>(s.Int(swap ? 0 : 1));
  st.num_no_candidate = static_cast<int>(s.Int(2));
  st.num_ratio_rejected = static_cast<int>(s.Int(3));
  st.num_mutual_rejected = static_cast<int>(s.Int(4));
  st.num_putative = static_cast<int>(s.Int(5));
  st.num_inliers = static_cast<int>(s.Int(6));
  st.seconds = s.Double(7);
  return st;
}

std::optional<std::string> Database::ReadWorkspaceValue(
    const std::string& key) const {
  Statement s(db_, "SELECT value FROM aat_workspace WHERE key = ?;", path_);
  s.Bind(1, key);
  if (!s.Step()) return std::nullopt;
  return s.Text(0);
}

void Database::WriteWorkspaceValue(const std::string& key,
                                   const std::string& value) {
  Statement s(db_,
              "INSERT OR REPLACE INTO aat_workspace(key, value) VALUES(?, ?);",
              path_);
  s.Bind(1, key).Bind(2, value);
  s.Step();
}

std::string Database::ReadStageHash(const std::string& stage,
                                    uint64_t item) const {
  Statement s(db_,
              "SELECT hash FROM aat_stage_hashes WHERE stage = ? AND item = ?;",
              path_);
  s.Bind(1, stage).Bind(2, static_cast<int64_t>(item));
  return s.Step() ? s.Text(0) : "";
}

void Database::WriteStageHash(const std::string& stage,
                              uint64_t item,
                              const std::string& hash) {
  Statement s(db_,
              "INSERT OR REPLACE INTO aat_stage_hashes(stage, item, hash) "
              "VALUES(?, ?, ?);",
              path_);
  s.Bind(1, stage).Bind(2, static_cast<int64_t>(item)).Bind(3, hash);
  s.Step();
}

}  // namespace aat

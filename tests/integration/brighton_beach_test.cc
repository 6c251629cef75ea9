// SPDX-License-Identifier: BSD-3-Clause
// `aat run` on a real drone folder without any CSV (issue 7, item 3):
// ../shared/data/brighton_beach (README.txt there), 18 DJI Phantom 3 images
// of 4000 x 2250 px in three strips, consumer GNSS, gimbal attitudes, no
// GCPs. project.yaml names only the CRS and the image folder; the run uses
// the defaults of such a folder (docs/project-file.md) and the `auto`
// calibration set. The outputs are checked against what the run did not
// compute:
//  - exif_pose_metadata.csv, exiftool's reading of the same EXIF/XMP (the
//    run reads it with Exiv2), through PROJ: every image oriented, each
//    adjusted projection centre within consumer-GNSS distance of its GNSS
//    position, the RMS of the differences within the GNSS sigma, and
//    gnss_imu_residuals.csv equal to those differences;
//  - the COLMAP export reprojected with OpenCV's camera model
//    (cv::projectPoints with the exported parameters): RMS below 1 px;
//  - the flight plan (README: three strips of six images, alternate
//    headings, file names in time order): three straight, parallel strips
//    of six, flown in alternating directions, spaced as the GNSS positions
//    say; the run's strip ids give the same partition;
//  - the barometric height above the take-off point (RelativeAltitude,
//    README: ~40 m; the take-off point lies on the beach that the block
//    covers): the flying height above the tie points, and the tie points
//    within the height range of OpenDroneMap's dense cloud of the scene
//    (README, model.laz: 156.1-168.9 m in the same vertical datum);
//  - COLMAP's `model_analyzer` on the COLMAP export: the points, mean track
//    length and observations per image of report.json's tie-point section
//    are COLMAP's count of the same model (skipped without colmap).
// Skipped (GTEST_SKIP) when the data set is absent.
#include "core/geodesy.h"
#include "io/colmap_model.h"
#include "io/csv.h"
#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;

// The GNSS sigma of a folder read from EXIF (docs/project-file.md: DJI's
// hover accuracy, horizontal 1.5 m, vertical 0.5 m).
const Eigen::Vector3d kGnssSigmaM(1.5, 1.5, 0.5);

std::string DataDir() {
  const std::string shared = testing::SharedDataDir();
  return shared.empty() ? "" : shared + "/brighton_beach";
}

double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return values.empty() ? 0.0 : std::sqrt(sum / values.size());
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// One image: truth from exiftool, result from the run.
struct ImageRecord {
  std::string name;
  Eigen::Vector3d gnss_in_crs = Eigen::Vector3d::Zero();  // E, N, h
  double relative_altitude_m = 0.0;
  double time_s = 0.0;  // seconds of the day
  int truth_strip = 0;  // README: file-name order, six per strip
  bool oriented = false;
  Eigen::Vector3d center_in_crs = Eigen::Vector3d::Zero();
  Eigen::Vector3d center_in_mapping = Eigen::Vector3d::Zero();
  Eigen::Matrix3d mapping_from_camera = Eigen::Matrix3d::Identity();
  int run_strip = 0;
  std::optional<Eigen::Vector3d> csv_gnss_residual_m;
};

class BrightonBeachTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (DataDir().empty() || !fs::is_directory(DataDir() + "/images")) return;
    dir_ = new testing::TempDir();
    testing::WriteTextFile(
        *dir_ / "project.yaml",
        "crs: EPSG:32615\nimages: " + DataDir() + "/images\n");
    // Detection at half resolution with refinement at full resolution, 3000
    // keypoints per image: about 2-3 minutes on 2 cores.
    const auto start = std::chrono::steady_clock::now();
    rc_ = testing::RunCommand(testing::AatExecutable() + " run " +
                                  (*dir_ / "project.yaml") + " --out " +
                                  (*dir_ / "out") +
                                  " --no-html --detection-level 1"
                                  " --max-features 3000",
                              log_);
    seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (dir_ == nullptr) {
      GTEST_SKIP() << "../shared/data/brighton_beach is absent";
    }
    ASSERT_EQ(rc_, 0) << *log_;
    ReadRecords();
  }
  static std::string Out(const std::string& file) {
    return *dir_ / ("out/" + file);
  }

  void ReadRecords() {
    const CsvTable truth =
        CsvTable::Read(DataDir() + "/exif_pose_metadata.csv", {});
    const CrsTransformer utm("EPSG:32615");
    for (size_t r = 0; r < truth.NumRows(); ++r) {
      ImageRecord record;
      record.name = truth.GetString(r, "file");
      record.gnss_in_crs =
          utm.CrsFromGeodetic(Eigen::Vector3d(truth.GetDouble(r, "lat"),
                                              truth.GetDouble(r, "lon"),
                                              truth.GetDouble(r, "gps_alt_m")));
      record.relative_altitude_m = truth.GetDouble(r, "rel_alt_m");
      const std::string t = truth.GetString(r, "datetime_original");
      record.time_s = 3600.0 * std::stoi(t.substr(11, 2)) +
                      60.0 * std::stoi(t.substr(14, 2)) +
                      std::stoi(t.substr(17, 2));
      record.truth_strip = static_cast<int>(r) / 6 + 1;
      records_.push_back(record);
    }
    std::map<std::string, ImageRecord*> by_name;
    for (ImageRecord& record : records_) by_name[record.name] = &record;

    const CsvTable orientation =
        CsvTable::Read(Out("adjustment/orientation.csv"), {});
    for (size_t r = 0; r < orientation.NumRows(); ++r) {
      ImageRecord* record = by_name.at(orientation.GetString(r, "image"));
      record->oriented = true;
      for (int i = 0; i < 3; ++i) {
        record->center_in_crs[i] =
            orientation.GetDouble(r, std::string("XYZ").substr(i, 1) + "0");
        record->center_in_mapping[i] =
            orientation.GetDouble(r, std::string("XYZ").substr(i, 1) + "0_m");
      }
      // R(omega, phi, kappa) = Rx Ry Rz (degrees: angle_unit default).
      const double kDeg = M_PI / 180.0;
      record->mapping_from_camera =
          (Eigen::AngleAxisd(kDeg * orientation.GetDouble(r, "omega"),
                             Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(kDeg * orientation.GetDouble(r, "phi"),
                             Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(kDeg * orientation.GetDouble(r, "kappa"),
                             Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
    }
    const CsvTable residuals =
        CsvTable::Read(Out("adjustment/gnss_imu_residuals.csv"), {});
    for (size_t r = 0; r < residuals.NumRows(); ++r) {
      ImageRecord* record = by_name.at(residuals.GetString(r, "image"));
      record->run_strip = static_cast<int>(residuals.GetInteger(r, "strip"));
      const auto vx = residuals.GetOptionalDouble(r, "vX");
      if (vx) {
        record->csv_gnss_residual_m = Eigen::Vector3d(
            *vx, residuals.GetDouble(r, "vY"), residuals.GetDouble(r, "vZ"));
      }
    }
  }

  static testing::TempDir* dir_;
  static int rc_;
  static std::string* log_;
  static double seconds_;
  std::vector<ImageRecord> records_;
};
testing::TempDir* BrightonBeachTest::dir_ = nullptr;
int BrightonBeachTest::rc_ = -1;
std::string* BrightonBeachTest::log_ = new std::string();
double BrightonBeachTest::seconds_ = 0.0;

TEST_F(BrightonBeachTest, EveryImageOriented) {
  ASSERT_EQ(records_.size(), 18u);
  for (const ImageRecord& record : records_) {
    EXPECT_TRUE(record.oriented) << record.name;
  }
  std::printf("[ run     ] %.1f s for the whole run\n", seconds_);
  // The run's own summary lines (for the record; the checks below compare
  // with independent data).
  for (const char* key : {"heading check:",
                          "  sigma0 ",
                          "  residuals gnss:",
                          "  residuals imu:",
                          "  largest GNSS residual:",
                          "images oriented:"}) {
    const size_t at = log_->rfind(key);
    if (at != std::string::npos) {
      std::printf("[ run     ] %s\n",
                  log_->substr(at, log_->find('\n', at) - at).c_str());
    }
  }
  for (const char* stage : {"extract", "pairs", "match", "tracks", "adjust"}) {
    const size_t at = log_->find(std::string("stage ") + stage + ":");
    if (at != std::string::npos) {
      std::printf("[ run     ] %s\n",
                  log_->substr(at, log_->find('\n', at) - at).c_str());
    }
  }
}

// The adjusted projection centres against the GNSS positions (the lever arm
// is zero, the GNSS shift fixed: they are the GNSS residuals).
TEST_F(BrightonBeachTest, CentresAgreeWithTheGnssPositions) {
  std::vector<double> d[3];
  double largest_m = 0.0;
  std::string largest_image;
  for (const ImageRecord& record : records_) {
    if (!record.oriented) continue;
    const Eigen::Vector3d diff = record.center_in_crs - record.gnss_in_crs;
    SCOPED_TRACE(record.name);
    EXPECT_LT(diff.head<2>().norm(), 3.0);  // a few metres
    EXPECT_LT(std::abs(diff.z()), 1.5);
    for (int i = 0; i < 3; ++i) d[i].push_back(diff[i]);
    if (diff.norm() > largest_m) {
      largest_m = diff.norm();
      largest_image = record.name;
    }
    // The run's residual file says the same (mapping frame vs UTM grid: the
    // meridian convergence here is 0.73 deg, 1.3 cm over a metre).
    ASSERT_TRUE(record.csv_gnss_residual_m.has_value());
    EXPECT_LT((*record.csv_gnss_residual_m - diff).norm(),
              0.015 * diff.norm() + 0.005);
  }
  const Eigen::Vector3d rms(Rms(d[0]), Rms(d[1]), Rms(d[2]));
  std::printf(
      "[ gnss    ] centre - GNSS RMS E/N/h %.3f %.3f %.3f m, largest "
      "%.3f m (%s)\n",
      rms.x(),
      rms.y(),
      rms.z(),
      largest_m,
      largest_image.c_str());
  // Consistent with the sigma: an RMS well above it would mean the
  // adjustment disagrees with the GNSS beyond its noise.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(rms[i], kGnssSigmaM[i]) << "ENh"[i];
    EXPECT_GT(rms[i], 0.0) << "ENh"[i];
  }
}

// The exported COLMAP model reprojected with OpenCV.
TEST_F(BrightonBeachTest, ReprojectionRmsBelowOnePixel) {
  const ColmapTextModel model = ReadColmapTextModel(Out("colmap"));
  for (const auto& [id, camera] : model.cameras) {
    ASSERT_TRUE(camera.model == "OPENCV" || camera.model == "FULL_OPENCV")
        << camera.model;
  }
  ASSERT_EQ(model.images.size(), 18u);
  // OpenCV pose of every image.
  std::map<ImageId, std::pair<cv::Mat, cv::Mat>> rvec_tvec;
  for (const auto& [id, im] : model.images) {
    const Eigen::Matrix3d r =
        Eigen::Quaterniond(
            im.qvec_wxyz[0], im.qvec_wxyz[1], im.qvec_wxyz[2], im.qvec_wxyz[3])
            .toRotationMatrix();
    cv::Mat rmat(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) rmat.at<double>(a, b) = r(a, b);
      tvec.at<double>(a) = im.tvec[a];
    }
    cv::Rodrigues(rmat, rvec);
    rvec_tvec[id] = {rvec, tvec};
  }
  std::vector<double> errors_px;
  const int num_points = static_cast<int>(model.points.size());
  for (const auto& [id, point] : model.points) {
    for (const auto& [image_id, index] : point.track) {
      const ColmapModelImage& im = model.images.at(image_id);
      const std::vector<double>& k = model.cameras.at(im.camera_id).params;
      // COLMAP pixels (0.5 at the centre of the top-left pixel).
      const cv::Mat camera_matrix =
          (cv::Mat_<double>(3, 3) << k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
      std::vector<double> distortion(k.begin() + 4, k.end());
      std::vector<cv::Point2d> projected;
      const Eigen::Vector3d& x = point.position;
      cv::projectPoints(std::vector<cv::Point3d>{{x.x(), x.y(), x.z()}},
                        rvec_tvec.at(image_id).first,
                        rvec_tvec.at(image_id).second,
                        camera_matrix,
                        distortion,
                        projected);
      const Eigen::Vector2d& observed = im.points2d_px.at(index);
      errors_px.push_back(projected[0].x - observed.x());
      errors_px.push_back(projected[0].y - observed.y());
    }
  }
  const double rms_px = Rms(errors_px);
  std::printf(
      "[ reproj  ] %d tie points, %zu observations, RMS %.3f px (x "
      "and y pooled)\n",
      num_points,
      errors_px.size() / 2,
      rms_px);
  EXPECT_GT(num_points, 1000);
  EXPECT_LT(rms_px, 1.0);
}

// The flight plan: three strips of six, straight, parallel, flown in
// alternating directions, spaced as the GNSS positions say.
TEST_F(BrightonBeachTest, ThreeStripsRecovered) {
  // The truth itself: in time order, and every gap between strips longer
  // than every interval within one (README: 7 s interval).
  double longest_within = 0.0, shortest_between = 1e9;
  for (size_t i = 1; i < records_.size(); ++i) {
    const double gap = records_[i].time_s - records_[i - 1].time_s;
    ASSERT_GT(gap, 0.0);
    if (records_[i].truth_strip == records_[i - 1].truth_strip) {
      longest_within = std::max(longest_within, gap);
    } else {
      shortest_between = std::min(shortest_between, gap);
    }
  }
  ASSERT_LT(longest_within, shortest_between);

  // The run's strips: the same partition.
  std::map<int, int> run_of_truth;
  for (const ImageRecord& record : records_) {
    ASSERT_GT(record.run_strip, 0) << record.name;
    const auto [it, inserted] =
        run_of_truth.emplace(record.truth_strip, record.run_strip);
    EXPECT_EQ(it->second, record.run_strip) << record.name;
  }
  std::set<int> distinct;
  for (const auto& [truth, run] : run_of_truth) distinct.insert(run);
  EXPECT_EQ(distinct.size(), 3u);

  // Geometry of the adjusted centres, per strip: direction of travel (first
  // to last image), straightness, and the strip's line.
  struct Line {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero(), travel;
    double max_offset_m = 0.0;
  };
  auto fit = [&](int strip, bool adjusted) {
    std::vector<Eigen::Vector2d> xy;
    for (const ImageRecord& r : records_) {
      if (r.truth_strip != strip) continue;
      xy.push_back((adjusted ? r.center_in_crs : r.gnss_in_crs).head<2>());
    }
    Line line;
    for (const Eigen::Vector2d& p : xy) line.mean += p / xy.size();
    line.travel = (xy.back() - xy.front()).normalized();
    const Eigen::Vector2d normal(-line.travel.y(), line.travel.x());
    for (const Eigen::Vector2d& p : xy) {
      line.max_offset_m =
          std::max(line.max_offset_m, std::abs((p - line.mean).dot(normal)));
    }
    return line;
  };
  Line lines[3], gnss[3];
  for (int s = 0; s < 3; ++s) {
    lines[s] = fit(s + 1, true);
    gnss[s] = fit(s + 1, false);
    EXPECT_LT(lines[s].max_offset_m, 2.0) << "strip " << s + 1;
  }
  for (int s = 0; s + 1 < 3; ++s) {
    // Alternating directions, parallel within 5 deg.
    const double cos_angle = lines[s].travel.dot(lines[s + 1].travel);
    EXPECT_LT(cos_angle, -std::cos(5.0 * M_PI / 180.0)) << s + 1;
    // Spacing across the strips, against the GNSS positions.
    const Eigen::Vector2d normal(-lines[0].travel.y(), lines[0].travel.x());
    const double spacing = (lines[s + 1].mean - lines[s].mean).dot(normal);
    const double gnss_spacing = (gnss[s + 1].mean - gnss[s].mean).dot(normal);
    std::printf("[ strips  ] strips %d-%d: spacing %.2f m (GNSS %.2f m)\n",
                s + 1,
                s + 2,
                spacing,
                gnss_spacing);
    // The difference of two strip means of 6 GNSS positions at 1.5 m each
    // has a sigma of 0.87 m: within 3 sigma.
    EXPECT_GT(std::abs(spacing), 15.0);
    EXPECT_NEAR(spacing, gnss_spacing, 2.6);
  }
  // Every camera looks the same way (image y' along +45 deg, NE): the middle
  // strip was flown backwards, whatever its yaw metadata says (the heading
  // check of the run found it from the image geometry).
  for (const ImageRecord& r : records_) {
    const Eigen::Vector3d y = r.mapping_from_camera.col(1);
    const double azimuth_deg = std::atan2(y.x(), y.y()) * 180.0 / M_PI;
    EXPECT_NEAR(azimuth_deg, 45.0, 20.0) << r.name;
  }
}

// Heights: cameras above the tie points as the barometer says.
TEST_F(BrightonBeachTest, FlyingHeightFromTheTiePoints) {
  std::vector<double> z;
  {
    std::ifstream in(Out("colmap/points3D.txt"));
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s(line);
      long id;
      double x, y, h;
      s >> id >> x >> y >> h;
      z.push_back(h);
    }
  }
  ASSERT_GT(z.size(), 1000u);
  std::vector<double> camera_z, relative;
  for (const ImageRecord& r : records_) {
    camera_z.push_back(r.center_in_mapping.z());
    relative.push_back(r.relative_altitude_m);
  }
  const double flying_height_m = Median(camera_z) - Median(z);
  std::sort(z.begin(), z.end());
  const double p5 = z[z.size() / 20], p95 = z[z.size() - 1 - z.size() / 20];
  std::printf(
      "[ heights ] flying height above the median tie point %.2f m "
      "(barometer %.2f m above take-off); tie points 5-95 %% "
      "%.2f-%.2f m\n",
      flying_height_m,
      Median(relative),
      p5,
      p95);
  EXPECT_NEAR(flying_height_m, Median(relative), 6.0);
  // The mapping frame's Z is the ellipsoidal height to < 1 mm here (origin at
  // height 0, 50 m from the block's centre), the heights of ODM's cloud are
  // DJI's altitudes as ours.
  EXPECT_GT(p5, 156.1 - 2.0);
  EXPECT_LT(p95, 168.9 + 2.0);
}

// The tie-point section of report.json counted by COLMAP: model_analyzer
// on the exported model.
TEST_F(BrightonBeachTest, TiePointSectionAsColmapCountsIt) {
  if (std::system("command -v colmap > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "colmap is not installed";
  std::string output;
  ASSERT_EQ(
      testing::RunCommand(
          "colmap model_analyzer --path '" + Out("colmap") + "'", &output),
      0)
      << output;
  const auto figure = [&](const std::string& label) {
    const size_t at = output.find(label + ": ");
    EXPECT_NE(at, std::string::npos) << label << " not in:\n" << output;
    return at == std::string::npos
               ? -1.0
               : std::stod(output.substr(at + label.size() + 2));
  };
  const YAML::Node report = YAML::LoadFile(Out("report/report.json"));
  const YAML::Node tp = report["iso"]["tie_points"];
  ASSERT_TRUE(tp) << "no ISO tie-point section";
  int rays = 0, observations = 0;
  for (const YAML::Node& bin : tp["rays_histogram"])
    rays += bin[0].as<int>() * bin[1].as<int>();
  for (const YAML::Node& image : tp["images"])
    observations += image["num_points"].as<int>();
  const double points = tp["num_points"].as<double>();
  const double images = static_cast<double>(tp["images"].size());
  std::printf(
      "[ colmap  ] model_analyzer: %.0f points, track %.3f, %.1f obs/image, "
      "reprojection %.3f px; report.json: %.0f points, track %.3f, %.1f "
      "obs/image\n",
      figure("Points"),
      figure("Mean track length"),
      figure("Mean observations per image"),
      figure("Mean reprojection error"),
      points,
      rays / points,
      observations / images);
  EXPECT_EQ(figure("Registered images"), images);
  EXPECT_EQ(figure("Points"), points);
  EXPECT_NEAR(figure("Mean track length"), rays / points, 1e-5);
  EXPECT_NEAR(
      figure("Mean observations per image"), observations / images, 1e-5);
  EXPECT_EQ(observations, rays);
}

}  // namespace
}  // namespace aat

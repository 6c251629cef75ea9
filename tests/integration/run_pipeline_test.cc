// SPDX-License-Identifier: BSD-3-Clause
// `aat run` end to end (issue 7):
//  - Interruption: a run killed (SIGKILL) during matching and rerun ends with
//    the same orientation table and calibration as an uninterrupted run.
//  - COLMAP interop: the exported text model is read by `colmap
//    model_analyzer` (registered images, points, observations) and our
//    points reprojected through COLMAP's camera model (cv::projectPoints
//    with the exported OPENCV parameters) give our adjusted residuals; the
//    verified matches of a database made by COLMAP's feature_extractor and
//    exhaustive_matcher imported as tie points (`--colmap-database`).
//  - On the simulator's `rendered-small` block (when `aat simulate` has the
//    preset): every image oriented, ISO RMS at the ICPs within 1.5x of the
//    predicted precision, boresight and GNSS shift within 3 sigma of truth.
// Without the preset, a hand-made block (two strips of four rendered views
// of a textured plane, exact GNSS/IMU) is used for the first two.
#include "core/geodesy.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"
#include "io/colmap_model.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/synthetic_views.h"
#include "simulation/truth.h"
#include "tests/integration/handmade_block.h"
#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <regex>
#include <signal.h>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace aat {
namespace {

namespace fs = std::filesystem;

// The project under test and the flags of `aat run` for it.
struct TestBlock {
  std::string project;
  std::string flags;
  bool rendered_small = false;
};

std::string Aat() { return testing::AatExecutable(); }

bool HasRenderedSmall() {
  std::string out;
  testing::RunCommand(Aat() + " simulate --help", &out);
  return out.find("rendered-small") != std::string::npos;
}

// The first project.yaml below `dir` (the simulator writes one folder per
// project).
std::string FindProject(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().filename() == "project.yaml") {
      found.push_back(entry.path().string());
    }
  }
  std::sort(found.begin(), found.end());
  return found.empty() ? "" : found.front();
}

// One block for the whole suite, and one uninterrupted reference run.
class RunPipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (Aat().empty() || !fs::exists(Aat())) return;
    dir_ = new testing::TempDir();
    block_ = new TestBlock();
    if (HasRenderedSmall()) {
      std::string out;
      const int rc = testing::RunCommand(Aat() +
                                             " simulate --preset "
                                             "rendered-small --seed 1 --out " +
                                             (*dir_ / "sim"),
                                         &out);
      if (rc == 0) {
        block_->project = FindProject(*dir_ / "sim");
        block_->flags = "--max-features 2000 --calibration 9";
        block_->rendered_small = true;
      }
    }
    if (block_->project.empty()) {
      block_->project = testing::WriteHandMadeBlock(*dir_ / "handmade");
      block_->flags = testing::kHandMadeBlockFlags;
    }
    const auto start = std::chrono::steady_clock::now();
    reference_rc_ = testing::RunCommand(Aat() + " run " + block_->project +
                                            " --out " + (*dir_ / "reference") +
                                            " --no-html " + block_->flags,
                                        reference_log_);
    reference_seconds_ =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete block_;
    dir_ = nullptr;
    block_ = nullptr;
  }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << "aat executable not built";
    ASSERT_EQ(reference_rc_, 0) << *reference_log_;
  }
  static std::string Reference(const std::string& file) {
    return *dir_ / ("reference/" + file);
  }

  static testing::TempDir* dir_;
  static TestBlock* block_;
  static int reference_rc_;
  static std::string* reference_log_;
  static double reference_seconds_;
};
testing::TempDir* RunPipelineTest::dir_ = nullptr;
TestBlock* RunPipelineTest::block_ = nullptr;
int RunPipelineTest::reference_rc_ = -1;
std::string* RunPipelineTest::reference_log_ = new std::string();
double RunPipelineTest::reference_seconds_ = 0.0;

// Every number of two text files, in order; equal within `tolerance`
// (relative to max(1, |value|)) and the non-number text identical.
void ExpectSameNumbers(const std::string& a_path,
                       const std::string& b_path,
                       double tolerance) {
  const double worst = testing::ExpectSameNumbers(testing::ReadTextFile(a_path),
                                                  testing::ReadTextFile(b_path),
                                                  tolerance,
                                                  a_path + " vs " + b_path);
  std::printf("[ compare ] %s: largest relative difference %.3g\n",
              fs::path(a_path).filename().c_str(),
              worst);
}

TEST_F(RunPipelineTest, TimingLinePerStage) {
  for (const char* stage : {"extract",
                            "pairs",
                            "match",
                            "tracks",
                            "orientation",
                            "adjust",
                            "evaluate",
                            "export"}) {
    const std::regex line(std::string("stage ") + stage + ": ([0-9.]+) s");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(*reference_log_, m, line)) << stage << "\n"
                                                             << *reference_log_;
    std::printf("[ timing  ] stage %s: %s s\n", stage, m[1].str().c_str());
  }
  std::printf("[ timing  ] total %.1f s (%s)\n",
              reference_seconds_,
              block_->rendered_small ? "rendered-small" : "hand-made block");
}

// SIGKILL during matching, then a rerun: the same result as the reference
// (matching is deterministic: FLANN's single kd-tree, per-pair RNG seeds).
TEST_F(RunPipelineTest, InterruptedRunResumesToTheSameResult) {
  const std::string out = *dir_ / "interrupted";
  const std::string log = *dir_ / "interrupted.log";
  std::string pid_text;
  ASSERT_EQ(testing::RunCommand(Aat() + " run " + block_->project + " --out " +
                                    out + " --no-html " + block_->flags +
                                    " > " + log + " 2>&1 & echo $!",
                                &pid_text),
            0);
  const pid_t pid = std::stoi(pid_text);
  // Matching has started once the pairs stage reports; kill as soon as the
  // workspace database holds the first matched pair (guided matching of a
  // small block takes only seconds).
  bool in_matching = false;
  for (int i = 0; i < 6000 && !in_matching; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    in_matching =
        testing::ReadTextFile(log).find("stage pairs:") != std::string::npos;
  }
  ASSERT_TRUE(in_matching) << testing::ReadTextFile(log);
  const std::string database = out + "/workspace/database.db";
  bool matched_one = false;
  for (int i = 0; i < 12000 && !matched_one; ++i) {
    try {
      matched_one = !Database(database, Database::OpenMode::kReadOnly)
                         .ReadTwoViewGeometryPairs()
                         .empty();
    } catch (const std::exception&) {  // locked by the writer: try again
    }
    if (!matched_one) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(matched_one) << testing::ReadTextFile(log);
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  for (int i = 0; i < 500 && kill(pid, 0) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::string killed_log = testing::ReadTextFile(log);
  EXPECT_EQ(killed_log.find("stage match:"), std::string::npos)
      << "matching finished before the kill:\n"
      << killed_log;
  EXPECT_FALSE(fs::exists(out + "/adjustment/orientation.csv"));

  std::string rerun_log;
  ASSERT_EQ(testing::RunCommand(Aat() + " run " + block_->project + " --out " +
                                    out + " --no-html " + block_->flags,
                                &rerun_log),
            0)
      << rerun_log;
  // Finished stages are not redone; matching skips the pairs done before.
  EXPECT_NE(rerun_log.find("stage pairs: 0.0 s (done before, skipped)"),
            std::string::npos)
      << rerun_log;
  const std::smatch m = [&] {
    std::smatch r;
    std::regex_search(rerun_log,
                      r,
                      std::regex("([0-9]+) unchanged, [0-9]+ "
                                 "without features"));
    return r;
  }();
  ASSERT_FALSE(m.empty()) << rerun_log;
  std::printf("[ resume  ] pairs matched before the kill: %s\n",
              m[1].str().c_str());
  EXPECT_GT(std::stoi(m[1].str()), 0) << "killed before any pair finished";
  ExpectSameNumbers(Reference("adjustment/orientation.csv"),
                    out + "/adjustment/orientation.csv",
                    1e-9);
  ExpectSameNumbers(Reference("adjustment/calibration.yaml"),
                    out + "/adjustment/calibration.yaml",
                    1e-9);
  // A third run does nothing.
  std::string third_log;
  ASSERT_EQ(testing::RunCommand(Aat() + " run " + block_->project + " --out " +
                                    out + " --no-html " + block_->flags,
                                &third_log),
            0);
  for (const char* stage : {"pairs", "tracks", "adjust", "export"}) {
    EXPECT_NE(third_log.find(std::string("stage ") + stage +
                             ": 0.0 s (done before, skipped)"),
              std::string::npos)
        << stage << "\n"
        << third_log;
  }
}

// The COLMAP model: read back by COLMAP 3.8, and the reprojection through
// COLMAP's camera model gives our residuals.
TEST_F(RunPipelineTest, ColmapModelIsReadByColmapAndReprojects) {
  const std::string model = Reference("colmap");
  ASSERT_TRUE(fs::exists(model + "/points3D.txt"));
  // Our model, read back from the text files (io/colmap_model.h).
  const ColmapTextModel text_model = ReadColmapTextModel(model);
  for (const auto& [id, camera] : text_model.cameras) {
    ASSERT_TRUE(camera.model == "OPENCV" || camera.model == "FULL_OPENCV")
        << camera.model;
  }
  const auto& images = text_model.images;
  int num_observations = 0;
  for (const auto& [id, image] : images) {
    for (int64_t point3d_id : image.point3d_ids) {
      if (point3d_id >= 0) ++num_observations;
    }
  }
  const int num_points = static_cast<int>(text_model.points.size());
  double largest_difference_px = 0.0, sum_error_px = 0.0;
  for (const auto& [id, point] : text_model.points) {
    // Our ERROR: mean reprojection error through our camera model.
    double sum = 0.0;
    int n = 0;
    for (const auto& [image_id, index] : point.track) {
      const ColmapModelImage& im = images.at(image_id);
      const ColmapCamera& cam = text_model.cameras.at(im.camera_id);
      const Eigen::Quaterniond q(
          im.qvec_wxyz[0], im.qvec_wxyz[1], im.qvec_wxyz[2], im.qvec_wxyz[3]);
      // The point in the camera frame by the quaternion itself: a rotation
      // vector (cv::Rodrigues) loses 1e-6 rad near 180 deg, where the
      // block's images of one flight direction are (qw ~ 1e-7).
      const Eigen::Vector3d in_camera =
          q.toRotationMatrix() * point.position + im.tvec;
      const cv::Mat rvec = cv::Mat::zeros(3, 1, CV_64F);
      const cv::Mat tvec = cv::Mat::zeros(3, 1, CV_64F);
      // COLMAP pixels (0.5 at the top-left pixel centre) to OpenCV ones.
      const std::vector<double>& k = cam.params;
      cv::Mat K = (cv::Mat_<double>(3, 3) << k[0],
                   0,
                   k[2] - 0.5,
                   0,
                   k[1],
                   k[3] - 0.5,
                   0,
                   0,
                   1);
      std::vector<double> dist(k.begin() + 4, k.end());
      std::vector<cv::Point3d> object = {
          {in_camera.x(), in_camera.y(), in_camera.z()}};
      std::vector<cv::Point2d> projected;
      cv::projectPoints(object, rvec, tvec, K, dist, projected);
      const Eigen::Vector2d observed = im.points2d_px.at(index);
      sum += (Eigen::Vector2d(projected[0].x + 0.5, projected[0].y + 0.5) -
              observed)
                 .norm();
      ASSERT_EQ(im.point3d_ids.at(index), id);
      ++n;
    }
    ASSERT_GE(n, 2);
    largest_difference_px =
        std::max(largest_difference_px, std::abs(sum / n - point.error_px));
    sum_error_px += point.error_px;
  }
  ASSERT_GT(num_points, 0);
  std::printf(
      "[ colmap  ] %zu images, %d points, %d observations; mean reprojection "
      "error %.4f px; largest |COLMAP model - ours| per point %.2e px\n",
      images.size(),
      num_points,
      num_observations,
      sum_error_px / num_points,
      largest_difference_px);
  // 1e-5 px: far below any convention error (0.5 px, a flipped axis).
  EXPECT_LT(largest_difference_px, 1e-5);

  // COLMAP itself reads it.
  if (!fs::exists("/usr/bin/colmap")) GTEST_SKIP() << "colmap not installed";
  std::string analyzer;
  ASSERT_EQ(testing::RunCommand(
                "QT_QPA_PLATFORM=offscreen /usr/bin/colmap model_analyzer "
                "--path " +
                    model,
                &analyzer),
            0)
      << analyzer;
  auto count = [&](const std::string& key) {
    std::smatch m;
    if (!std::regex_search(analyzer, m, std::regex(key + ":\\s*([0-9]+)"))) {
      return -1;
    }
    return std::stoi(m[1].str());
  };
  EXPECT_EQ(count("Registered images"), static_cast<int>(images.size()))
      << analyzer;
  EXPECT_EQ(count("Points"), num_points) << analyzer;
  EXPECT_EQ(count("Observations"), num_observations) << analyzer;
  const std::string converted = *dir_ / "colmap_bin";
  fs::create_directories(converted);
  std::string converter;
  EXPECT_EQ(testing::RunCommand("QT_QPA_PLATFORM=offscreen /usr/bin/colmap "
                                "model_converter --input_path " +
                                    model + " --output_path " + converted +
                                    " --output_type BIN",
                                &converter),
            0)
      << converter;
  EXPECT_TRUE(fs::exists(converted + "/points3D.bin"));
}

// The Must-show figures of issue 7 on rendered-small: set 9 (the preset's
// truth has dc, dx0, dy0 besides the boresight and the GNSS shift; with set
// 6 the principal point would be absorbed by the boresight), tie-point sigma
// by variance component estimation (`aat run`'s default).
TEST_F(RunPipelineTest, RenderedSmallAccuracyAndCalibration) {
  if (!block_->rendered_small) {
    GTEST_SKIP() << "`aat simulate` has no rendered-small preset yet";
  }
  const YAML::Node s = YAML::LoadFile(Reference("summary.yaml"));
  EXPECT_EQ(s["num_oriented_images"].as<int>(), s["num_images"].as<int>());
  // The run's own adjustment used the GCPs: the "AAT with n GCPs" column
  // (its calibration determined); the ISO column without GCPs holds the
  // GNSS shift and c at their a-priori values, whose error the prediction
  // cannot know.
  ASSERT_TRUE(s["aat_label"]);
  EXPECT_NE(s["aat_label"].as<std::string>().find("AAT with"),
            std::string::npos);
  const auto rms = s["aat_icp_rms_m"].as<std::vector<double>>();
  const auto predicted = s["aat_icp_predicted_rms_m"].as<std::vector<double>>();
  ASSERT_GT(s["num_check_points"].as<int>(), 0);
  std::printf(
      "[ accuracy] sigma0 %.3f (%.2f um), reprojection RMS %.3f px, "
      "%d ICPs\n",
      s["sigma0"].as<double>(),
      s["sigma0_um"].as<double>(),
      s["reprojection_rms_px"].as<double>(),
      s["num_check_points"].as<int>());
  for (int i = 0; i < 3; ++i) {
    std::printf(
        "[ accuracy] ICP RMS %c: AAT %.4f m, predicted %.4f m "
        "(ratio %.2f)\n",
        "XYZ"[i],
        rms[i],
        predicted[i],
        rms[i] / predicted[i]);
    EXPECT_LE(rms[i], 1.5 * predicted[i]) << "XYZ"[i];
  }
  int num_compared = 0;
  for (const YAML::Node& c : s["calibration"]) {
    const std::string name = c["name"].as<std::string>();
    if (!c["truth"] || (name.rfind("boresight_", 0) != 0 &&
                        name.rfind("gnss_shift_", 0) != 0)) {
      continue;
    }
    const double value = c["value"].as<double>();
    const double sigma = c["sigma"].as<double>();
    const double truth = c["truth"].as<double>();
    std::printf("[ calib   ] %s: %.6g, truth %.6g, sigma %.3g (%.2f sigma)\n",
                name.c_str(),
                value,
                truth,
                sigma,
                std::abs(value - truth) / sigma);
    ASSERT_GT(sigma, 0.0) << name;
    EXPECT_LE(std::abs(value - truth), 3.0 * sigma) << name;
    ++num_compared;
  }
  EXPECT_EQ(num_compared, 6);

  // The report's comparison of the tie measurements with the true pixels
  // (a rendered block: truth/terrain.yaml): sub-pixel, few outliers.
  const YAML::Node report = YAML::LoadFile(Reference("report/report.json"));
  const YAML::Node t = report["tie_points_against_truth"];
  ASSERT_TRUE(t) << "no tie_points_against_truth in report.json";
  std::printf(
      "[ ties    ] against the truth: %lld compared, RMS %.3f px, median "
      "%.3f px, outliers %.2f %%\n",
      t["measurements_compared"].as<long long>(),
      t["rms_px"].as<double>(),
      t["median_px"].as<double>(),
      100.0 * t["outlier_share"].as<double>());
  EXPECT_GT(t["measurements_compared"].as<long long>(),
            s["num_tie_points"].as<long long>());
  EXPECT_GT(t["rms_px"].as<double>(), 0.0);
  EXPECT_LE(t["rms_px"].as<double>(), 0.3);
  EXPECT_LE(t["median_px"].as<double>(), 0.2);
  EXPECT_LE(t["outlier_share"].as<double>(), 0.01);
}

// The tie observations of a tiepoints_image.csv against the simulator's
// truth: each observation after a point's first against the first one's
// ray cast onto the true terrain and projected into its image.
struct TieTruthFigures {
  int num_points = 0;
  int num_observations = 0;
  int num_compared = 0;
  int num_within_1px = 0;
  int num_beyond_2px = 0;
  double rms_within_2px = 0.0;
  double MeanTrackLength() const {
    return num_points > 0 ? static_cast<double>(num_observations) / num_points
                          : 0.0;
  }
};

TieTruthFigures CompareTiesWithTruth(const std::string& path,
                                     const Project& project,
                                     const SimulationTruth& truth) {
  const CsvTable table = CsvTable::Read(path, {});
  std::map<std::string, std::vector<std::pair<ImageId, Eigen::Vector2d>>>
      points;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    const Image* image = project.FindImage(table.GetString(r, "image"));
    EXPECT_NE(image, nullptr);
    if (image == nullptr) continue;
    points[table.GetString(r, "point")].emplace_back(
        image->image_id,
        Eigen::Vector2d(table.GetDouble(r, "col"), table.GetDouble(r, "row")));
  }
  TieTruthFigures f;
  double sum = 0.0;
  int within_2px = 0;
  for (const auto& [name, observations] : points) {
    ++f.num_points;
    f.num_observations += static_cast<int>(observations.size());
    for (size_t k = 1; k < observations.size(); ++k) {
      const auto expected = TruePixelInImage(project,
                                             truth,
                                             observations[0].first,
                                             observations[k].first,
                                             observations[0].second);
      ++f.num_compared;
      const double e = expected ? (*expected - observations[k].second).norm()
                                : std::numeric_limits<double>::infinity();
      f.num_within_1px += e <= 1.0;
      if (e <= 2.0) {
        sum += e * e;
        ++within_2px;
      } else {
        ++f.num_beyond_2px;
      }
    }
  }
  f.rms_within_2px = within_2px > 0 ? std::sqrt(sum / within_2px) : 0.0;
  return f;
}

// Issue 13 item 7: the rendered block's boresight misalignment (0.1 gon)
// puts the tracks stage's predictions into the other strips beyond the
// search radius; `aat run` builds the tie points again with the adjusted
// orientation (pipeline/retrack.h). Against the simulator's truth: more
// rays per point, as accurate as the first tie points.
TEST_F(RunPipelineTest, RetrackFindsTheRaysThePriorsMisplaced) {
  if (!block_->rendered_small) {
    GTEST_SKIP() << "`aat simulate` has no rendered-small preset yet";
  }
  ASSERT_NE(reference_log_->find("tie points built again with the adjusted "
                                 "orientation"),
            std::string::npos)
      << *reference_log_;
  const Project project = LoadProject(block_->project);
  const SimulationTruth truth = LoadSimulationTruth(project);
  const TieTruthFigures first = CompareTiesWithTruth(
      Reference("workspace/tiepoints_image.csv"), project, truth);
  const TieTruthFigures second = CompareTiesWithTruth(
      Reference("workspace/adjusted/tiepoints_image.csv"), project, truth);
  for (const auto& [label, f] :
       {std::make_pair("first", first), std::make_pair("second", second)}) {
    std::printf(
        "[ retrack ] %s: %d points, mean track length %.3f, %d of %d "
        "transfers within 1 px of the truth, RMS %.3f px within 2 px, "
        "%d beyond\n",
        label,
        f.num_points,
        f.MeanTrackLength(),
        f.num_within_1px,
        f.num_compared,
        f.rms_within_2px,
        f.num_beyond_2px);
  }
  ASSERT_GT(first.num_compared, 1000);
  EXPECT_GE(second.MeanTrackLength(), first.MeanTrackLength() + 0.15);
  EXPECT_GE(second.num_within_1px, first.num_within_1px * 11 / 10);
  EXPECT_LE(second.rms_within_2px, 0.3);
  EXPECT_LE(second.num_beyond_2px, std::max(5, second.num_compared / 100));
}

// `aat run` on a project without images whose boresight is far from the
// a-priori zero (the simulator's Fredrikstad, yaw 161.8 gon): the adjuster's
// boresight yaw search must set the initial orientations, not direct
// georeferencing with the a-priori boresight, which lost every tie point.
// Every boresight angle within 3 sigma of the simulator's truth.
TEST(RunPipeline, FredrikstadBoresightFarFromItsPrior) {
  testing::TempDir dir;
  std::string log;
  ASSERT_EQ(testing::RunCommand(Aat() +
                                    " simulate --preset fredrikstad "
                                    "--projects cal10000 --out " +
                                    (dir / "sim"),
                                &log),
            0)
      << log;
  ASSERT_EQ(testing::RunCommand(Aat() + " run " +
                                    (dir / "sim/cal10000/project.yaml") +
                                    " --out " + (dir / "out") + " --no-html",
                                &log),
            0)
      << log;
  const YAML::Node s = YAML::LoadFile(dir / "out/summary.yaml");
  EXPECT_EQ(s["num_oriented_images"].as<int>(), s["num_images"].as<int>());
  EXPECT_GT(s["num_tie_points"].as<int>(), 800);
  int compared = 0;
  for (const YAML::Node& c : s["calibration"]) {
    const std::string name = c["name"].as<std::string>();
    if (name.rfind("boresight_", 0) != 0 || !c["truth"]) continue;
    const double value = c["value"].as<double>();
    const double truth = c["truth"].as<double>();
    const double sigma = c["sigma"].as<double>();
    ASSERT_GT(sigma, 0.0) << name;
    EXPECT_LE(std::abs(value - truth), 3.0 * sigma)
        << name << " " << value << " truth " << truth;
    ++compared;
  }
  EXPECT_EQ(compared, 3);
}

// The same block with its GNSS/IMU removed (issue 13 item 5): the project
// without `gnss_imu`, so that neither pairs, matching nor the initial
// orientation have priors. It is oriented from the images alone, its datum
// from the GCPs; the check points, which enter neither, must be within 1.5
// times the ICP RMS of the block with GNSS/IMU, axis by axis.
// The project of the block without the lines starting with `key` (written
// beside it as `name`).
std::string ProjectWithout(const std::string& block_project,
                           const std::string& key,
                           const std::string& name) {
  const std::string yaml = testing::ReadTextFile(block_project);
  std::istringstream lines(yaml);
  std::string text, line;
  while (std::getline(lines, line)) {
    if (line.rfind(key, 0) == 0) continue;
    text += line + "\n";
  }
  EXPECT_NE(text.size(), yaml.size())
      << "no " << key << " in " << block_project;
  const std::string project =
      (fs::path(block_project).parent_path() / name).string();
  testing::WriteTextFile(project, text);
  return project;
}

// Without GNSS/IMU, from the images and the GCPs: ICP RMS within 1.5x of the
// same block with GNSS/IMU, by the run's own structure from motion and by
// COLMAP's mapper on the same matches (the second route,
// pipeline/colmap_mapper.h, forced with --colmap-mapper always).
TEST_F(RunPipelineTest, RenderedSmallWithoutGnssFromImagesAndGcps) {
  if (!block_->rendered_small) {
    GTEST_SKIP() << "`aat simulate` has no rendered-small preset yet";
  }
  const std::string project =
      ProjectWithout(block_->project, "gnss_imu:", "project_without_gnss.yaml");
  // The initial projection centres (mapping frame) of each route: the two
  // structures from motion of the same matches, each put on the GCPs, agree
  // to centimetres, so COLMAP's model is read back in our frame.
  auto InitialCentres = [](const std::string& table) {
    std::map<std::string, Eigen::Vector3d> centres;
    std::istringstream csv(testing::ReadTextFile(table));
    std::string line;
    std::vector<std::string> header;
    while (std::getline(csv, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> f;
      std::string field;
      std::istringstream fields(line);
      while (std::getline(fields, field, ',')) f.push_back(field);
      if (header.empty()) {
        header = f;
        continue;
      }
      auto at = [&](const std::string& name) {
        const auto i = std::find(header.begin(), header.end(), name);
        return std::stod(f.at(i - header.begin()));
      };
      centres[f[0]] = Eigen::Vector3d(at("X0_m"), at("Y0_m"), at("Z0_m"));
    }
    return centres;
  };
  std::map<std::string, std::map<std::string, Eigen::Vector3d>> initial;
  std::string which;
  const bool have_colmap =
      testing::RunCommand("command -v colmap", &which) == 0;
  for (const std::string route : {"own", "colmap"}) {
    if (route == "colmap" && !have_colmap) {
      std::printf(
          "[ no GNSS ] colmap not installed: the second route is not "
          "tested\n");
      continue;
    }
    const std::string out = *dir_ / ("without_gnss_" + route);
    std::string log;
    const int rc = testing::RunCommand(
        Aat() + " run " + project + " --out " + out + " --no-html " +
            block_->flags +
            (route == "colmap" ? " --colmap-mapper always" : ""),
        &log);
    ASSERT_EQ(rc, 0) << log;
    EXPECT_NE(log.find("orientation: from the images:"), std::string::npos)
        << log;
    EXPECT_NE(log.find("datum from control points"), std::string::npos) << log;
    const bool colmap_used =
        log.find("COLMAP's mapper on the same matches") != std::string::npos &&
        log.find("px; used") != std::string::npos;
    EXPECT_EQ(colmap_used, route == "colmap") << log;
    initial[route] = InitialCentres(out + "/initial/orientation.csv");
    const YAML::Node without = YAML::LoadFile(out + "/summary.yaml");
    const YAML::Node with = YAML::LoadFile(Reference("summary.yaml"));
    EXPECT_EQ(without["num_oriented_images"].as<int>(),
              without["num_images"].as<int>());
    EXPECT_FALSE(without["has_iso"].as<bool>());
    ASSERT_GT(without["num_check_points"].as<int>(), 0);
    const auto rms = without["aat_icp_rms_m"].as<std::vector<double>>();
    const auto reference = with["aat_icp_rms_m"].as<std::vector<double>>();
    for (int i = 0; i < 3; ++i) {
      std::printf(
          "[ no GNSS, %s route ] ICP RMS %c: %.4f m without GNSS/IMU, "
          "%.4f m with (ratio %.2f)\n",
          route.c_str(),
          "XYZ"[i],
          rms[i],
          reference[i],
          rms[i] / reference[i]);
      EXPECT_LE(rms[i], 1.5 * reference[i]) << route << " "
                                            << "XYZ"[i];
    }
  }
  if (initial.count("colmap")) {
    double largest = 0.0;
    ASSERT_EQ(initial["own"].size(), initial["colmap"].size());
    for (const auto& [name, centre] : initial["own"]) {
      ASSERT_TRUE(initial["colmap"].count(name)) << name;
      largest = std::max(largest, (centre - initial["colmap"][name]).norm());
    }
    std::printf(
        "[ no GNSS ] initial centres, own vs COLMAP route: largest "
        "difference %.3f m\n",
        largest);
    EXPECT_LT(largest, 0.5);
  }
}

// Terrain height from the images (issue 13 item 4): rendered-small without
// its ground points knows no terrain height (no GCPs, no take-off height),
// so `aat run` takes it from unguided probe pairs scaled by the GNSS
// baselines. The truth is the simulated ground: the mean height of the
// block's surveyed ground points (115.5 m), the terrain varying by 3 % of
// the 365 m flying height (11 m) under the block.
TEST_F(RunPipelineTest, TerrainHeightFromTheImagesWithoutGroundPoints) {
  if (!block_->rendered_small) {
    GTEST_SKIP() << "`aat simulate` has no rendered-small preset yet";
  }
  const fs::path dir = fs::path(block_->project).parent_path();
  const std::string yaml = testing::ReadTextFile(block_->project);
  std::istringstream lines(yaml);
  std::string text, line;
  while (std::getline(lines, line)) {
    if (line.rfind("ground_points:", 0) == 0) continue;
    if (line.rfind("image_measurements:", 0) == 0) continue;
    text += line + "\n";
  }
  ASSERT_LT(text.size() + 20, yaml.size())
      << "no ground points in " << block_->project;
  // The truth: the mean Z of ground_points.csv (mapping frame: the
  // project's origin is at height 0, its curvature is millimetres here).
  double sum_z = 0.0;
  int n = 0;
  {
    std::istringstream csv(
        testing::ReadTextFile((dir / "ground_points.csv").string()));
    std::getline(csv, line);  // header id,X,Y,Z,role
    while (std::getline(csv, line)) {
      std::vector<std::string> f;
      std::string field;
      std::istringstream fields(line);
      while (std::getline(fields, field, ',')) f.push_back(field);
      if (f.size() < 4) continue;
      sum_z += std::stod(f[3]);
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  const double truth_m = sum_z / n;
  const std::string project =
      (dir / "project_without_ground_points.yaml").string();
  testing::WriteTextFile(project, text);
  std::string log;
  const int rc = testing::RunCommand(Aat() + " run " + project + " --out " +
                                         (*dir_ / "without_ground_points") +
                                         " --no-html " + block_->flags,
                                     &log);
  ASSERT_EQ(rc, 0) << log;
  const std::string key = "terrain: height ";
  const size_t at = log.find(key);
  ASSERT_NE(at, std::string::npos) << log;
  EXPECT_NE(log.find("m from the images", at), std::string::npos) << log;
  const double height_m = std::stod(log.substr(at + key.size()));
  std::printf("[ terrain ] from the images %.1f m, ground points %.1f m\n",
              height_m,
              truth_m);
  EXPECT_NEAR(height_m, truth_m, 11.0);
  const YAML::Node summary =
      YAML::LoadFile(*dir_ / "without_ground_points/summary.yaml");
  EXPECT_EQ(summary["num_oriented_images"].as<int>(),
            summary["num_images"].as<int>());
}

// Tie points from a COLMAP database (issue 7 item 4): COLMAP 3.8's CPU
// feature_extractor and exhaustive_matcher on the rendered-small images (it
// numbers the images in its own order), `aat run --colmap-database`: the
// imported matches are checked against the simulator's true pixels (a wrong
// id mapping would put them hundreds of pixels off), the block is oriented
// and its check points are as good as the covariance predicts, and a rerun
// skips the import.
TEST_F(RunPipelineTest, TiePointsFromAColmapDatabase) {
  if (!block_->rendered_small) {
    GTEST_SKIP() << "`aat simulate` has no rendered-small preset yet";
  }
  if (!fs::exists("/usr/bin/colmap")) GTEST_SKIP() << "colmap not installed";
  const std::string colmap_dir = *dir_ / "colmap_db";
  fs::create_directories(colmap_dir);
  const std::string database = colmap_dir + "/database.db";
  const std::string images =
      (fs::path(block_->project).parent_path() / "images").string();
  const std::string colmap = "QT_QPA_PLATFORM=offscreen /usr/bin/colmap ";
  std::string out;
  ASSERT_EQ(testing::RunCommand(
                colmap + "feature_extractor --database_path " + database +
                    " --image_path " + images +
                    " --ImageReader.single_camera 1 --SiftExtraction.use_gpu 0"
                    " --SiftExtraction.num_threads 2"
                    " --SiftExtraction.max_image_size 1000"
                    " --SiftExtraction.max_num_features 2000",
                &out),
            0)
      << out;
  ASSERT_EQ(testing::RunCommand(colmap + "exhaustive_matcher --database_path " +
                                    database +
                                    " --SiftMatching.use_gpu 0"
                                    " --SiftMatching.num_threads 2",
                                &out),
            0)
      << out;

  const std::string run_dir = *dir_ / "from_colmap";
  const std::string command =
      Aat() + " run " + block_->project + " --out " + run_dir +
      " --no-html --calibration 9 --colmap-database " + database;
  std::string log;
  ASSERT_EQ(testing::RunCommand(command, &log), 0) << log;
  EXPECT_NE(log.find("18 of 18 database images"), std::string::npos) << log;
  EXPECT_EQ(log.find("stage extract"), std::string::npos) << log;

  // The imported matches against the truth, and against COLMAP's own
  // database read by name.
  const Project project = LoadProject(block_->project);
  const SimulationTruth truth = LoadSimulationTruth(project);
  const MatchAccuracyOptions options;
  const MatchAccuracyReport colmap_report =
      EvaluateMatchAccuracy(Database(database, Database::OpenMode::kReadOnly),
                            project,
                            truth,
                            options);
  const MatchAccuracyReport imported =
      EvaluateMatchAccuracy(Database(run_dir + "/workspace/colmap_import.db"),
                            project,
                            truth,
                            options);
  std::printf("[ colmap  ] COLMAP database: %s\n",
              colmap_report.BriefReport().c_str());
  std::printf("[ colmap  ] imported: %s\n", imported.BriefReport().c_str());
  EXPECT_EQ(imported.num_images, 18);
  EXPECT_GT(imported.num_matches, 0.9 * colmap_report.num_matches);
  EXPECT_LE(imported.num_matches, colmap_report.num_matches);
  EXPECT_LT(imported.rms_px, 0.6);
  EXPECT_LT(imported.OutlierShare(), 0.02);

  const YAML::Node s = YAML::LoadFile(run_dir + "/summary.yaml");
  EXPECT_EQ(s["num_oriented_images"].as<int>(), 18);
  EXPECT_GT(s["num_tie_points"].as<int>(), 1000);
  // The run's own adjustment used the GCPs: the "AAT with n GCPs" column
  // (its calibration determined); the ISO column without GCPs holds the
  // GNSS shift and c at their a-priori values, whose error the prediction
  // cannot know.
  ASSERT_TRUE(s["aat_label"]);
  EXPECT_NE(s["aat_label"].as<std::string>().find("AAT with"),
            std::string::npos);
  const auto rms = s["aat_icp_rms_m"].as<std::vector<double>>();
  const auto predicted = s["aat_icp_predicted_rms_m"].as<std::vector<double>>();
  ASSERT_GT(s["num_check_points"].as<int>(), 0);
  std::printf(
      "[ colmap  ] sigma0 %.3f, tie sigma %.2f um, reprojection RMS "
      "%.3f px\n",
      s["sigma0"].as<double>(),
      s["tie_sigma_um"].as<double>(),
      s["reprojection_rms_px"].as<double>());
  for (int i = 0; i < 3; ++i) {
    std::printf("[ colmap  ] ICP RMS %c: AAT %.4f m, predicted %.4f m\n",
                "XYZ"[i],
                rms[i],
                predicted[i]);
    EXPECT_LE(rms[i], 1.5 * predicted[i]) << "XYZ"[i];
  }

  // A rerun redoes nothing.
  ASSERT_EQ(testing::RunCommand(command, &log), 0) << log;
  EXPECT_NE(log.find("stage import: 0.0 s (done before, skipped)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("stage adjust: 0.0 s (done before, skipped)"),
            std::string::npos)
      << log;
}

}  // namespace
}  // namespace aat

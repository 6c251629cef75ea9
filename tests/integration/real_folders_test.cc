// SPDX-License-Identifier: BSD-3-Clause
// `aat run` on the real folders of ../shared/data with a project of only
// `crs:` and `images:` (plus `gcp_list:` for the kite set) (issue 13):
//   brighton_beach    DJI Phantom 3, EXIF GPS and gimbal attitudes;
//   garfield_sequoia  Parrot Sequoia on a fixed wing, Pix4D Camera: XMP
//                     with the factory calibration, crab up to 30 deg;
//   boruszyn_kap_gcp  kite, no GNSS, no attitude, 5 GCPs (EPSG:2180),
//                     EXIF Orientation 8.
// Checked against what the run did not compute:
//  - COLMAP 3.8's reconstruction of the same folder (a reference, not
//    truth), made by scripts/colmap_reference.sh into
//    $AAT_COLMAP_REFERENCE_DIR/<folder> (default: colmap_reference/ in the
//    build tree); without it that comparison is skipped with a message.
//    Rotations and centres are compared after a similarity
//    (orientation/model_comparison.h); verified pairs are printed beside
//    COLMAP's, and the tie points per image, the mean track length and the
//    image pairs linked by 15 or more common points in the model must be at
//    least COLMAP's (TiePointStatistics, the same count on both models);
//  - the GNSS positions of the EXIF (brighton, garfield) and the factory
//    calibration of the XMP (garfield);
//  - the GCPs (boruszyn): each well-defined GCP held out in turn as a check
//    point (`check_points:`), its error against its surveyed coordinates.
// Skipped (GTEST_SKIP) when the data are absent. The printed figures are
// the closing note's.
#include "io/colmap_model.h"
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/workspace.h"
#include "orientation/datum.h"
#include "orientation/model_comparison.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace aat {
namespace {

namespace fs = std::filesystem;

std::string DataDir(const std::string& folder) {
  const std::string shared = testing::SharedDataDir();
  if (shared.empty() || !fs::is_directory(shared + "/" + folder + "/images"))
    return "";
  return shared + "/" + folder;
}

std::string ReferenceDir(const std::string& folder) {
  const char* env = std::getenv("AAT_COLMAP_REFERENCE_DIR");
  const std::string base = env != nullptr ? env : AAT_COLMAP_REFERENCE_DEFAULT;
  const std::string dir = base + "/" + folder;
  return fs::exists(dir + "/model_txt/images.txt") ? dir : "";
}

struct AatRun {
  int rc = -1;
  double seconds = 0.0;
  std::string log;
  std::string out;
};

AatRun RunAat(const std::string& project,
              const std::string& out,
              const std::string& args = "") {
  AatRun run;
  run.out = out;
  const auto start = std::chrono::steady_clock::now();
  run.rc = testing::RunCommand(testing::AatExecutable() + " run " + project +
                                   " --out " + out + " " + args,
                               &run.log);
  run.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return run;
}

size_t VerifiedPairs(const std::string& database) {
  return ReadVerifiedMatches(Database(database, Database::OpenMode::kReadOnly))
      .size();
}

YAML::Node Summary(const AatRun& run) {
  return YAML::LoadFile(run.out + "/summary.yaml");
}

// The comparison with COLMAP's reconstruction, printed; nullopt without a
// reference.
std::optional<ModelComparison> CompareWithColmap(const std::string& folder,
                                                 const AatRun& run) {
  const std::string reference = ReferenceDir(folder);
  const ColmapTextModel ours = ReadColmapTextModel(run.out + "/colmap");
  const TiePointStatistics our_ties = ComputeTiePointStatistics(ours);
  std::cout << "[" << folder << "] aat: " << run.seconds << " s, "
            << VerifiedPairs(run.out + "/workspace/database.db")
            << " verified pairs; " << our_ties.BriefReport() << "\n";
  if (reference.empty()) {
    std::cout << "[" << folder << "] no COLMAP reference (make one with "
              << "scripts/colmap_reference.sh ../shared/data/" << folder
              << "/images <dir>/" << folder
              << " and set AAT_COLMAP_REFERENCE_DIR=<dir>): comparison "
                 "skipped\n";
    return std::nullopt;
  }
  const ColmapTextModel colmap = ReadColmapTextModel(reference + "/model_txt");
  const TiePointStatistics colmap_ties = ComputeTiePointStatistics(colmap);
  // The last line of seconds.txt: "total <wall seconds>".
  const std::string seconds = testing::ReadTextFile(reference + "/seconds.txt");
  const size_t total = seconds.rfind("total ");
  std::cout << "[" << folder << "] COLMAP 3.8: "
            << (total == std::string::npos
                    ? std::string("?")
                    : seconds.substr(total + 6,
                                     seconds.find('\n', total) - total - 6))
            << " s, " << VerifiedPairs(reference + "/database.db")
            << " verified pairs; " << colmap_ties.BriefReport() << "\n";
  // Tie-point recall (issue 13, item 7): aat's tie points must not fall
  // behind those of COLMAP's exhaustive matcher and mapper on the same
  // images, per image, in rays per point and in the image pairs they link
  // (both after each one's adjustment: rejected observations are not in
  // the models).
  EXPECT_GE(our_ties.points_per_image, colmap_ties.points_per_image) << folder;
  EXPECT_GE(our_ties.mean_track_length, colmap_ties.mean_track_length)
      << folder;
  EXPECT_GE(our_ties.num_linked_pairs, colmap_ties.num_linked_pairs) << folder;
  const ModelComparison c =
      CompareOrientations(PosesByName(ours), PosesByName(colmap));
  for (const ImageComparison& image : c.images) {
    std::cout << "[" << folder << "]   " << image.name << ": centre "
              << image.centre_error_m << " m, rotation "
              << image.rotation_error_gon << " gon\n";
  }
  std::cout << "[" << folder << "] aat vs COLMAP: " << c.BriefReport() << "\n";
  return c;
}

class RealFolderTest : public ::testing::Test {
 protected:
  testing::TempDir dir_;
};

TEST_F(RealFolderTest, BrightonBeach) {
  const std::string data = DataDir("brighton_beach");
  if (data.empty()) GTEST_SKIP() << "../shared/data/brighton_beach is absent";
  testing::WriteTextFile(dir_ / "project.yaml",
                         "crs: EPSG:32615\nimages: " + data + "/images\n");
  const AatRun run = RunAat(dir_ / "project.yaml", dir_ / "out", "--no-html");
  ASSERT_EQ(run.rc, 0) << run.log;
  const YAML::Node summary = Summary(run);
  EXPECT_EQ(summary["num_oriented_images"].as<int>(), 18);
  const auto c = CompareWithColmap("brighton_beach", run);
  if (!c) return;
  ASSERT_TRUE(c->Success()) << c->failure;
  EXPECT_EQ(c->num_common, 18);
  // The two camera models differ: COLMAP estimates f (2786 px on this
  // nadir block, 25 % above the FC300S's nominal 3.61 mm = 2222 px, which
  // aat holds: without GCPs c is not separable from the flying height) and
  // puts the principal point at the centre. A focal length 25 % apart
  // tilts the oblique parts of the reconstruction by a gon or two; the
  // bounds are that, not the precision of either.
  const ColmapTextModel colmap =
      ReadColmapTextModel(ReferenceDir("brighton_beach") + "/model_txt");
  std::cout << "[brighton_beach] COLMAP f = "
            << colmap.cameras.begin()->second.params.at(0) << " px\n";
  EXPECT_LT(c->rotation_rms_gon, 3.0);
  EXPECT_LT(c->centre_rms_m, 1.0);
}

TEST_F(RealFolderTest, GarfieldSequoia) {
  const std::string data = DataDir("garfield_sequoia");
  if (data.empty()) GTEST_SKIP() << "../shared/data/garfield_sequoia is absent";
  testing::WriteTextFile(dir_ / "project.yaml",
                         "crs: EPSG:32617\nimages: " + data + "/images\n");
  const AatRun run = RunAat(dir_ / "project.yaml", dir_ / "out", "--no-html");
  ASSERT_EQ(run.rc, 0) << run.log;
  const YAML::Node summary = Summary(run);
  // Every image: the run's own structure from motion leaves two images
  // unregistered on this weak, nearly flat block, COLMAP's mapper on the
  // same matches (the second route, pipeline/colmap_mapper.h) registers all
  // ten, and the adjustment models the rolling shutter (XMP
  // Camera:LineReadoutTime).
  std::cout << "[garfield_sequoia] " << summary["num_oriented_images"].as<int>()
            << " of 10 images oriented\n";
  EXPECT_EQ(summary["num_oriented_images"].as<int>(), 10);
  EXPECT_NE(run.log.find("COLMAP's mapper on the same matches"),
            std::string::npos);
  EXPECT_NE(run.log.find("rolling shutter: readout 164.2 ms"),
            std::string::npos);
  // Each image's estimated angular rate during the readout (deg/s).
  EXPECT_EQ(YAML::LoadFile(run.out +
                           "/adjustment/adjustment.json")["shutter_rates_deg_s"]
                .size(),
            10u);
  // The EXIF positions are the check here (XMP GPSXYAccuracy 1.8-2.1 m,
  // GPSZAccuracy 2.5-2.7 m): the adjusted block fits them to their stated
  // accuracy (without the rolling shutter and the second route: 10-22 m).
  const std::vector<double> gnss_rms =
      summary["gnss_residuals"]["rms_m"].as<std::vector<double>>();
  ASSERT_EQ(gnss_rms.size(), 3u);
  std::cout << "[garfield_sequoia] GNSS residual RMS " << gnss_rms[0] << " "
            << gnss_rms[1] << " " << gnss_rms[2] << " m\n";
  EXPECT_LT(gnss_rms[0], 4.0);
  EXPECT_LT(gnss_rms[1], 4.0);
  EXPECT_LT(gnss_rms[2], 5.0);
  // The factory calibration (README: 4.812073 mm = 3591.1 px) is the
  // camera: without GCPs c is not determinable and stays at it.
  const ColmapTextModel ours = ReadColmapTextModel(run.out + "/colmap");
  ASSERT_EQ(ours.cameras.size(), 1u);
  const double f_px = ours.cameras.begin()->second.params.at(0);
  EXPECT_NEAR(f_px, 3591.1, 3591.1 * 1e-3);
  // The run must not call the block clean: the XMP attitudes are 10-20 deg
  // from the adjusted ones and most tie points have two rays.
  std::cout << "[garfield_sequoia] warnings:\n";
  int warnings = 0;
  for (const YAML::Node& w : summary["warnings"]) {
    std::cout << "  " << w["code"].as<std::string>() << ": "
              << w["message"].as<std::string>() << "\n";
    ++warnings;
  }
  EXPECT_GT(warnings, 0);
  const auto c = CompareWithColmap("garfield_sequoia", run);
  if (c) {
    // COLMAP's SIMPLE_RADIAL model of this block is degenerate (f far
    // from the factory value): printed, not used as a reference.
    const ColmapTextModel colmap =
        ReadColmapTextModel(ReferenceDir("garfield_sequoia") + "/model_txt");
    std::cout << "[garfield_sequoia] COLMAP f = "
              << colmap.cameras.begin()->second.params.at(0)
              << " px against the factory 3591.1 px\n";
  }
}

TEST_F(RealFolderTest, BoruszynKapGcp) {
  const std::string data = DataDir("boruszyn_kap_gcp");
  if (data.empty()) GTEST_SKIP() << "../shared/data/boruszyn_kap_gcp is absent";
  const std::string project = "crs: EPSG:2180\nimages: " + data +
                              "/images\ngcp_list: " + data +
                              "/gcp_list_fullres.txt\n";
  testing::WriteTextFile(dir_ / "project.yaml", project);
  const AatRun run = RunAat(dir_ / "project.yaml", dir_ / "out", "--no-html");
  ASSERT_EQ(run.rc, 0) << run.log;
  const YAML::Node summary = Summary(run);
  EXPECT_EQ(summary["num_oriented_images"].as<int>(), 10);
  // No check points: no ICP figure is printed as if it had been computed.
  EXPECT_EQ(summary["num_check_points"].as<int>(), 0);
  for (const char* key : {"dso_icp_rms_m",
                          "iso_icp_rms_m",
                          "aat_icp_rms_m",
                          "aat_icp_predicted_rms_m"}) {
    EXPECT_TRUE(summary[key].IsNull()) << key;
  }
  std::cout << "[boruszyn_kap_gcp] control points (given - adjusted):\n"
            << testing::ReadTextFile(run.out +
                                     "/adjustment/control_points.csv");

  // Each GCP with two image measurements held out in turn (README: G3 has
  // one, G5 is doubtful): gcp1 = G1, gcp2 = G2, gcp4 = G5, gcp5 = G6.
  std::vector<double> errors_aat, errors_colmap;
  for (const std::string point : {"gcp1", "gcp2", "gcp4", "gcp5"}) {
    const std::string sub = dir_ / ("loo_" + point);
    testing::WriteTextFile(sub + "/project.yaml",
                           project + "check_points: [" + point + "]\n");
    // The features and matches of the first run are reused (the workspace
    // skips unchanged images and pairs).
    fs::create_directories(sub + "/out");
    fs::copy(run.out + "/workspace",
             sub + "/out/workspace",
             fs::copy_options::recursive);
    const AatRun held =
        RunAat(sub + "/project.yaml", sub + "/out", "--no-html");
    ASSERT_EQ(held.rc, 0) << held.log;
    const YAML::Node s = Summary(held);
    ASSERT_EQ(s["num_check_points"].as<int>(), 1) << held.log;
    const auto rms = s["aat_icp_rms_m"].as<std::vector<double>>();
    std::cout << "[boruszyn_kap_gcp] " << point << " as check point: error "
              << rms[0] << " " << rms[1] << " " << rms[2] << " m\n";
    errors_aat.push_back(Eigen::Vector3d(rms[0], rms[1], rms[2]).norm());
  }
  const auto c = CompareWithColmap("boruszyn_kap_gcp", run);
  if (!c) return;
  // The same leave-one-out on COLMAP's model: the GCPs intersected in it
  // (COLMAP's poses and camera), a similarity to the other three, the
  // error at the held-out one. Errors of this size in both say that the
  // GCPs (their coordinates or marks), not the orientation, limit it.
  const Project loaded = LoadProject(dir_ / "project.yaml");
  const ColmapTextModel colmap =
      ReadColmapTextModel(ReferenceDir("boruszyn_kap_gcp") + "/model_txt");
  std::map<ImageId, ExteriorOrientation> poses;
  for (const auto& [id, image] : colmap.images) {
    const Image* ours = loaded.FindImage(image.name);
    ASSERT_NE(ours, nullptr) << image.name;
    poses[ours->image_id] = FromColmapPose(image.qvec_wxyz, image.tvec);
  }
  std::map<CameraId, Camera> cameras;
  const Camera& nominal = loaded.cameras.begin()->second;
  cameras[nominal.camera_id] =
      FromColmapCamera(colmap.cameras.begin()->second, nominal.pixel_pitch_mm);
  std::set<PointId> all;
  for (const GroundPoint& g : loaded.ground_points) all.insert(g.point_id);
  const std::vector<IntersectedGroundPoint> intersected =
      IntersectGroundPoints(loaded, all, poses, cameras);
  for (const IntersectedGroundPoint& held : intersected) {
    std::vector<Eigen::Vector3d> from, to;
    for (const IntersectedGroundPoint& p : intersected) {
      if (p.point_id == held.point_id) continue;
      from.push_back(p.position);
      to.push_back(loaded.ground_points.at(p.point_id - 1).position_in_mapping);
    }
    SimilarityFitOptions options;
    options.max_residual_m = std::numeric_limits<double>::infinity();
    const SimilarityFit fit = FitSimilarity(from, to, options);
    if (!fit.Success()) continue;
    const Eigen::Vector3d e =
        fit.transform.Apply(held.position) -
        loaded.ground_points.at(held.point_id - 1).position_in_mapping;
    std::cout << "[boruszyn_kap_gcp] COLMAP + similarity to the other GCPs: "
              << loaded.ground_points.at(held.point_id - 1).name
              << " as check point: error " << e.transpose() << " m\n";
    errors_colmap.push_back(e.norm());
  }
  // Judged against the independent reconstruction: the median held-out
  // error of aat's integrated adjustment at most twice that of COLMAP's
  // model put on the same GCPs.
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2]
                        : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  ASSERT_EQ(errors_colmap.size(), errors_aat.size());
  std::cout << "[boruszyn_kap_gcp] median held-out GCP error: aat "
            << median(errors_aat) << " m, COLMAP + similarity "
            << median(errors_colmap) << " m\n";
  EXPECT_LT(median(errors_aat), 2.0 * median(errors_colmap));
  ASSERT_TRUE(c->Success()) << c->failure;
  EXPECT_EQ(c->num_common, 10);
  EXPECT_LT(c->rotation_rms_gon, 1.0);
  EXPECT_LT(c->centre_rms_m, 1.0);
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/truth.h"

#include "core/logging.h"
#include "core/statistics.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "io/yaml_utils.h"
#include "matching/database.h"
#include "simulation/renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <locale>
#include <set>
#include <sstream>
#include <utility>

namespace aat {

const Camera& SimulationTruth::CameraOf(const Project& project,
                                        ImageId image_id) const {
  THROW_CHECK(image_id >= 1 && image_id <= project.images.size());
  const auto it = cameras.find(project.images[image_id - 1].camera_id);
  THROW_CHECK_MSG(it != cameras.end(), "no true camera of image " << image_id);
  return it->second;
}

SimulationTruth LoadSimulationTruth(const Project& project) {
  const std::string truth_dir =
      (std::filesystem::path(project.base_dir) / "truth").string();
  SimulationTruth truth;

  const SystemCalibration calibration =
      ReadCalibrationYaml(truth_dir + "/calibration.yaml", project);
  for (const auto& [id, camera] : project.cameras) {
    Camera true_camera = camera;
    true_camera.SetParams(camera.Params() + calibration.InteriorCorrection(id));
    truth.cameras[id] = true_camera;
  }

  for (const OrientationRow& row :
       ReadOrientationTable(truth_dir + "/orientation.csv", project)) {
    truth.eos[row.image_id] = row.eo;
  }

  // truth/terrain.yaml places truth/terrain.tif (simulation_writer.cc).
  const YamlReader yaml(truth_dir + "/terrain.yaml");
  const YAML::Node root = yaml.Load();
  const Eigen::VectorXd top_left =
      yaml.Vector(yaml.Require(root, "top_left_in_mapping_m", ""),
                  "top_left_in_mapping_m",
                  2);
  const double spacing_m =
      yaml.PositiveDouble(yaml.Require(root, "spacing_m", ""), "spacing_m");
  const std::string file = yaml.String(yaml.Require(root, "file", ""), "file");
  truth.terrain = LoadTerrain(truth_dir + "/" + file,
                              Eigen::Vector2d(top_left[0], top_left[1]),
                              spacing_m);

  const CsvTable points =
      CsvTable::Read(truth_dir + "/points.csv",
                     {"point", "role", "X", "Y", "Z", "X_m", "Y_m", "Z_m"});
  for (size_t r = 0; r < points.NumRows(); ++r) {
    truth.points_in_mapping[points.GetString(r, "point")] =
        Eigen::Vector3d(points.GetDouble(r, "X_m"),
                        points.GetDouble(r, "Y_m"),
                        points.GetDouble(r, "Z_m"));
  }
  return truth;
}

std::optional<Eigen::Vector2d> TruePixelInImage(
    const Project& project,
    const SimulationTruth& truth,
    ImageId image_id1,
    ImageId image_id2,
    const Eigen::Vector2d& col_row1) {
  const auto eo1 = truth.eos.find(image_id1);
  const auto eo2 = truth.eos.find(image_id2);
  if (eo1 == truth.eos.end() || eo2 == truth.eos.end()) return std::nullopt;
  const std::optional<Eigen::Vector3d> ground = GroundPointOfPixel(
      truth.CameraOf(project, image_id1), eo1->second, truth.terrain, col_row1);
  if (!ground) return std::nullopt;
  const Camera& camera2 = truth.CameraOf(project, image_id2);
  Eigen::Vector2d xy_mm;
  if (!camera2.Project(eo2->second.CameraFromMapping(*ground), &xy_mm)) {
    return std::nullopt;
  }
  const Eigen::Vector2d pixel = camera2.PixelFromImage(xy_mm);
  if (pixel.x() < -0.5 || pixel.y() < -0.5 ||
      pixel.x() > camera2.width_px - 0.5 ||
      pixel.y() > camera2.height_px - 0.5) {
    return std::nullopt;
  }
  return pixel;
}

bool MatchAccuracyOptions::Check() const {
  CHECK_OPTION_GT(outlier_threshold_px, 0.0);
  return true;
}

std::string MatchAccuracyReport::BriefReport() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(4);
  s << "images " << num_images << ", verified pairs " << num_verified_pairs
    << ", verified matches " << num_matches << ", RMS against truth " << rms_px
    << " px (within threshold), median " << median_px << " px, outliers "
    << num_outliers << " = " << 100.0 * OutlierShare() << " % (" << num_outside
    << " outside the second image), matched "
    << "keypoints per image " << std::setprecision(1)
    << mean_matched_keypoints_per_image << " of " << mean_keypoints_per_image;
  return s.str();
}

namespace {

// The error statistics of matches against their true pixels.
class MatchErrors {
 public:
  explicit MatchErrors(const MatchAccuracyOptions& options)
      : threshold_px_(options.outlier_threshold_px) {}

  // A match whose second point is `measured`; `true_pixel` unset: the true
  // point is not in the second image.
  void Add(const std::optional<Eigen::Vector2d>& true_pixel,
           const Eigen::Vector2d& measured,
           MatchAccuracyReport* report) {
    ++report->num_matches;
    if (!true_pixel) {
      ++report->num_outside;
      ++report->num_outliers;
      return;
    }
    const double error = (measured - *true_pixel).norm();
    errors_.push_back(error);
    if (error > threshold_px_) {
      ++report->num_outliers;
    } else {
      ++report->num_inliers;
      sum_sq_ += error * error;
    }
  }

  void Finish(MatchAccuracyReport* report) {
    if (report->num_inliers > 0)
      report->rms_px = std::sqrt(sum_sq_ / report->num_inliers);
    report->median_px = Median(std::move(errors_));
  }

 private:
  double threshold_px_;
  std::vector<double> errors_;
  double sum_sq_ = 0.0;
};

}  // namespace

MatchAccuracyReport EvaluateMatchAccuracy(const Database& database,
                                          const Project& project,
                                          const SimulationTruth& truth,
                                          const MatchAccuracyOptions& options) {
  THROW_CHECK(options.Check());
  MatchAccuracyReport report;
  // Database image id -> project image id.
  std::map<ImageId, ImageId> project_id;
  for (const auto& [id, name] : database.ReadImages()) {
    const Image* image = project.FindImage(name);
    if (image != nullptr) project_id[id] = image->image_id;
  }
  report.num_images = static_cast<int>(project_id.size());
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  int64_t num_keypoints = 0;
  for (const auto& [id, pid] : project_id) {
    keypoints[id] = database.ReadKeypoints(id);
    num_keypoints += static_cast<int64_t>(keypoints[id].size());
  }
  std::map<ImageId, std::set<uint32_t>> matched;
  MatchErrors errors(options);
  for (const auto& [id1, id2] : database.ReadTwoViewGeometryPairs()) {
    if (!project_id.count(id1) || !project_id.count(id2)) continue;
    const std::optional<TwoViewGeometry> geometry =
        database.ReadTwoViewGeometry(id1, id2);
    if (!geometry || geometry->inlier_matches.empty()) continue;
    ++report.num_verified_pairs;
    const std::vector<Keypoint>& kp1 = keypoints.at(id1);
    const std::vector<Keypoint>& kp2 = keypoints.at(id2);
    for (const FeatureMatch& m : geometry->inlier_matches) {
      THROW_CHECK_LT(m.index1, kp1.size());
      THROW_CHECK_LT(m.index2, kp2.size());
      matched[id1].insert(m.index1);
      matched[id2].insert(m.index2);
      errors.Add(TruePixelInImage(project,
                                  truth,
                                  project_id.at(id1),
                                  project_id.at(id2),
                                  kp1[m.index1].Pixel()),
                 kp2[m.index2].Pixel(),
                 &report);
    }
  }
  errors.Finish(&report);
  if (report.num_images > 0) {
    int64_t num_matched = 0;
    for (const auto& [id, set] : matched) num_matched += set.size();
    report.mean_matched_keypoints_per_image =
        static_cast<double>(num_matched) / report.num_images;
    report.mean_keypoints_per_image =
        static_cast<double>(num_keypoints) / report.num_images;
  }
  return report;
}

MatchAccuracyReport EvaluateTieMeasurementAccuracy(
    const Project& project,
    const SimulationTruth& truth,
    const std::vector<ImageMeasurement>& measurements,
    const MatchAccuracyOptions& options) {
  THROW_CHECK(options.Check());
  std::map<PointId, std::vector<const ImageMeasurement*>> by_point;
  std::set<ImageId> images;
  for (const ImageMeasurement& m : measurements) {
    if (m.image_id < 1 ||
        m.image_id > static_cast<ImageId>(project.images.size())) {
      continue;
    }
    by_point[m.point_id].push_back(&m);
    images.insert(m.image_id);
  }
  const auto pixel_of = [&](const ImageMeasurement& m) {
    return project.CameraOf(project.images.at(m.image_id - 1))
        .PixelFromImage(m.xy_mm);
  };
  MatchAccuracyReport report;
  report.num_images = static_cast<int>(images.size());
  MatchErrors errors(options);
  std::set<std::pair<ImageId, ImageId>> pairs;
  for (auto& [point, rays] : by_point) {
    if (rays.size() < 2) continue;
    std::sort(rays.begin(), rays.end(), [](const auto* a, const auto* b) {
      return a->image_id < b->image_id;
    });
    const ImageMeasurement& reference = *rays.front();
    for (size_t i = 1; i < rays.size(); ++i) {
      if (rays[i]->image_id == reference.image_id) continue;
      pairs.insert({reference.image_id, rays[i]->image_id});
      errors.Add(TruePixelInImage(project,
                                  truth,
                                  reference.image_id,
                                  rays[i]->image_id,
                                  pixel_of(reference)),
                 pixel_of(*rays[i]),
                 &report);
    }
  }
  errors.Finish(&report);
  report.num_verified_pairs = static_cast<int>(pairs.size());
  return report;
}

Project WithTrueGroundPoints(const Project& project,
                             const SimulationTruth& truth) {
  Project out = project;
  for (GroundPoint& point : out.ground_points) {
    const auto it = truth.points_in_mapping.find(point.name);
    if (it == truth.points_in_mapping.end()) continue;
    point.position_in_mapping = it->second;
    if (out.frame)
      point.position_in_crs = out.frame->CrsFromMapping(it->second);
  }
  return out;
}

std::vector<ImageMeasurement> SimulatedTieMeasurements(
    const SimulatedBlock& block, const Project& project) {
  std::vector<ImageMeasurement> ties;
  for (const SimulatedMeasurement& m : block.measurements) {
    if (block.points[m.point_index].kind != SimulatedPointKind::TIE) continue;
    const Image* image =
        project.FindImage(block.exposures[m.exposure_index].image.name);
    if (image == nullptr) continue;
    ImageMeasurement t;
    t.image_id = image->image_id;
    t.point_id = static_cast<PointId>(m.point_index + 1);
    t.xy_mm = m.observed_xy_mm;
    ties.push_back(t);
  }
  return ties;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/run_pipeline.h"

#include "adjustment/bundle_adjuster.h"
#include "core/atomic_file.h"
#include "core/input_hasher.h"
#include "core/logging.h"
#include "core/timer.h"
#include "core/units.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/colmap_model.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "matching/colmap_import.h"
#include "matching/database.h"
#include "matching/tiepoint_quality.h"
#include "matching/workspace.h"
#include "pipeline/adjustment_output.h"
#include "pipeline/calibration_groups.h"
#include "pipeline/initial_orientation.h"
#include "pipeline/plausibility_output.h"
#include "pipeline/prior_check.h"
#include "pipeline/retrack.h"
#include "pipeline/run_evaluation.h"
#include "pipeline/terrain_probe.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <locale>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace aat {
namespace {

namespace fs = std::filesystem;
std::string ReadFileOrEmpty(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// DIR/run_state.txt: one "stage hash" line per finished stage.
class StageState {
 public:
  explicit StageState(std::string path) : path_(std::move(path)) {
    std::ifstream in(path_);
    std::string stage, hash;
    while (in >> stage >> hash) hashes_[stage] = hash;
  }
  bool Done(const std::string& stage, const std::string& hash) const {
    const auto it = hashes_.find(stage);
    return it != hashes_.end() && it->second == hash;
  }
  // Records the stage and rewrites the file atomically.
  void Finish(const std::string& stage, const std::string& hash) {
    hashes_[stage] = hash;
    std::string text;
    for (const auto& [s, h] : hashes_) text += s + " " + h + "\n";
    WriteFileAtomically(path_, text);
  }
  void Forget(const std::string& stage) { hashes_.erase(stage); }

 private:
  std::string path_;
  std::map<std::string, std::string> hashes_;
};

// Every input file of the project (not the images: the extraction hashes
// cover those).
std::string ProjectHash(const Project& project) {
  InputHasher h;
  for (const std::string& path : {project.path,
                                  project.gnss_imu_path,
                                  project.ground_points_path,
                                  project.measurements_path,
                                  project.gcp_list_path,
                                  project.tie_points_path}) {
    h.Add(path).Add(path.empty() ? std::string() : ReadFileOrEmpty(path));
  }
  for (const Image& image : project.images) h.Add(image.name);
  return h.Hex();
}

// Hash of a file's bytes, read in chunks (a COLMAP database can be large).
std::string FileContentHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  InputHasher h;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h.Add(buffer.data(), static_cast<size_t>(in.gcount()));
  }
  return h.Hex();
}

// extract: features of every image (skipping unchanged ones). Returns the
// number of images extracted.
int ExtractStage(const Project& project,
                 const FeatureExtractionOptions& options,
                 bool force,
                 Database* db,
                 std::ostream& log) {
  const ExtractStageReport report =
      ExtractWorkspaceFeatures(project, options, force, db, log);
  log << "extract: " << report.BriefReport() << std::endl;
  return report.num_extracted;
}

// match: every pair of pairs.txt (skipping unchanged ones). Returns the
// number of pairs matched.
int MatchStage(const Project& project,
               const WorkspacePaths& paths,
               const std::map<ImageId, ExteriorOrientation>& eos,
               const RunPipelineOptions& run,
               const MatchingOptions& options,
               double terrain_height_m,
               Database* db,
               std::ostream& log) {
  const MatchStageReport report = MatchWorkspacePairs(project,
                                                      paths,
                                                      eos,
                                                      options,
                                                      terrain_height_m,
                                                      run.terrain_range_m,
                                                      run.force,
                                                      db,
                                                      log);
  log << "match: " << report.BriefReport() << std::endl;
  return report.NumMatched();
}

// The match hashes of every pair of pairs.txt: the input of `tracks`.
std::string MatchStateHash(const Project& project,
                           const WorkspacePaths& paths,
                           const Database& db) {
  std::map<std::string, ImageId> id_of;
  for (const Image& image : project.images) id_of[image.name] = image.image_id;
  InputHasher h;
  for (const auto& [a, b] : ReadPairsFile(paths.pairs)) {
    const ImageId i = id_of.at(a), j = id_of.at(b);
    h.Add(db.ReadStageHash("match",
                           Database::PairId(std::min(i, j), std::max(i, j))));
  }
  return h.Hex();
}

// tiepoints_image.csv (image, point, col, row[, sigma_px]); tie point names
// get ids 1, 2, ... in order of appearance (`names[id - 1]`).
std::vector<ImageMeasurement> ReadTieMeasurements(
    const std::string& path,
    const Project& project,
    std::vector<std::string>* names) {
  const CsvTable table =
      CsvTable::Read(path, {"image", "point", "col", "row", "sigma_px"});
  std::map<std::string, PointId> ids;
  std::vector<ImageMeasurement> measurements;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    const std::string image_name = table.GetString(r, "image");
    const Image* image = project.FindImage(image_name);
    if (image == nullptr) table.Fail(r, "image", "unknown image " + image_name);
    const std::string point = table.GetString(r, "point");
    auto it = ids.find(point);
    if (it == ids.end()) {
      it = ids.emplace(point, static_cast<PointId>(names->size() + 1)).first;
      names->push_back(point);
    }
    const Camera& camera = project.CameraOf(*image);
    ImageMeasurement m;
    m.image_id = image->image_id;
    m.point_id = it->second;
    m.xy_mm = camera.ImageFromPixel(
        Eigen::Vector2d(table.GetDouble(r, "col"), table.GetDouble(r, "row")));
    const std::optional<double> sigma_px =
        table.GetOptionalDouble(r, "sigma_px");
    if (sigma_px) m.sigma_mm = *sigma_px * camera.pixel_pitch_mm;
    measurements.push_back(m);
  }
  return measurements;
}

BundleAdjustmentConfig MakeConfig(const RunPipelineOptions& o) {
  // The set or groups file, read as `aat adjust` reads it
  // (pipeline/calibration_groups.h).
  std::optional<BundleAdjustmentConfig> config =
      CalibrationConfig(o.calibration);
  config->control_points = ControlPointSelection(o.control);
  // Check points never enter (their image measurements neither): the report
  // intersects them with the adjusted orientation, as for DSO.
  return *config;
}

// Writes DIR/adjustment/: orientation.csv, calibration.yaml (with sigmas and
// correlations), summary.txt.
void WriteAdjustment(const std::string& dir,
                     const Project& project,
                     const BundleAdjustmentSummary& summary,
                     const BundleAdjustmentResult& result) {
  WriteOrientationAndCalibration(dir, project, summary, result);
  WriteFileAtomically(dir + "/summary.txt", summary.BriefReport());
}

// The tie points of the adjusted block with their active observations.
std::vector<ColmapExportPoint> ExportPoints(
    const Project& project,
    const std::vector<ImageMeasurement>& ties,
    const BundleAdjustmentSummary& summary,
    const BundleAdjustmentResult& result) {
  std::set<std::pair<std::string, std::string>> rejected;  // image, "tie N"
  for (const RejectedObservation& r : summary.rejected) {
    if (r.group == ObservationGroup::TIE_IMAGE)
      rejected.insert({r.image, r.point});
  }
  std::map<PointId, std::vector<ImageMeasurement>> observations;
  for (const ImageMeasurement& m : ties) {
    const std::string image = project.images.at(m.image_id - 1).name;
    if (rejected.count({image, "tie " + std::to_string(m.point_id)})) continue;
    observations[m.point_id].push_back(m);
  }
  std::map<ImageId, const ExteriorOrientation*> eos;
  for (const AdjustedImage& image : result.images)
    eos[image.image_id] = &image.eo;
  std::vector<ColmapExportPoint> points;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind != AdjustedPointKind::TIE) continue;
    ColmapExportPoint point;
    point.point_id = p.point_id;
    point.position_in_mapping = p.position_in_mapping;
    double sum_px = 0.0;
    for (const ImageMeasurement& m : observations[p.point_id]) {
      const auto eo = eos.find(m.image_id);
      if (eo == eos.end()) continue;
      const Camera& camera =
          result.cameras.at(project.images.at(m.image_id - 1).camera_id);
      Eigen::Vector2d xy;
      if (!camera.Project(eo->second->CameraFromMapping(p.position_in_mapping),
                          &xy)) {
        continue;
      }
      sum_px += (xy - m.xy_mm).norm() / camera.pixel_pitch_mm;
      point.observations.push_back(m);
    }
    if (point.observations.size() < 2) continue;
    point.mean_reprojection_error_px = sum_px / point.observations.size();
    points.push_back(point);
  }
  return points;
}

// Hash of a set of EOs (the initial orientation the tracks stage used).
std::string EoHash(const std::map<ImageId, ExteriorOrientation>& eos) {
  InputHasher h;
  for (const auto& [id, eo] : eos) {
    h.Add(static_cast<int64_t>(id));
    HashEo(&h, eo);
  }
  return h.Hex();
}

std::string Vec(const Eigen::Vector3d& v, int digits) {
  return "[" + FormatFixed(v.x(), digits) + ", " + FormatFixed(v.y(), digits) +
         ", " + FormatFixed(v.z(), digits) + "]";
}

// DIR/summary.yaml: the headline figures (read back when the later stages
// are skipped) and the calibration against the simulator's truth.
std::string SummaryYaml(
    const RunPipelineSummary& s,
    const BundleAdjustmentSummary& adjustment,
    const std::optional<SystemCalibration>& truth,
    const std::vector<std::pair<std::string, Eigen::Vector3d>>&
        gnss_residuals) {
  std::string y = "# aat run: headline figures\n";
  y += "num_images: " + std::to_string(s.num_images) + "\n";
  y += "num_oriented_images: " + std::to_string(s.num_oriented_images) + "\n";
  y += "num_tie_points: " + std::to_string(s.num_tie_points) + "\n";
  y += "sigma0: " + FormatFixed(s.sigma0, 6) + "\n";
  y += "sigma0_um: " + FormatFixed(s.sigma0_um, 4) + "\n";
  y += "tie_sigma_um: " + FormatFixed(s.tie_sigma_um, 4) + "\n";
  y += "tie_sigma_px: " + FormatFixed(s.tie_sigma_px, 4) + "\n";
  y += std::string("tie_sigma_estimated: ") +
       (s.tie_sigma_estimated ? "true" : "false") + "\n";
  y += "# a-posteriori sigma0 per observation group (v'Pv / redundancy)\n";
  y += "group_sigma0:\n";
  for (const auto& [group, sigma0] : s.group_sigma0)
    y += "  " + group + ": " + FormatFixed(sigma0, 4) + "\n";
  y += "reprojection_rms_px: " + FormatFixed(s.reprojection_rms_px, 4) + "\n";
  y += "num_check_points: " + std::to_string(s.num_check_points) + "\n";
  // Figures that were not computed are null, with the reason, never zeros.
  const bool icps = s.num_check_points > 0;
  auto icp_figure = [&](const char* key,
                        bool computed,
                        const Eigen::Vector3d& v,
                        const char* why_not) {
    y += std::string(key) + ": " +
         (computed ? Vec(v, 5) : std::string("null  # ") + why_not) + "\n";
  };
  icp_figure("dso_icp_rms_m", icps, s.dso_icp_rms_m, "no check points");
  y += std::string("has_iso: ") + (s.has_iso ? "true" : "false") + "\n";
  const char* no_iso = icps ? "no ISO adjustment" : "no check points";
  icp_figure("iso_icp_rms_m", icps && s.has_iso, s.iso_icp_rms_m, no_iso);
  icp_figure("iso_icp_predicted_rms_m",
             icps && s.has_iso,
             s.iso_icp_predicted_rms_m,
             no_iso);
  y += "aat_label: '" + s.aat_label + "'\n";
  const char* no_aat =
      icps ? "no adjustment with control points" : "no check points";
  icp_figure(
      "aat_icp_rms_m", icps && !s.aat_label.empty(), s.aat_icp_rms_m, no_aat);
  icp_figure("aat_icp_predicted_rms_m",
             icps && !s.aat_label.empty(),
             s.aat_icp_predicted_rms_m,
             no_aat);
  y += "report_json: '" + s.report_json + "'\n";
  y += "report_html: '" + s.report_html + "'\n";
  y += "colmap_dir: '" + s.colmap_dir + "'\n";
  y += PlausibilityYaml(s.warnings, s.success ? "" : s.message);
  y += "# value, sigma and truth in the parameter's unit (rad, m, s, mm)\n";
  y += "calibration:\n";
  for (const CalibrationParameterEstimate& c : adjustment.calibration) {
    y += "  - {name: " + c.name + ", unit: '" + c.unit +
         "', value: " + FormatDouble(c.value) +
         ", sigma: " + FormatDouble(c.sigma);
    if (truth) {
      std::optional<double> t;
      const std::map<std::string, double> known = {
          {"boresight_roll", truth->boresight_rpy_rad.x()},
          {"boresight_pitch", truth->boresight_rpy_rad.y()},
          {"boresight_yaw", truth->boresight_rpy_rad.z()},
          {"gnss_shift_x", truth->gnss_shift_m.x()},
          {"gnss_shift_y", truth->gnss_shift_m.y()},
          {"gnss_shift_z", truth->gnss_shift_m.z()},
          {"time_offset", truth->time_offset_s}};
      const auto it = known.find(c.name);
      if (it != known.end()) y += ", truth: " + FormatDouble(it->second);
    }
    y += "}\n";
  }
  y += "gnss_residuals:\n";
  for (const ResidualGroupStatistics& g : adjustment.groups) {
    if (g.group != ObservationGroup::GNSS) continue;
    y += "  rms_m: " +
         Vec(g.rms.size() == 3 ? Eigen::Vector3d(g.rms)
                               : Eigen::Vector3d::Zero(),
             4) +
         "\n";
  }
  // Per image: adjusted projection centre minus the GNSS-derived one (a-priori
  // calibration; includes any estimated GNSS shift), mapping frame, m.
  y += "  per_image_m:\n";
  for (const auto& [name, d] : gnss_residuals) {
    y += "    '" + name + "': " + Vec(d, 4) + "\n";
  }
  return y;
}

void ReadSummaryYaml(const std::string& path, RunPipelineSummary* s) {
  const YAML::Node n = YAML::LoadFile(path);
  // null (not computed): zeros in memory, where num_check_points, has_iso
  // and aat_label say what was computed.
  auto vec = [&](const char* key) {
    if (!n[key] || n[key].IsNull()) return Eigen::Vector3d::Zero().eval();
    const auto v = n[key].as<std::vector<double>>();
    return Eigen::Vector3d(v.at(0), v.at(1), v.at(2));
  };
  s->num_images = n["num_images"].as<int>();
  s->num_oriented_images = n["num_oriented_images"].as<int>();
  s->num_tie_points = n["num_tie_points"].as<int>();
  s->sigma0 = n["sigma0"].as<double>();
  s->sigma0_um = n["sigma0_um"].as<double>();
  s->tie_sigma_um = n["tie_sigma_um"].as<double>();
  s->reprojection_rms_px = n["reprojection_rms_px"].as<double>();
  s->num_check_points = n["num_check_points"].as<int>();
  s->dso_icp_rms_m = vec("dso_icp_rms_m");
  s->has_iso = !n["has_iso"] || n["has_iso"].as<bool>();
  s->iso_icp_rms_m = vec("iso_icp_rms_m");
  s->iso_icp_predicted_rms_m = vec("iso_icp_predicted_rms_m");
  if (n["tie_sigma_px"]) s->tie_sigma_px = n["tie_sigma_px"].as<double>();
  if (n["tie_sigma_estimated"])
    s->tie_sigma_estimated = n["tie_sigma_estimated"].as<bool>();
  if (n["group_sigma0"]) {
    for (const auto& g : n["group_sigma0"])
      s->group_sigma0[g.first.as<std::string>()] = g.second.as<double>();
  }
  if (n["aat_label"]) {
    s->aat_label = n["aat_label"].as<std::string>();
    s->aat_icp_rms_m = vec("aat_icp_rms_m");
    s->aat_icp_predicted_rms_m = vec("aat_icp_predicted_rms_m");
  }
  s->report_json = n["report_json"].as<std::string>();
  s->report_html = n["report_html"].as<std::string>();
  s->colmap_dir = n["colmap_dir"].as<std::string>();
  s->warnings = PlausibilityFromYaml(n["warnings"]);
}

}  // namespace

bool RunPipelineOptions::Check() const {
  if (project_path.empty()) {
    LOG(ERROR) << "RunPipelineOptions: project_path empty";
    return false;
  }
  if (out_dir.empty()) {
    LOG(ERROR) << "RunPipelineOptions: out_dir empty";
    return false;
  }
  if (!(terrain_range_m >= 0.0)) {
    LOG(ERROR) << "RunPipelineOptions: terrain_range_m must be >= 0";
    return false;
  }
  if (!(consumer_min_overlap_share > 0.0 &&
        consumer_min_overlap_share <= 1.0)) {
    LOG(ERROR)
        << "RunPipelineOptions: consumer_min_overlap_share must be in (0, 1]";
    return false;
  }
  if (!(boresight_sigma_deg >= 0.0)) {
    LOG(ERROR) << "RunPipelineOptions: boresight_sigma_deg must be >= 0";
    return false;
  }
  if (num_threads < 0) {
    LOG(ERROR) << "RunPipelineOptions: num_threads must be >= 0";
    return false;
  }
  return extraction.Check() && image_orientation.Check() && pairs.Check() &&
         tracks.Check() && triangulation.Check() && completion.Check() &&
         retrack.Check();
}

std::string RunPipelineSummary::BriefReport() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed;
  s << "run: " << (success ? "done" : "FAILED: " + message) << " in "
    << std::setprecision(1) << total_seconds << " s\n";
  s << "  images oriented: " << num_oriented_images << " of " << num_images
    << ", tie points: " << num_tie_points << "\n";
  s << std::setprecision(3) << "  sigma0: " << sigma0 << " (" << sigma0_um
    << " um a posteriori), reprojection RMS " << reprojection_rms_px
    << " px, tie sigma " << tie_sigma_um << " um = " << tie_sigma_px << " px ("
    << (tie_sigma_estimated ? "estimated" : "stated") << ")\n";
  if (!group_sigma0.empty()) {
    s << "  sigma0 by group:";
    for (const auto& [group, value] : group_sigma0)
      s << " " << group << " " << value;
    s << "\n";
  }
  if (num_check_points > 0) {
    s << "  ICP RMS X/Y/Z [m]: DSO " << dso_icp_rms_m.transpose();
    if (has_iso) {
      s << " | ISO (no GCPs) " << iso_icp_rms_m.transpose() << " (predicted "
        << iso_icp_predicted_rms_m.transpose() << ")";
    } else {
      s << " | ISO (no GCPs) not determinable (no datum without GCPs)";
    }
    if (!aat_label.empty()) {
      s << " | " << aat_label << " " << aat_icp_rms_m.transpose()
        << " (predicted " << aat_icp_predicted_rms_m.transpose() << ")";
    }
    s << ", " << num_check_points << " ICPs\n";
  } else {
    s << "  check points: none\n";
  }
  if (!report_json.empty()) s << "  report: " << report_json << "\n";
  if (!report_html.empty()) s << "  report: " << report_html << "\n";
  if (!colmap_dir.empty()) s << "  COLMAP model: " << colmap_dir << "\n";
  for (const PlausibilityWarning& w : warnings)
    s << "  " << PlausibilitySeverityName(w.severity) << ": " << w.code << ": "
      << w.message << "\n";
  return s.str();
}

RunPipelineSummary RunPipeline(const RunPipelineOptions& options,
                               std::ostream& log) {
  THROW_CHECK(options.Check());
  const Clock::time_point run_start = Clock::now();
  RunPipelineSummary summary;
  Project project = LoadProject(options.project_path);
  summary.num_images = static_cast<int>(project.images.size());
  fs::create_directories(options.out_dir);
  const std::string out = fs::absolute(options.out_dir).string();
  StageState state(out + "/run_state.txt");
  if (options.force) {
    for (const char* s : {"import",
                          "pairs",
                          "image-orientation",
                          "tracks",
                          "orientation",
                          "retrack",
                          "adjust",
                          "evaluate",
                          "export"}) {
      state.Forget(s);
    }
  }
  const std::string project_hash = ProjectHash(project);
  auto timed =
      [&](const std::string& name, bool skipped, Clock::time_point start) {
        StageTiming t{name, skipped ? 0.0 : SecondsSince(start), skipped};
        summary.stages.push_back(t);
        log << "stage " << name << ": " << FormatFixed(t.seconds, 1) << " s"
            << (skipped ? " (done before, skipped)" : "") << std::endl;
      };

  double terrain_height_m = options.terrain_height_m;
  if (!std::isfinite(terrain_height_m)) {
    terrain_height_m = MeanTerrainHeight(project);
  }
  auto prior_eos = PriorExteriorOrientations(project);
  // Direct georeferencing as read, kept when the initial orientation comes
  // from the images.
  const auto dso_eos = prior_eos;
  bool oriented_from_images = false;

  // Tie points: imported from a COLMAP database, else the matching stages
  // when the project has images, else the project's own tie measurements.
  const bool import_colmap = !options.colmap_database.empty();
  const bool match_images = !import_colmap && !project.images_dir.empty();
  const WorkspacePaths paths(out + "/workspace");
  std::vector<std::string> tie_names;
  std::vector<ImageMeasurement> ties;
  // The database of the verified matches the tracks stage used.
  std::string tracks_database;
  std::string ties_hash;
  // The matching prior: the project's GNSS/IMU sigma and the boresight's.
  MatchingOptions matching = options.matching;
  matching.prior_position_sigma_m = project.stochastic.gnss_sigma_m.maxCoeff();
  {
    const double sa = project.stochastic.imu_sigma_rad.maxCoeff();
    const double sb = DegToRad(options.boresight_sigma_deg);
    matching.prior_attitude_sigma_rad = std::sqrt(sa * sa + sb * sb);
  }
  if (!matching.Check()) throw std::runtime_error("invalid matching options");
  ColmapRoute colmap_route;
  colmap_route.use = options.colmap_mapper;
  colmap_route.mapper.executable = options.colmap_executable;
  colmap_route.mapper.num_threads =
      options.num_threads > 0
          ? options.num_threads
          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  colmap_route.work_dir = paths.dir + "/colmap_mapper";
  colmap_route.image_dir = project.images_dir;
  auto tracks_stage = [&](const std::string& matches_hash, const Database& db) {
    // Initial orientation from the images where the priors are missing or
    // consumer grade (pipeline/initial_orientation.h); it replaces the
    // direct georeferencing as the triangulation's and the adjustment's
    // initial EO.
    const bool from_images =
        UsesImageOrientation(options.initial_orientation, project, prior_eos);
    if (from_images) {
      const Clock::time_point start = Clock::now();
      // Its bundle adjustments on the run's threads.
      ImageOrientationOptions image_orientation = options.image_orientation;
      image_orientation.num_threads = colmap_route.mapper.num_threads;
      const ImageOrientationOptions& o = image_orientation;
      InputHasher orientation_hash;
      orientation_hash.Add(project_hash)
          .Add(matches_hash)
          .Add(EoHash(prior_eos))
          .Add(options.control)
          .Add(static_cast<int64_t>(colmap_route.use))
          .Add(static_cast<int64_t>(o.min_pair_matches))
          .Add(static_cast<int64_t>(o.max_initial_candidates))
          .Add(o.min_initial_angle_deg)
          .Add(o.max_reprojection_error_px)
          .Add(o.min_triangulation_angle_deg)
          .Add(static_cast<int64_t>(o.min_registration_inliers))
          .Add(o.min_registration_inlier_share)
          .Add(static_cast<int64_t>(o.ransac_iterations))
          .Add(static_cast<int64_t>(o.refine_intrinsics))
          .Add(static_cast<int64_t>(o.refine_camera_constant))
          .Add(o.camera_constant_prior_share)
          .Add(o.distortion_prior_sigma)
          .Add(o.bundle_growth_factor)
          .Add(static_cast<int64_t>(o.max_bundle_iterations));
      const std::string state_file = paths.dir + "/image_orientation.txt";
      double model_terrain_m = 0.0;
      const bool done =
          state.Done("image-orientation", orientation_hash.Hex()) &&
          fs::exists(state_file);
      if (done) {
        model_terrain_m =
            ApplyImageOrientationState(state_file, &project, &prior_eos);
      } else {
        state.Forget("image-orientation");
        model_terrain_m =
            OrientFromImages(db,
                             ControlPointSelection(options.control),
                             image_orientation,
                             &project,
                             &prior_eos,
                             log,
                             colmap_route)
                .terrain_height_m;
        WriteFileAtomically(
            state_file,
            FormatImageOrientationState(project, prior_eos, model_terrain_m));
        state.Finish("image-orientation", orientation_hash.Hex());
      }
      oriented_from_images = true;
      if (!std::isfinite(options.terrain_height_m)) {
        log << "orientation: terrain height " << FormatFixed(model_terrain_m, 1)
            << " m (median of the model points; was "
            << FormatFixed(terrain_height_m, 1) << " m)" << std::endl;
        terrain_height_m = model_terrain_m;
      }
      timed("image-orientation", done, start);
    }
    const TriangulationOptions triangulation =
        from_images ? options.triangulation
                    : TriangulationForPriors(project,
                                             prior_eos,
                                             terrain_height_m,
                                             matching,
                                             options.triangulation);
    const Clock::time_point start = Clock::now();
    InputHasher tracks_hash;
    tracks_hash.Add(project_hash)
        .Add(matches_hash)
        .Add(EoHash(prior_eos))
        .Add(static_cast<int64_t>(options.tracks.conflict_policy))
        .Add(static_cast<int64_t>(options.tracks.min_track_length))
        .Add(triangulation.max_reprojection_error_px)
        .Add(options.triangulation.min_intersection_angle_deg)
        .Add(static_cast<int64_t>(options.completion.enabled))
        .Add(options.completion.min_search_radius_px)
        .Add(options.completion.max_search_radius_px)
        .Add(options.completion.residual_factor)
        .Add(options.completion.max_descriptor_angle_rad)
        .Add(options.completion.max_ratio)
        .Add(static_cast<int64_t>(options.completion.merge_tracks))
        .Add(options.completion.min_triangulated_share);
    const AreaMatchingOptions& area = options.completion.area;
    tracks_hash.Add(static_cast<int64_t>(area.enabled))
        .Add(static_cast<int64_t>(area.patch_radius_px))
        .Add(area.min_search_radius_px)
        .Add(area.max_search_radius_px)
        .Add(area.residual_factor)
        .Add(area.min_coarse_correlation)
        .Add(area.min_correlation)
        .Add(area.min_peak_margin)
        .Add(area.min_template_std)
        .Add(area.max_affine_scale)
        .Add(static_cast<int64_t>(area.max_iterations))
        .Add(static_cast<int64_t>(area.max_rounds));
    if (state.Done("tracks", tracks_hash.Hex()) &&
        fs::exists(paths.tiepoints_image)) {
      timed("tracks", true, start);
    } else {
      log << BuildTiePoints(project,
                            prior_eos,
                            db,
                            options.tracks,
                            triangulation,
                            options.completion,
                            paths)
          << std::endl;
      state.Finish("tracks", tracks_hash.Hex());
      timed("tracks", false, start);
    }
    ties = ReadTieMeasurements(paths.tiepoints_image, project, &tie_names);
    if (ties.empty()) {
      throw std::runtime_error(
          paths.tiepoints_image +
          ": no tie points (no verified matches survived the tracks stage); "
          "the block cannot be triangulated (see " +
          paths.tiepoints_json + ")");
    }
    ties_hash = InputHasher().Add(ReadFileOrEmpty(paths.tiepoints_image)).Hex();
    project.tie_measurements = ties;
  };
  if (import_colmap) {
    // The verified matches of a COLMAP database (matching/colmap_import.h),
    // in a database of their own so that they never mix with aat's.
    fs::create_directories(paths.dir);
    const Clock::time_point start = Clock::now();
    const std::string import_hash =
        InputHasher()
            .Add(project_hash)
            .Add(FileContentHash(options.colmap_database))
            .Hex();
    if (state.Done("import", import_hash) && fs::exists(paths.colmap_import)) {
      timed("import", true, start);
    } else {
      state.Forget("import");
      const ColmapImportReport report = ImportColmapDatabase(
          options.colmap_database, project, paths.colmap_import);
      log << "import: " << options.colmap_database << ": "
          << report.BriefReport() << std::endl;
      if (report.num_pairs == 0) {
        throw std::runtime_error(options.colmap_database +
                                 ": no verified matches between images of "
                                 "the project");
      }
      state.Finish("import", import_hash);
      timed("import", false, start);
    }
    tracks_database = paths.colmap_import;
    tracks_stage(import_hash, Database(paths.colmap_import));
  } else if (match_images) {
    fs::create_directories(paths.dir);
    Database db(paths.database);
    Clock::time_point start = Clock::now();
    const int extracted =
        ExtractStage(project, options.extraction, options.force, &db, log);
    timed("extract", extracted == 0, start);
    // The terrain height the pairs and the guided matching need: given,
    // the project's, else from probe pairs of the images
    // (pipeline/terrain_probe.h).
    if (std::isfinite(options.terrain_height_m)) {
      log << "terrain: height " << FormatFixed(terrain_height_m, 1)
          << " m (--terrain-height)" << std::endl;
    } else if (KnownTerrainHeight(project)) {
      log << "terrain: height " << FormatFixed(terrain_height_m, 1) << " m ("
          << (project.ground_points.empty() ? "mean of the take-off heights"
                                            : "mean of the ground points")
          << ")" << std::endl;
    } else {
      start = Clock::now();
      const TerrainProbe probe =
          ProbeTerrainHeight(project, prior_eos, db, matching);
      log << "terrain: " << probe.BriefReport() << std::endl;
      if (probe.success) terrain_height_m = probe.height_m;
      timed("terrain", false, start);
    }
    start = Clock::now();
    PairSelectionOptions pair_options = options.pairs;
    if (!options.min_overlap_share_given && HasConsumerGradePriors(project)) {
      pair_options.min_overlap_share = options.consumer_min_overlap_share;
      log << "pairs: consumer-grade attitudes: footprint overlap of at least "
          << FormatFixed(100.0 * pair_options.min_overlap_share, 0)
          << " % (--min-overlap to set it)" << std::endl;
    }
    InputHasher pairs_hash;
    pairs_hash.Add(project_hash)
        .Add(terrain_height_m)
        .Add(pair_options.min_overlap_share)
        .Add(static_cast<int64_t>(options.pairs.footprint_samples_per_edge))
        .Add(static_cast<int64_t>(options.pairs.exhaustive_without_priors));
    if (state.Done("pairs", pairs_hash.Hex()) && fs::exists(paths.pairs)) {
      timed("pairs", true, start);
    } else {
      const ConstantTerrainHeight terrain(terrain_height_m);
      PairSelectionReport report;
      const std::vector<ImagePair> pairs =
          SelectPairsForProject(project, terrain, pair_options, &report);
      std::vector<std::pair<std::string, std::string>> names;
      for (const ImagePair& p : pairs) {
        names.emplace_back(project.images[p.image_id1 - 1].name,
                           project.images[p.image_id2 - 1].name);
      }
      WritePairsFile(paths.pairs, names);
      log << "pairs: " << report.BriefReport() << std::endl;
      state.Finish("pairs", pairs_hash.Hex());
      timed("pairs", false, start);
    }

    start = Clock::now();
    // Gross heading errors of the priors (pipeline/prior_check.h), checked
    // on the pairs of a previous run and after matching; the pairs of
    // corrected images are matched again, until no image is corrected.
    CorrectPriorHeadings(db, &project, &prior_eos, log);
    int matched = MatchStage(project,
                             paths,
                             prior_eos,
                             options,
                             matching,
                             terrain_height_m,
                             &db,
                             log);
    for (int round = 0;
         round < 3 && CorrectPriorHeadings(db, &project, &prior_eos, log) > 0;
         ++round) {
      matched += MatchStage(project,
                            paths,
                            prior_eos,
                            options,
                            matching,
                            terrain_height_m,
                            &db,
                            log);
    }
    timed("match", matched == 0, start);
    tracks_database = paths.database;
    tracks_stage(MatchStateHash(project, paths, db), db);
  } else {
    if (project.tie_measurements.empty()) {
      throw std::runtime_error(options.project_path +
                               ": the project names neither an images folder "
                               "nor tie points");
    }
    ties = project.tie_measurements;
    ties_hash = "project";
    log << "run: no images folder; " << ties.size()
        << " tie measurements of the project" << std::endl;
  }

  // Initial orientation: direct georeferencing with the a-priori
  // calibration.
  {
    const Clock::time_point start = Clock::now();
    const std::string table = out + "/initial/orientation.csv";
    const std::string orientation_hash =
        InputHasher().Add(project_hash).Add(EoHash(prior_eos)).Hex();
    if (state.Done("orientation", orientation_hash) && fs::exists(table)) {
      timed("orientation", true, start);
    } else {
      std::vector<OrientationRow> rows;
      for (const auto& [id, eo] : prior_eos) {
        OrientationRow row;
        row.image_id = id;
        row.eo = eo;
        rows.push_back(row);
      }
      fs::create_directories(out + "/initial");
      WriteOrientationTable(table, project, rows);
      log << "orientation: " << rows.size() << " of " << project.images.size()
          << " images "
          << (oriented_from_images ? "from the images (datum above)"
                                   : "by direct georeferencing")
          << std::endl;
      state.Finish("orientation", orientation_hash);
      timed("orientation", false, start);
    }
  }

  // Integrated adjustment.
  // The initial orientation and cameras enter too: from the images they
  // change with the matches, not with the project.
  std::ostringstream cameras_text;
  cameras_text.precision(17);
  for (const auto& [id, camera] : project.cameras)
    cameras_text << id << " " << camera.Params().transpose() << "\n";
  auto adjust_hash_of = [&](const std::string& tie_points_hash) {
    return InputHasher()
        .Add(project_hash)
        .Add(tie_points_hash)
        .Add(EoHash(prior_eos))
        .Add(cameras_text.str())
        .Add(options.calibration)
        .Add(fs::exists(options.calibration)
                 ? ReadFileOrEmpty(options.calibration)
                 : std::string())
        .Add(options.control)
        .Add(static_cast<int64_t>(options.strict))
        .Add(static_cast<int64_t>(options.estimate_tie_sigma))
        .Hex();
  };
  std::string adjust_hash = adjust_hash_of(ties_hash);
  // The tie points again with the adjusted orientation (pipeline/retrack.h):
  // its state is keyed by the first adjustment's inputs, so that a rerun
  // finds the second tie points without the first adjustment.
  const WorkspacePaths retrack_paths(out + "/workspace/adjusted");
  const bool can_retrack = options.retrack.enabled && !tracks_database.empty();
  const std::string retrack_hash =
      InputHasher()
          .Add(adjust_hash)
          .Add(options.retrack.min_missed_share)
          .Add(static_cast<int64_t>(options.retrack.max_sampled_points))
          .Add(options.triangulation.max_reprojection_error_px)
          .Hex();
  bool retracked = false;
  // The second tie points as read from retrack_paths.tiepoints_image.
  struct RetrackedTies {
    std::vector<std::string> names;
    std::vector<ImageMeasurement> ties;
  };
  auto read_retracked_ties = [&]() {
    RetrackedTies r;
    r.ties =
        ReadTieMeasurements(retrack_paths.tiepoints_image, project, &r.names);
    return r;
  };
  auto use_retracked_ties = [&](RetrackedTies r) {
    tie_names = std::move(r.names);
    ties = std::move(r.ties);
    ties_hash =
        InputHasher().Add(ReadFileOrEmpty(retrack_paths.tiepoints_image)).Hex();
    project.tie_measurements = ties;
    adjust_hash = adjust_hash_of(ties_hash);
    retracked = true;
  };
  if (can_retrack && state.Done("retrack", retrack_hash) &&
      fs::exists(retrack_paths.tiepoints_image)) {
    use_retracked_ties(read_retracked_ties());
  }
  // Decided before: the first adjustment is the final one.
  const std::string kept_hash = "kept-" + retrack_hash;
  const bool retrack_decided =
      !can_retrack || retracked || state.Done("retrack", kept_hash);
  auto evaluate_hash_of = [&](const std::string& adjustment_hash) {
    return InputHasher()
        .Add(adjustment_hash)
        .Add(static_cast<int64_t>(options.write_html))
        .Hex();
  };
  const std::string adjustment_dir = out + "/adjustment";
  const std::string report_dir = out + "/report";
  const std::string colmap_dir = out + "/colmap";
  const bool adjust_done = state.Done("adjust", adjust_hash) &&
                           fs::exists(adjustment_dir + "/orientation.csv") &&
                           fs::exists(out + "/summary.yaml");
  const bool evaluate_done =
      state.Done("evaluate", evaluate_hash_of(adjust_hash)) &&
      fs::exists(report_dir + "/report.json");
  const bool export_done = state.Done("export", adjust_hash) &&
                           fs::exists(colmap_dir + "/points3D.txt");
  if (adjust_done && evaluate_done && export_done && retrack_decided) {
    const Clock::time_point start = Clock::now();
    ReadSummaryYaml(out + "/summary.yaml", &summary);
    timed("adjust", true, start);
    timed("evaluate", true, start);
    timed("export", true, start);
    summary.success = true;
    if (const auto failure = StrictPlausibilityFailure(summary.warnings);
        failure && options.strict) {
      summary.success = false;
      summary.message = *failure;
    }
    summary.total_seconds = SecondsSince(run_start);
    return summary;
  }

  Clock::time_point start = Clock::now();
  const BundleAdjustmentConfig config = MakeConfig(options);
  BundleAdjustmentOptions ba_options;
  ba_options.strict = options.strict;
  ba_options.num_threads = options.num_threads;
  ba_options.compute_point_covariance = true;
  ba_options.estimate_tie_point_sigma = options.estimate_tie_sigma;
  ba_options.estimate_gnss_imu_sigmas = HasConsumerGradePriors(project);
  // Initial EOs for the adjustment only when they come from the images:
  // from GNSS/IMU the adjuster computes its own, after its boresight yaw
  // search (direct georeferencing with the a-priori boresight would undo
  // it: the simulator's Fredrikstad, boresight yaw 161.8 gon, lost every
  // tie point that way).
  const std::map<ImageId, ExteriorOrientation> no_initial_eos;
  const std::map<ImageId, ExteriorOrientation>& initial_eos =
      oriented_from_images ? prior_eos : no_initial_eos;
  const BundleAdjuster adjuster(ba_options, config);
  BundleAdjustmentResult result;
  BundleAdjustmentSummary adjustment =
      adjuster.Solve(project, ties, &result, initial_eos);
  log << adjustment.BriefReport();
  if (!retrack_decided && adjustment.success) {
    const RetrackDecision decision =
        DecideRetrack(project,
                      prior_eos,
                      ReadTiePointObjectCsv(paths.tiepoints_object),
                      ties,
                      tie_names,
                      result,
                      options.completion.area,
                      options.retrack);
    log << "retrack: " << decision.BriefReport() << "; "
        << (decision.retrack
                ? "tie points built again with the adjusted orientation"
                : "kept")
        << std::endl;
    if (!decision.retrack) {
      state.Finish("retrack", kept_hash);
    } else {
      timed("first-adjust", false, start);
      start = Clock::now();
      // The verified matches again, intersected and completed with the
      // adjusted EOs and cameras; the adjustment keeps the a-priori cameras.
      Project adjusted = project;
      for (const auto& [id, camera] : result.cameras)
        adjusted.cameras[id] = camera;
      std::map<ImageId, ExteriorOrientation> adjusted_eos = prior_eos;
      for (const AdjustedImage& image : result.images)
        adjusted_eos[image.image_id] = image.eo;
      fs::create_directories(retrack_paths.dir);
      state.Forget("retrack");
      log << BuildTiePoints(adjusted,
                            adjusted_eos,
                            Database(tracks_database),
                            options.tracks,
                            options.triangulation,
                            options.completion,
                            retrack_paths)
          << std::endl;
      RetrackedTies second = read_retracked_ties();
      timed("retrack", false, start);
      if (second.ties.size() < ties.size()) {
        log << "retrack: " << second.ties.size() << " tie observations against "
            << ties.size() << " of the first tie points; the first kept"
            << std::endl;
        state.Finish("retrack", kept_hash);
      } else {
        state.Finish("retrack", retrack_hash);
        use_retracked_ties(std::move(second));
        start = Clock::now();
        result = BundleAdjustmentResult();
        adjustment = adjuster.Solve(project, ties, &result, initial_eos);
        log << adjustment.BriefReport();
      }
    }
  }
  summary.warnings =
      CheckPlausibility(project, ties, adjustment, result, dso_eos);
  LogPlausibility(summary.warnings, log);
  if (!result.images.empty()) {
    WriteAdjustment(adjustment_dir, project, adjustment, result);
    WriteAdjustmentReports(
        adjustment_dir,
        {options.project_path, options.calibration, options.control},
        project,
        adjustment,
        tie_names,
        summary.warnings);
  }
  if (!adjustment.success) {
    summary.message = "adjustment failed: " + adjustment.message;
    summary.total_seconds = SecondsSince(run_start);
    timed("adjust", false, start);
    return summary;
  }
  // Oriented by the triangulation: tied into the block by enough image
  // points (an image without them keeps its GNSS/IMU orientation).
  summary.num_oriented_images = 0;
  for (const AdjustedImage& image : result.images) {
    if (image.num_image_points >= kMinImagePointsForOrientation)
      ++summary.num_oriented_images;
  }
  summary.num_tie_points = adjustment.num_tie_points;
  summary.sigma0 = adjustment.sigma0;
  summary.sigma0_um = adjustment.sigma0_um;
  summary.tie_sigma_um = adjustment.tie_sigma_um;
  summary.tie_sigma_estimated =
      adjustment.num_variance_component_iterations > 0;
  {
    double pitch_mm = 0.0;
    for (const Image& image : project.images) {
      const double p = project.cameras.at(image.camera_id).pixel_pitch_mm;
      if (pitch_mm == 0.0 || p < pitch_mm) pitch_mm = p;
    }
    if (pitch_mm > 0)
      summary.tie_sigma_px = adjustment.tie_sigma_um * 1e-3 / pitch_mm;
  }
  summary.group_sigma0.clear();
  for (const ResidualGroupStatistics& g : adjustment.groups) {
    if (g.sigma0 > 0)
      summary.group_sigma0[ObservationGroupName(g.group)] = g.sigma0;
  }
  summary.reprojection_rms_px = adjustment.tie_rms_px;
  timed("adjust", false, start);
  state.Finish("adjust", adjust_hash);

  // Evaluation: the report of `aat evaluate` with this adjustment as ISO;
  // DSO under the project's a-priori calibration.
  start = Clock::now();
  EvaluationRequest request;
  request.project_path = options.project_path;
  request.write_html = options.write_html;
  request.strict = options.strict;
  PrecomputedIso iso{&adjustment,
                     &result,
                     options.calibration,
                     options.control,
                     &config,
                     &ba_options,
                     &initial_eos,
                     &dso_eos};
  std::ostringstream evaluation_log;
  const EvaluationHeadline headline =
      RunEvaluation(project, request, report_dir, evaluation_log, &iso);
  log << evaluation_log.str();
  summary.report_json = headline.report_json;
  summary.report_html = headline.report_html;
  summary.num_check_points = headline.num_iso_check_points;
  summary.dso_icp_rms_m = headline.dso_icp_rms_m;
  // A block whose only datum is its control points has no ISO column.
  summary.has_iso = headline.iso_label.rfind("ISO", 0) == 0;
  if (summary.has_iso) {
    summary.iso_icp_rms_m = headline.iso_icp_rms_m;
    summary.iso_icp_predicted_rms_m = headline.iso_icp_predicted_rms_m;
  }
  summary.aat_label = headline.aat_label;
  summary.aat_icp_rms_m = headline.aat_icp_rms_m;
  summary.aat_icp_predicted_rms_m = headline.aat_icp_predicted_rms_m;
  state.Finish("evaluate", evaluate_hash_of(adjust_hash));
  timed("evaluate", false, start);

  // COLMAP text model of the adjusted block.
  start = Clock::now();
  std::map<ImageId, ExteriorOrientation> eos;
  for (const AdjustedImage& image : result.images)
    eos[image.image_id] = image.eo;
  const std::vector<ColmapExportPoint> points =
      ExportPoints(project, ties, adjustment, result);
  WriteColmapTextModel(colmap_dir, project, result.cameras, eos, points);
  summary.colmap_dir = colmap_dir;
  log << "export: " << eos.size() << " images, " << points.size()
      << " points -> " << colmap_dir << std::endl;
  state.Finish("export", adjust_hash);
  timed("export", false, start);

  std::optional<SystemCalibration> truth;
  const fs::path truth_path =
      fs::path(project.base_dir) / "truth" / "calibration.yaml";
  if (fs::exists(truth_path))
    truth = ReadCalibrationYaml(truth_path.string(), project);
  std::vector<std::pair<std::string, Eigen::Vector3d>> gnss_residuals;
  for (const AdjustedImage& image : result.images) {
    const auto prior = dso_eos.find(image.image_id);
    if (prior == dso_eos.end()) continue;
    gnss_residuals.emplace_back(
        project.images.at(image.image_id - 1).name,
        image.eo.center_in_mapping - prior->second.center_in_mapping);
  }
  summary.success = true;
  if (const auto failure = StrictPlausibilityFailure(summary.warnings);
      failure && options.strict) {
    summary.success = false;
    summary.message = *failure;
  }
  WriteFileAtomically(out + "/summary.yaml",
                      SummaryYaml(summary, adjustment, truth, gnss_residuals));
  summary.total_seconds = SecondsSince(run_start);
  return summary;
}

}  // namespace aat

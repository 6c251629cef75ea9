// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/run_pipeline.h"

#include "adjustment/bundle_adjuster.h"
#include "core/atomic_file.h"
#include "core/fault_injection.h"
#include "core/input_hasher.h"
#include "core/logging.h"
#include "core/timer.h"
#include "core/units.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/colmap_model.h"
#include "io/csv.h"
#include "io/image_measurements_reader.h"
#include "io/project_io.h"
#include "io/tie_measurements_io.h"
#include "matching/database.h"
#include "matching/workspace.h"
#include "pipeline/adjustment_output.h"
#include "pipeline/calibration_groups.h"
#include "pipeline/initial_orientation.h"
#include "pipeline/plausibility_output.h"
#include "pipeline/retrack.h"
#include "pipeline/run_evaluation.h"
#include "pipeline/run_stages.h"
#include "pipeline/run_summary.h"
#include "pipeline/stage_commands.h"
#include "pipeline/stage_runner.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace aat {
namespace {

namespace fs = std::filesystem;

// The stages of `aat run` in order; --force forgets every one (extract and
// match redo their images and pairs through --force themselves).
constexpr const char* kRecordedStages[] = {"import",
                                           "pairs",
                                           "image-orientation",
                                           "tracks",
                                           "orientation",
                                           "retrack",
                                           "adjust",
                                           "evaluate",
                                           "export"};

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

// The absolute path of `dir`, created if missing.
std::string CreatedAbsolute(const std::string& dir) {
  fs::create_directories(dir);
  return fs::absolute(dir).string();
}

}  // namespace

PipelineRun::PipelineRun(const RunPipelineOptions& run_options,
                         std::ostream& run_log)
    : options(run_options),
      log(run_log),
      project(LoadProject(run_options.project_path)),
      out(CreatedAbsolute(run_options.out_dir)),
      out_lock(out),
      workspace_lock(out + "/workspace"),
      stages(out + "/run_state.txt", run_log),
      project_hash(ProjectHash(project)),
      paths(out + "/workspace"),
      control_points(ControlPointSelection(options.control, project)) {
  // The folders `aat run` writes under OUT (the rest of OUT is the user's).
  static const std::vector<std::string> kRunFolders = {
      "workspace", "initial", "adjustment", "report", "colmap"};
  if (const int n = RemoveLeftoverTemporaries(out, kRunFolders); n > 0) {
    log << "run: removed " << n << " temporary files of an interrupted run in "
        << out << std::endl;
  }
  if (options.force) {
    for (const char* s : kRecordedStages) stages.Forget(s);
  }
  terrain_height_m = options.terrain_height_m;
  if (!std::isfinite(terrain_height_m)) {
    terrain_height_m = MeanTerrainHeight(project);
  }
  prior_eos = PriorExteriorOrientations(project);
  dso_eos = prior_eos;
  matching =
      WithPriorSigmas(options.matching, project, options.boresight_sigma_deg);
  if (!matching.Check()) throw std::runtime_error("invalid matching options");
  colmap_route.use = options.colmap_mapper;
  colmap_route.mapper.executable = options.colmap_executable;
  colmap_route.mapper.num_threads =
      options.num_threads > 0
          ? options.num_threads
          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  colmap_route.work_dir = paths.dir + "/colmap_mapper";
  colmap_route.image_dir = project.images_dir;
}

namespace {

BundleAdjustmentConfig MakeConfig(const PipelineRun& run) {
  // The set or groups file, read as `aat adjust` reads it
  // (pipeline/calibration_groups.h).
  std::optional<BundleAdjustmentConfig> config =
      CalibrationConfig(run.options.calibration);
  config->control_points = run.control_points;
  // Check points never enter (their image measurements neither): the report
  // intersects them with the adjusted orientation, as for DSO.
  return *config;
}

// The input hash of the adjustment with the tie points of `ties_hash`.
std::string AdjustHash(const PipelineRun& run, const std::string& ties_hash) {
  const RunPipelineOptions& o = run.options;
  return InputHasher()
      .Add(run.project_hash)
      .Add(ties_hash)
      .Add(EoHash(run.prior_eos))
      .Add(run.cameras_text)
      .Add(o.calibration)
      .Add(fs::exists(o.calibration) ? ReadFileOrEmpty(o.calibration)
                                     : std::string())
      .Add(o.control)
      .Add(static_cast<int64_t>(o.strict))
      .Add(static_cast<int64_t>(o.estimate_tie_sigma))
      .Hex();
}

std::string EvaluateHash(const PipelineRun& run) {
  return InputHasher()
      .Add(run.adjust_hash)
      .Add(static_cast<int64_t>(run.options.write_html))
      .Hex();
}

// The retrack stage's outputs (workspace/adjusted) and the second tie points
// as read from there.
WorkspacePaths RetrackPaths(const PipelineRun& run) {
  return WorkspacePaths(run.out + "/workspace/adjusted");
}
struct RetrackedTies {
  std::vector<std::string> names;
  std::vector<ImageMeasurement> ties;
};
RetrackedTies ReadRetrackedTies(const PipelineRun& run) {
  RetrackedTies r;
  r.ties = ReadTieMeasurements(
      RetrackPaths(run).tiepoints_image, run.project, &r.names);
  return r;
}

// The second tie points become the adjustment's (and key it).
void UseRetrackedTies(PipelineRun* run, RetrackedTies r) {
  run->tie_names = std::move(r.names);
  run->ties = std::move(r.ties);
  run->ties_hash = InputHasher()
                       .Add(ReadFileOrEmpty(RetrackPaths(*run).tiepoints_image))
                       .Hex();
  run->project.tie_measurements = run->ties;
  run->adjust_hash = AdjustHash(*run, run->ties_hash);
}

// The retrack stage's two records: the second tie points used, or the first
// kept (then without outputs).
struct RetrackKeys {
  bool possible = false;  // enabled, and tie points of verified matches
  std::string retracked;
  std::string kept;
};

// Keys the adjustment and, where a previous run built the second tie points
// (pipeline/retrack.h), takes them: the retrack state is keyed by the first
// adjustment's inputs, so that a rerun finds the second tie points without
// the first adjustment. Returns whether the retrack stage is decided (the
// first adjustment is then the final one, or the second tie points are
// used).
bool KeyAdjustment(PipelineRun* run, RetrackKeys* keys) {
  std::ostringstream cameras_text;
  cameras_text.precision(17);
  for (const auto& [id, camera] : run->project.cameras)
    cameras_text << id << " " << camera.Params().transpose() << "\n";
  run->cameras_text = cameras_text.str();
  run->adjust_hash = AdjustHash(*run, run->ties_hash);
  const RunPipelineOptions& o = run->options;
  keys->possible = o.retrack.enabled && !run->tracks_database.empty();
  keys->retracked = InputHasher()
                        .Add(run->adjust_hash)
                        .Add(o.retrack.min_missed_share)
                        .Add(static_cast<int64_t>(o.retrack.max_sampled_points))
                        .Add(o.triangulation.max_reprojection_error_px)
                        .Hex();
  keys->kept = "kept-" + keys->retracked;
  if (!keys->possible) return true;
  if (run->stages.Done(
          "retrack", keys->retracked, {RetrackPaths(*run).tiepoints_image})) {
    UseRetrackedTies(run, ReadRetrackedTies(*run));
    return true;
  }
  return run->stages.Done("retrack", keys->kept, {});
}

// adjust, evaluate and export all done with the current inputs.
bool AdjustmentStagesDone(const PipelineRun& run) {
  return run.stages.Done("adjust",
                         run.adjust_hash,
                         {run.out + "/adjustment/orientation.csv",
                          run.out + "/summary.yaml"}) &&
         run.stages.Done("evaluate",
                         EvaluateHash(run),
                         {run.out + "/report/report.json"}) &&
         run.stages.Done(
             "export", run.adjust_hash, {run.out + "/colmap/points3D.txt"});
}

// adjust, evaluate and export skipped: the headline figures of summary.yaml.
void SkipAdjustmentStages(PipelineRun* run, RunPipelineSummary* summary) {
  const Clock::time_point start = Clock::now();
  ReadSummaryYaml(run->out + "/summary.yaml", summary);
  run->stages.Time("adjust", true, start);
  run->stages.Time("evaluate", true, start);
  run->stages.Time("export", true, start);
  summary->success = true;
  if (const auto failure = StrictPlausibilityFailure(summary->warnings);
      failure && run->options.strict) {
    summary->success = false;
    summary->message = *failure;
  }
}

// The run's integrated adjustment and what the report needs of it.
struct RunAdjustment {
  BundleAdjustmentConfig config;
  BundleAdjustmentOptions options;
  // Initial EOs for the adjustment only when they come from the images:
  // from GNSS/IMU the adjuster computes its own, after its boresight yaw
  // search (direct georeferencing with the a-priori boresight would undo
  // it: the simulator's Fredrikstad, boresight yaw 161.8 gon, lost every
  // tie point that way).
  std::map<ImageId, ExteriorOrientation> initial_eos;
  BundleAdjustmentResult result;
  BundleAdjustmentSummary summary;
  // Start of the final adjustment's timing.
  Clock::time_point start;
};

// Where the tracks stage's predictions missed (pipeline/retrack.h): the tie
// points again with the adjusted orientation and, when they have at least as
// many observations, the adjustment again with them.
void RetrackStage(PipelineRun* run,
                  const RetrackKeys& keys,
                  const BundleAdjuster& adjuster,
                  RunAdjustment* a) {
  const RunPipelineOptions& o = run->options;
  const RetrackDecision decision =
      DecideRetrack(run->project,
                    run->prior_eos,
                    ReadTiePointObjectCsv(run->paths.tiepoints_object),
                    run->ties,
                    run->tie_names,
                    a->result,
                    o.completion.area,
                    o.retrack);
  run->log << "retrack: " << decision.BriefReport() << "; "
           << (decision.retrack
                   ? "tie points built again with the adjusted orientation"
                   : "kept")
           << std::endl;
  SetFaultStage("retrack");
  if (!decision.retrack) {
    run->stages.Record("retrack", keys.kept);
    return;
  }
  run->stages.Time("first-adjust", false, a->start);
  a->start = Clock::now();
  // The verified matches again, intersected and completed with the
  // adjusted EOs and cameras; the adjustment keeps the a-priori cameras.
  Project adjusted = run->project;
  for (const auto& [id, camera] : a->result.cameras)
    adjusted.cameras[id] = camera;
  std::map<ImageId, ExteriorOrientation> adjusted_eos = run->prior_eos;
  for (const AdjustedImage& image : a->result.images)
    adjusted_eos[image.image_id] = image.eo;
  const WorkspacePaths retrack_paths = RetrackPaths(*run);
  fs::create_directories(retrack_paths.dir);
  run->stages.Forget("retrack");
  run->log << BuildTiePoints(adjusted,
                             adjusted_eos,
                             Database(run->tracks_database),
                             o.tracks,
                             o.triangulation,
                             o.completion,
                             retrack_paths)
           << std::endl;
  RetrackedTies second = ReadRetrackedTies(*run);
  run->stages.Time("retrack", false, a->start);
  if (second.ties.size() < run->ties.size()) {
    run->log << "retrack: " << second.ties.size()
             << " tie observations against " << run->ties.size()
             << " of the first tie points; the first kept" << std::endl;
    run->stages.Record("retrack", keys.kept);
    return;
  }
  run->stages.Record("retrack", keys.retracked);
  UseRetrackedTies(run, std::move(second));
  a->start = Clock::now();
  a->result = BundleAdjustmentResult();
  a->summary =
      adjuster.Solve(run->project, run->ties, &a->result, a->initial_eos);
  run->log << a->summary.BriefReport();
}

// The integrated adjustment; the retrack stage after the first one when it
// is not decided yet.
RunAdjustment Adjust(PipelineRun* run,
                     const RetrackKeys& keys,
                     bool retrack_decided) {
  const RunPipelineOptions& o = run->options;
  RunAdjustment a;
  a.start = Clock::now();
  SetFaultStage("adjust");
  a.config = MakeConfig(*run);
  a.options.strict = o.strict;
  a.options.num_threads = o.num_threads;
  a.options.compute_point_covariance = true;
  a.options.estimate_tie_point_sigma = o.estimate_tie_sigma;
  a.options.estimate_gnss_imu_sigmas = HasConsumerGradePriors(run->project);
  if (run->oriented_from_images) {
    a.initial_eos = run->prior_eos;
  } else {
    // An image whose attitude the heading check dropped (pipeline/
    // prior_check.h) starts from its corrected prior.
    for (const Image& image : run->project.images) {
      const auto prior = run->prior_eos.find(image.image_id);
      if (!image.gnss_imu.has_attitude && prior != run->prior_eos.end())
        a.initial_eos[image.image_id] = prior->second;
    }
  }
  const BundleAdjuster adjuster(a.options, a.config);
  a.summary = adjuster.Solve(run->project, run->ties, &a.result, a.initial_eos);
  run->log << a.summary.BriefReport();
  if (!retrack_decided && a.summary.success)
    RetrackStage(run, keys, adjuster, &a);
  return a;
}

// Writes DIR/adjustment/: orientation.csv, calibration.yaml (with sigmas and
// correlations), summary.txt, adjustment.json and gnss_imu_residuals.csv.
void WriteAdjustment(const std::string& dir,
                     const PipelineRun& run,
                     const RunAdjustment& a,
                     const std::vector<PlausibilityWarning>& warnings) {
  WriteOrientationAndCalibration(dir, run.project, a.summary, a.result);
  WriteFileAtomically(dir + "/summary.txt", a.summary.BriefReport());
  WriteAdjustmentReports(
      dir,
      {run.options.project_path, run.options.calibration, run.options.control},
      run.project,
      a.summary,
      run.tie_names,
      warnings);
}

// The end of the adjust stage: plausibility, DIR/adjustment/ and the
// headline figures. Returns false (the message in `summary`) when the
// adjustment failed; the stage is then not recorded.
bool FinishAdjustStage(PipelineRun* run,
                       const RunAdjustment& a,
                       RunPipelineSummary* summary) {
  SetFaultStage("adjust");
  const Project& project = run->project;
  const BundleAdjustmentSummary& adjustment = a.summary;
  summary->warnings =
      CheckPlausibility(project, run->ties, adjustment, a.result, run->dso_eos);
  LogPlausibility(summary->warnings, run->log);
  if (!a.result.images.empty())
    WriteAdjustment(run->out + "/adjustment", *run, a, summary->warnings);
  if (!adjustment.success) {
    summary->message = "adjustment failed: " + adjustment.message;
    run->stages.Time("adjust", false, a.start);
    return false;
  }
  // Oriented by the triangulation: tied into the block by enough image
  // points (an image without them keeps its GNSS/IMU orientation).
  summary->num_oriented_images = 0;
  for (const AdjustedImage& image : a.result.images) {
    if (image.num_image_points >= kMinImagePointsForOrientation)
      ++summary->num_oriented_images;
  }
  summary->num_tie_points = adjustment.num_tie_points;
  summary->sigma0 = adjustment.sigma0;
  summary->sigma0_um = adjustment.sigma0_um;
  summary->tie_sigma_um = adjustment.tie_sigma_um;
  summary->tie_sigma_estimated =
      adjustment.num_variance_component_iterations > 0;
  double pitch_mm = 0.0;
  for (const Image& image : project.images) {
    const double p = project.cameras.at(image.camera_id).pixel_pitch_mm;
    if (pitch_mm == 0.0 || p < pitch_mm) pitch_mm = p;
  }
  if (pitch_mm > 0)
    summary->tie_sigma_px = adjustment.tie_sigma_um * 1e-3 / pitch_mm;
  summary->group_sigma0.clear();
  for (const ResidualGroupStatistics& g : adjustment.groups) {
    if (g.sigma0 > 0)
      summary->group_sigma0[ObservationGroupName(g.group)] = g.sigma0;
  }
  summary->reprojection_rms_px = adjustment.tie_rms_px;
  run->stages.Time("adjust", false, a.start);
  run->stages.Record("adjust", run->adjust_hash);
  return true;
}

// evaluate: the report of `aat evaluate` with this adjustment as ISO; DSO
// under the project's a-priori calibration (DIR/report/).
void EvaluateStage(PipelineRun* run,
                   const RunAdjustment& a,
                   RunPipelineSummary* summary) {
  const Clock::time_point start = Clock::now();
  SetFaultStage("evaluate");
  const RunPipelineOptions& o = run->options;
  EvaluationRequest request;
  request.project_path = o.project_path;
  request.write_html = o.write_html;
  request.strict = o.strict;
  PrecomputedIso iso{&a.summary,
                     &a.result,
                     o.calibration,
                     o.control,
                     &a.config,
                     &a.options,
                     &a.initial_eos,
                     &run->dso_eos};
  std::ostringstream evaluation_log;
  const EvaluationHeadline headline = RunEvaluation(
      run->project, request, run->out + "/report", evaluation_log, &iso);
  run->log << evaluation_log.str();
  summary->report_json = headline.report_json;
  summary->report_html = headline.report_html;
  summary->geopackage = headline.geopackage;
  summary->num_check_points = headline.num_iso_check_points;
  summary->dso_icp_rms_m = headline.dso_icp_rms_m;
  // A block whose only datum is its control points has no ISO column.
  summary->has_iso = headline.iso_label.rfind("ISO", 0) == 0;
  if (summary->has_iso) {
    summary->iso_icp_rms_m = headline.iso_icp_rms_m;
    summary->iso_icp_predicted_rms_m = headline.iso_icp_predicted_rms_m;
  }
  summary->aat_label = headline.aat_label;
  summary->aat_icp_rms_m = headline.aat_icp_rms_m;
  summary->aat_icp_predicted_rms_m = headline.aat_icp_predicted_rms_m;
  run->stages.Record("evaluate", EvaluateHash(*run));
  run->stages.Time("evaluate", false, start);
}

// The tie points of the adjusted block with their active observations.
std::vector<ColmapExportPoint> ExportPoints(
    const Project& project,
    const std::vector<ImageMeasurement>& ties,
    const BundleAdjustmentSummary& summary,
    const BundleAdjustmentResult& result) {
  const std::set<std::pair<std::string, std::string>> rejected =
      summary.RejectedImageObservations();
  std::map<PointId, std::vector<ImageMeasurement>> observations;
  for (const ImageMeasurement& m : ties) {
    const std::string image = project.images.at(m.image_id - 1).name;
    if (rejected.count({image, TiePointLabel(m.point_id)})) continue;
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

// export: the COLMAP text model of the adjusted block (DIR/colmap/).
void ExportStage(PipelineRun* run,
                 const RunAdjustment& a,
                 RunPipelineSummary* summary) {
  const Clock::time_point start = Clock::now();
  SetFaultStage("export");
  const std::string colmap_dir = run->out + "/colmap";
  std::map<ImageId, ExteriorOrientation> eos;
  for (const AdjustedImage& image : a.result.images)
    eos[image.image_id] = image.eo;
  const std::vector<ColmapExportPoint> points =
      ExportPoints(run->project, run->ties, a.summary, a.result);
  WriteColmapTextModel(colmap_dir, run->project, a.result.cameras, eos, points);
  summary->colmap_dir = colmap_dir;
  run->log << "export: " << eos.size() << " images, " << points.size()
           << " points -> " << colmap_dir << std::endl;
  run->stages.Record("export", run->adjust_hash);
  run->stages.Time("export", false, start);
}

// DIR/summary.yaml, with the calibration against the simulator's truth when
// the project has one; --strict fails the run on a plausibility warning
// here, once every output is written.
void WriteRunSummary(const PipelineRun& run,
                     const RunAdjustment& a,
                     RunPipelineSummary* summary) {
  SetFaultStage("summary");
  const Project& project = run.project;
  std::optional<SystemCalibration> truth;
  const fs::path truth_path =
      fs::path(project.base_dir) / "truth" / "calibration.yaml";
  if (fs::exists(truth_path))
    truth = ReadCalibrationYaml(truth_path.string(), project);
  std::vector<std::pair<std::string, Eigen::Vector3d>> gnss_residuals;
  for (const AdjustedImage& image : a.result.images) {
    const auto prior = run.dso_eos.find(image.image_id);
    if (prior == run.dso_eos.end()) continue;
    gnss_residuals.emplace_back(
        project.images.at(image.image_id - 1).name,
        image.eo.center_in_mapping - prior->second.center_in_mapping);
  }
  summary->success = true;
  if (const auto failure = StrictPlausibilityFailure(summary->warnings);
      failure && run.options.strict) {
    summary->success = false;
    summary->message = *failure;
  }
  WriteFileAtomically(run.out + "/summary.yaml",
                      SummaryYaml(*summary, a.summary, truth, gnss_residuals));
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

RunPipelineSummary RunPipeline(const RunPipelineOptions& options,
                               std::ostream& log) {
  THROW_CHECK(options.Check());
  const Clock::time_point run_start = Clock::now();
  PipelineRun run(options, log);
  RunPipelineSummary summary;
  summary.num_images = static_cast<int>(run.project.images.size());
  TiePointStages(&run);
  InitialOrientationStage(&run);
  RetrackKeys retrack;
  const bool retrack_decided = KeyAdjustment(&run, &retrack);
  if (retrack_decided && AdjustmentStagesDone(run)) {
    SkipAdjustmentStages(&run, &summary);
  } else {
    const RunAdjustment adjustment = Adjust(&run, retrack, retrack_decided);
    if (FinishAdjustStage(&run, adjustment, &summary)) {
      EvaluateStage(&run, adjustment, &summary);
      ExportStage(&run, adjustment, &summary);
      WriteRunSummary(run, adjustment, &summary);
    }
  }
  summary.stages = run.stages.timings();
  summary.total_seconds = SecondsSince(run_start);
  return summary;
}

}  // namespace aat

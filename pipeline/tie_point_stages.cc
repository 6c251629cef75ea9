// SPDX-License-Identifier: BSD-3-Clause
// The tie-point stages of `aat run` and the initial orientation
// (pipeline/run_stages.h).
#include "core/atomic_file.h"
#include "core/fault_injection.h"
#include "core/input_hasher.h"
#include "core/timer.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/image_measurements_reader.h"
#include "io/project_io.h"
#include "matching/colmap_import.h"
#include "matching/database.h"
#include "matching/features.h"
#include "matching/pairs.h"
#include "matching/tracks.h"
#include "pipeline/adjustment_output.h"
#include "pipeline/prior_check.h"
#include "pipeline/run_stages.h"
#include "pipeline/stage_commands.h"
#include "pipeline/terrain_probe.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace aat {

namespace fs = std::filesystem;

std::string ReadFileOrEmpty(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string EoHash(const std::map<ImageId, ExteriorOrientation>& eos) {
  InputHasher h;
  for (const auto& [id, eo] : eos) {
    h.Add(static_cast<int64_t>(id));
    HashEo(&h, eo);
  }
  return h.Hex();
}

namespace {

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

// The input hash of the image-orientation stage.
std::string ImageOrientationHash(const PipelineRun& run,
                                 const std::string& matches_hash,
                                 const ImageOrientationOptions& o) {
  InputHasher h;
  h.Add(run.project_hash)
      .Add(matches_hash)
      .Add(EoHash(run.prior_eos))
      .Add(run.options.control)
      .Add(static_cast<int64_t>(run.colmap_route.use))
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
  return h.Hex();
}

// The input hash of the tracks stage.
std::string TracksHash(const PipelineRun& run,
                       const std::string& matches_hash,
                       const TriangulationOptions& triangulation) {
  const RunPipelineOptions& o = run.options;
  InputHasher h;
  h.Add(run.project_hash)
      .Add(matches_hash)
      .Add(EoHash(run.prior_eos))
      .Add(static_cast<int64_t>(o.tracks.conflict_policy))
      .Add(static_cast<int64_t>(o.tracks.min_track_length))
      .Add(triangulation.max_reprojection_error_px)
      .Add(o.triangulation.min_intersection_angle_deg)
      .Add(static_cast<int64_t>(o.completion.enabled))
      .Add(o.completion.min_search_radius_px)
      .Add(o.completion.max_search_radius_px)
      .Add(o.completion.residual_factor)
      .Add(o.completion.max_descriptor_angle_rad)
      .Add(o.completion.max_ratio)
      .Add(static_cast<int64_t>(o.completion.merge_tracks))
      .Add(o.completion.min_triangulated_share);
  const AreaMatchingOptions& area = o.completion.area;
  h.Add(static_cast<int64_t>(area.enabled))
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
  return h.Hex();
}

// image-orientation: the initial orientation from the images where the
// priors are missing or consumer grade (pipeline/initial_orientation.h); it
// replaces the direct georeferencing as the triangulation's and the
// adjustment's initial EO.
void ImageOrientationStage(PipelineRun* run,
                           const std::string& matches_hash,
                           const Database& db) {
  // Its bundle adjustments on the run's threads.
  ImageOrientationOptions options = run->options.image_orientation;
  options.num_threads = run->colmap_route.mapper.num_threads;
  const std::string hash = ImageOrientationHash(*run, matches_hash, options);
  const std::string state_file = run->paths.dir + "/image_orientation.txt";
  auto use_model_terrain = [run](double model_terrain_m) {
    run->oriented_from_images = true;
    if (!std::isfinite(run->options.terrain_height_m)) {
      run->log << "orientation: terrain height "
               << FormatFixed(model_terrain_m, 1)
               << " m (median of the model points; was "
               << FormatFixed(run->terrain_height_m, 1) << " m)" << std::endl;
      run->terrain_height_m = model_terrain_m;
    }
  };
  run->stages.RunOrSkip(
      "image-orientation",
      hash,
      {state_file},
      [&] {
        const double model_terrain_m = OrientFromImages(db,
                                                        run->control_points,
                                                        options,
                                                        &run->project,
                                                        &run->prior_eos,
                                                        run->log,
                                                        run->colmap_route)
                                           .terrain_height_m;
        WriteFileAtomically(state_file,
                            FormatImageOrientationState(
                                run->project, run->prior_eos, model_terrain_m));
        use_model_terrain(model_terrain_m);
      },
      [&] {
        use_model_terrain(ApplyImageOrientationState(
            state_file, &run->project, &run->prior_eos));
      });
}

// tracks (after image-orientation where the run orients from the images):
// the tie points of the verified matches in `db`, then read as the
// adjustment's.
void TracksStages(PipelineRun* run,
                  const std::string& matches_hash,
                  const Database& db) {
  const RunPipelineOptions& o = run->options;
  const bool from_images =
      UsesImageOrientation(o.initial_orientation, run->project, run->prior_eos);
  if (from_images) ImageOrientationStage(run, matches_hash, db);
  const TriangulationOptions triangulation =
      from_images ? o.triangulation
                  : TriangulationForPriors(run->project,
                                           run->prior_eos,
                                           run->terrain_height_m,
                                           run->matching,
                                           o.triangulation);
  const WorkspacePaths& paths = run->paths;
  run->stages.RunOrSkip("tracks",
                        TracksHash(*run, matches_hash, triangulation),
                        {paths.tiepoints_image},
                        [&] {
                          run->log << BuildTiePoints(run->project,
                                                     run->prior_eos,
                                                     db,
                                                     o.tracks,
                                                     triangulation,
                                                     o.completion,
                                                     paths)
                                   << std::endl;
                        });
  run->ties =
      ReadTieMeasurements(paths.tiepoints_image, run->project, &run->tie_names);
  if (run->ties.empty()) {
    throw std::runtime_error(
        paths.tiepoints_image +
        ": no tie points (no verified matches survived the tracks stage); "
        "the block cannot be triangulated (see " +
        paths.tiepoints_json + ")");
  }
  run->ties_hash =
      InputHasher().Add(ReadFileOrEmpty(paths.tiepoints_image)).Hex();
  run->project.tie_measurements = run->ties;
}

// import: the verified matches of a COLMAP database (matching/
// colmap_import.h), in a database of their own so that they never mix with
// aat's; then tracks.
void ImportStages(PipelineRun* run) {
  const WorkspacePaths& paths = run->paths;
  const std::string& colmap_database = run->options.colmap_database;
  const std::string import_hash = InputHasher()
                                      .Add(run->project_hash)
                                      .Add(FileContentHash(colmap_database))
                                      .Hex();
  run->stages.RunOrSkip("import", import_hash, {paths.colmap_import}, [&] {
    const ColmapImportReport report = ImportColmapDatabase(
        colmap_database, run->project, paths.colmap_import);
    run->log << "import: " << colmap_database << ": " << report.BriefReport()
             << std::endl;
    if (report.num_pairs == 0) {
      throw std::runtime_error(colmap_database +
                               ": no verified matches between images of "
                               "the project");
    }
  });
  run->tracks_database = paths.colmap_import;
  TracksStages(run, import_hash, Database(paths.colmap_import));
}

// match: every pair of pairs.txt (skipping unchanged ones). Returns the
// number of pairs matched.
int MatchPairs(const PipelineRun& run, Database* db) {
  const MatchStageReport report =
      MatchWorkspacePairs(run.project,
                          run.paths,
                          run.prior_eos,
                          run.matching,
                          run.terrain_height_m,
                          run.options.terrain_range_m,
                          run.options.force,
                          db,
                          run.log);
  run.log << "match: " << report.BriefReport() << std::endl;
  return report.NumMatched();
}

// The terrain height the pairs and the guided matching need: given, the
// project's, else from probe pairs of the images (pipeline/terrain_probe.h;
// the stage `terrain`).
void TerrainStage(PipelineRun* run, const Database& db) {
  const Project& project = run->project;
  if (std::isfinite(run->options.terrain_height_m)) {
    run->log << "terrain: height " << FormatFixed(run->terrain_height_m, 1)
             << " m (--terrain-height)" << std::endl;
  } else if (KnownTerrainHeight(project)) {
    run->log << "terrain: height " << FormatFixed(run->terrain_height_m, 1)
             << " m ("
             << (project.ground_points.empty() ? "mean of the take-off heights"
                                               : "mean of the ground points")
             << ")" << std::endl;
  } else {
    const Clock::time_point start = Clock::now();
    SetFaultStage("terrain");
    const TerrainProbe probe =
        ProbeTerrainHeight(project, run->prior_eos, db, run->matching);
    run->log << "terrain: " << probe.BriefReport() << std::endl;
    if (probe.success) run->terrain_height_m = probe.height_m;
    run->stages.Time("terrain", false, start);
  }
}

// pairs: the image pairs of overlapping footprints (pairs.txt).
void PairsStage(PipelineRun* run) {
  const RunPipelineOptions& o = run->options;
  const Project& project = run->project;
  PairSelectionOptions pair_options = o.pairs;
  if (!o.min_overlap_share_given && HasConsumerGradePriors(project)) {
    pair_options.min_overlap_share = o.consumer_min_overlap_share;
    run->log << "pairs: consumer-grade attitudes: footprint overlap of at "
                "least "
             << FormatFixed(100.0 * pair_options.min_overlap_share, 0)
             << " % (--min-overlap to set it)" << std::endl;
  }
  InputHasher pairs_hash;
  pairs_hash.Add(run->project_hash)
      .Add(run->terrain_height_m)
      .Add(pair_options.min_overlap_share)
      .Add(static_cast<int64_t>(o.pairs.footprint_samples_per_edge))
      .Add(static_cast<int64_t>(o.pairs.exhaustive_without_priors));
  run->stages.RunOrSkip("pairs", pairs_hash.Hex(), {run->paths.pairs}, [&] {
    const PairSelectionReport report =
        SelectAndWritePairs(project,
                            ConstantTerrainHeight(run->terrain_height_m),
                            pair_options,
                            run->paths.pairs,
                            run->log);
    run->log << "pairs: " << report.BriefReport() << std::endl;
  });
}

// extract, terrain, pairs, match: aat's own verified matches of the
// project's images (workspace/database.db); then tracks.
void MatchingStages(PipelineRun* run) {
  SetFaultStage("extract");
  Database db(run->paths.database);
  ClaimWorkspaceDatabase(&db, run->project);
  Clock::time_point start = Clock::now();
  // Features of every image (skipping unchanged ones).
  const ExtractStageReport extraction = ExtractWorkspaceFeatures(
      run->project, run->options.extraction, run->options.force, &db, run->log);
  run->log << "extract: " << extraction.BriefReport() << std::endl;
  run->stages.Time("extract", extraction.num_extracted == 0, start);
  TerrainStage(run, db);
  PairsStage(run);
  start = Clock::now();
  SetFaultStage("match");
  // Gross heading errors of the priors (pipeline/prior_check.h), checked
  // on the pairs of a previous run and after matching; the pairs of
  // corrected images are matched again, until no image is corrected.
  CorrectPriorHeadings(db, &run->project, &run->prior_eos, run->log);
  int matched = MatchPairs(*run, &db);
  for (int round = 0;
       round < 3 &&
       CorrectPriorHeadings(db, &run->project, &run->prior_eos, run->log) > 0;
       ++round) {
    SetFaultStage("rematch");
    matched += MatchPairs(*run, &db);
  }
  run->stages.Time("match", matched == 0, start);
  run->tracks_database = run->paths.database;
  TracksStages(run, MatchStateHash(run->project, run->paths, db), db);
}

}  // namespace

void TiePointStages(PipelineRun* run) {
  if (!run->options.colmap_database.empty()) {
    ImportStages(run);
  } else if (!run->project.images_dir.empty()) {
    MatchingStages(run);
  } else {
    if (run->project.tie_measurements.empty()) {
      throw std::runtime_error(run->options.project_path +
                               ": the project names neither an images folder "
                               "nor tie points");
    }
    run->ties = run->project.tie_measurements;
    run->ties_hash = "project";
    run->log << "run: no images folder; " << run->ties.size()
             << " tie measurements of the project" << std::endl;
  }
}

void InitialOrientationStage(PipelineRun* run) {
  const std::string table = run->out + "/initial/orientation.csv";
  const std::string orientation_hash =
      InputHasher().Add(run->project_hash).Add(EoHash(run->prior_eos)).Hex();
  run->stages.RunOrSkip("orientation", orientation_hash, {table}, [&] {
    std::vector<OrientationRow> rows;
    for (const auto& [id, eo] : run->prior_eos) {
      OrientationRow row;
      row.image_id = id;
      row.eo = eo;
      rows.push_back(row);
    }
    fs::create_directories(run->out + "/initial");
    WriteOrientationTable(table, run->project, rows);
    run->log << "orientation: " << rows.size() << " of "
             << run->project.images.size() << " images "
             << (run->oriented_from_images ? "from the images (datum above)"
                                           : "by direct georeferencing")
             << std::endl;
  });
}

}  // namespace aat

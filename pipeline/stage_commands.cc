// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/stage_commands.h"

#include "core/atomic_file.h"
#include "core/sensor_orientation.h"
#include "core/units.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/project_io.h"
#include "matching/colmap_import.h"
#include "matching/database.h"
#include "matching/workspace.h"

#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

namespace aat {

MatchingOptions WithPriorSigmas(MatchingOptions options,
                                const Project& project,
                                double boresight_sigma_deg) {
  options.prior_position_sigma_m = project.stochastic.gnss_sigma_m.maxCoeff();
  const double sa = project.stochastic.imu_sigma_rad.maxCoeff();
  const double sb = DegToRad(boresight_sigma_deg);
  options.prior_attitude_sigma_rad = std::sqrt(sa * sa + sb * sb);
  return options;
}

PairSelectionReport SelectAndWritePairs(const Project& project,
                                        const TerrainHeight& terrain,
                                        const PairSelectionOptions& options,
                                        const std::string& pairs_path,
                                        std::ostream& log) {
  PairSelectionReport report;
  const std::vector<ImagePair> pairs =
      SelectPairsForProject(project, terrain, options, &report);
  for (const std::string& w : report.warnings) {
    log << "pairs: warning: " << w << std::endl;
  }
  std::vector<std::pair<std::string, std::string>> names;
  names.reserve(pairs.size());
  for (const ImagePair& p : pairs) {
    names.emplace_back(project.images[p.image_id1 - 1].name,
                       project.images[p.image_id2 - 1].name);
  }
  WritePairsFile(pairs_path, names);
  return report;
}

double StageTerrainHeight(const Project& project, double given_m) {
  if (std::isfinite(given_m)) return given_m;
  const std::optional<double> known = KnownTerrainHeight(project);
  if (!known) {
    throw std::runtime_error(
        "the project knows no terrain height (no ground points, no take-off "
        "height): give --terrain-height");
  }
  return *known;
}

void RunExtract(const ExtractRequest& request,
                std::ostream& out,
                std::ostream& log) {
  if (!request.options.Check()) {
    throw std::runtime_error("invalid extract options");
  }
  const Project project = LoadProject(request.project_path);
  if (project.images_dir.empty()) {
    throw std::runtime_error(request.project_path +
                             ": the project names no images folder");
  }
  const FolderLock lock(request.workspace);
  const WorkspacePaths paths(request.workspace);
  Database db(paths.database);
  ClaimWorkspaceDatabase(&db, project);
  const ExtractStageReport report = ExtractWorkspaceFeatures(
      project, request.options, request.force, &db, log);
  out << "extract: " << report.BriefReport() << " -> " << paths.database
      << std::endl;
}

void RunPairs(const PairsRequest& request,
              std::ostream& out,
              std::ostream& log) {
  if (!request.options.Check()) {
    throw std::runtime_error("invalid pairs options");
  }
  const Project project = LoadProject(request.project_path);
  std::unique_ptr<TerrainHeight> terrain;
  if (!request.dem_path.empty()) {
    terrain = std::make_unique<DemTerrainHeight>(
        request.dem_path,
        project.frame && !project.frame->is_local() ? project.frame : nullptr);
  } else {
    terrain = std::make_unique<ConstantTerrainHeight>(
        StageTerrainHeight(project, request.terrain_height_m));
  }
  const FolderLock lock(request.workspace);
  const WorkspacePaths paths(request.workspace);
  const PairSelectionReport report =
      SelectAndWritePairs(project, *terrain, request.options, paths.pairs, log);
  out << "pairs: " << report.BriefReport() << " -> " << paths.pairs
      << std::endl;
}

void RunMatch(const MatchRequest& request,
              std::ostream& out,
              std::ostream& log) {
  const Project project = LoadProject(request.project_path);
  const MatchingOptions options =
      WithPriorSigmas(request.options, project, request.boresight_sigma_deg);
  if (!options.Check()) throw std::runtime_error("invalid match options");
  // Unguided matching uses no terrain.
  const double terrain_height_m =
      options.use_prior_guidance
          ? StageTerrainHeight(project, request.terrain_height_m)
          : 0.0;
  const FolderLock lock(request.workspace);
  const WorkspacePaths paths(request.workspace);
  Database db(paths.database);
  ClaimWorkspaceDatabase(&db, project);
  const MatchStageReport report =
      MatchWorkspacePairs(project,
                          paths,
                          PriorExteriorOrientations(project),
                          options,
                          terrain_height_m,
                          request.terrain_range_m,
                          request.force,
                          &db,
                          log);
  out << "match: " << report.BriefReport() << " -> " << paths.database
      << std::endl;
}

void RunTracks(const TracksRequest& request,
               std::ostream& out,
               std::ostream& /*log*/) {
  if (!request.tracks.Check() || !request.triangulation.Check() ||
      !request.completion.Check()) {
    throw std::runtime_error("invalid tracks options");
  }
  const Project project = LoadProject(request.project_path);
  const FolderLock lock(request.workspace);
  const WorkspacePaths paths(request.workspace);
  std::string database_path = paths.database;
  if (!request.colmap_database.empty()) {
    database_path = paths.colmap_import;
    out << "import: " << request.colmap_database << ": "
        << ImportColmapDatabase(request.colmap_database, project, database_path)
               .BriefReport()
        << std::endl;
  }
  Database db(database_path);
  out << BuildTiePoints(project,
                        PriorExteriorOrientations(project),
                        db,
                        request.tracks,
                        request.triangulation,
                        request.completion,
                        paths)
      << " -> " << paths.tiepoints_json << std::endl;
}

void RunGeoref(const GeorefRequest& request, std::ostream& out) {
  const Project project = LoadProject(request.project_path);
  const SystemCalibration calibration =
      request.calibration_path.empty()
          ? project.calibration
          : ReadCalibrationYaml(request.calibration_path, project);
  for (const Image& image : project.images) {
    if (!image.gnss_imu.has_position || !image.gnss_imu.has_attitude) {
      throw std::runtime_error("image " + image.name +
                               " has no GNSS position or no attitude: "
                               "direct georeferencing needs both");
    }
  }
  const OrientedBlock block = DirectSensorOrientation(project, calibration);
  std::vector<OrientationRow> rows;
  for (const Image& image : project.images) {
    OrientationRow row;
    row.image_id = image.image_id;
    row.eo = block.eos.at(image.image_id);
    rows.push_back(row);
  }
  // Everything is computed before the output folder is touched.
  std::filesystem::create_directories(request.out_dir);
  const std::string table = request.out_dir + "/orientation.csv";
  WriteOrientationTable(table, project, rows);
  WriteCalibrationYaml(
      request.out_dir + "/calibration.yaml", project, calibration);
  out << "georef: " << rows.size() << " images -> " << table << std::endl;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The GNSS/IMU priors of a project given to COLMAP 3.8 (issue 7 benchmark):
//   - prior_tx/ty/tz of COLMAP's database (table images, by name): the
//     projection centres of the direct georeferencing with the project's
//     a-priori calibration (matching/pairs.h PriorExteriorOrientations: the
//     GNSS antenna positions with the lever arm applied under the observed
//     attitude), mapping frame (ENU, m). spatial_matcher uses them with
//     --SpatialMatching.is_gps 0;
//   - the same positions as model_aligner's reference file
//     ("NAME X Y Z" per line, --ref_is_gps 0), so that COLMAP's model ends
//     in the project's mapping frame;
//   - the spatial matcher's radius: the largest distance between the prior
//     centres of a pair that aat's footprint selection picks (matching/
//     pairs.h, same options and terrain height as `aat run`'s defaults), so
//     that COLMAP is offered at least the pairs aat matches.
//
//   - the project's camera (certificate) as COLMAP's OPENCV camera
//     (io/colmap_model.h ToColmapCamera), for feature_extractor's
//     --ImageReader.camera_params, so that COLMAP starts from the same
//     interior orientation as aat.
//
//   aat_colmap_priors PROJECT.yaml [--database DB] [--ref-images FILE]
//
// Prints "key value" lines: camera_model, camera_params (comma-separated),
// num_pairs (aat's selection), max_pair_distance_m, and with --database
// images_with_prior.
#include "core/logging.h"
#include "io/colmap_model.h"
#include "io/project_io.h"
#include "matching/pairs.h"

#include <sqlite3.h>

#include <algorithm>
#include <exception>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <locale>
#include <map>
#include <stdexcept>
#include <string>

namespace aat {
namespace {

// Writes the prior centres into COLMAP's database (by image name) and the
// reference file; returns the number of database rows updated.
int WritePriors(const Project& project,
                const std::map<ImageId, ExteriorOrientation>& eos,
                const std::string& database_path,
                const std::string& ref_path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(
          database_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) !=
      SQLITE_OK) {
    sqlite3_close(db);
    throw std::runtime_error(database_path + ": cannot open database");
  }
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db,
                         "UPDATE images SET prior_tx = ?, prior_ty = ?, "
                         "prior_tz = ? WHERE name = ?;",
                         -1,
                         &statement,
                         nullptr) != SQLITE_OK) {
    const std::string message = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw std::runtime_error(database_path + ": " + message);
  }
  std::ofstream ref(ref_path);
  if (!ref) throw std::runtime_error(ref_path + ": cannot write");
  ref.imbue(std::locale::classic());
  ref << std::fixed << std::setprecision(4);
  int updated = 0;
  sqlite3_exec(db, "BEGIN;", nullptr, nullptr, nullptr);
  for (const Image& image : project.images) {
    const auto eo = eos.find(image.image_id);
    if (eo == eos.end()) continue;
    const Eigen::Vector3d& c = eo->second.center_in_mapping;
    sqlite3_reset(statement);
    for (int k = 0; k < 3; ++k) sqlite3_bind_double(statement, k + 1, c[k]);
    sqlite3_bind_text(statement, 4, image.name.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(statement) != SQLITE_DONE) {
      throw std::runtime_error(database_path + ": " + sqlite3_errmsg(db));
    }
    updated += sqlite3_changes(db);
    ref << image.name << " " << c.x() << " " << c.y() << " " << c.z() << "\n";
  }
  sqlite3_exec(db, "COMMIT;", nullptr, nullptr, nullptr);
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return updated;
}

int Run(const std::string& project_path,
        const std::string& database_path,
        const std::string& ref_path) {
  const Project project = LoadProject(project_path);
  const std::map<ImageId, ExteriorOrientation> eos =
      PriorExteriorOrientations(project);
  THROW_CHECK(!project.cameras.empty());
  const ColmapCamera camera = ToColmapCamera(project.cameras.begin()->second);
  std::cout << std::setprecision(12) << "camera_model " << camera.model
            << "\ncamera_params ";
  for (size_t i = 0; i < camera.params.size(); ++i) {
    std::cout << (i > 0 ? "," : "") << camera.params[i];
  }
  std::cout << "\n";
  int updated = -1;
  if (!database_path.empty()) {
    updated = WritePriors(project, eos, database_path, ref_path);
  }

  // aat run's default terrain height: the mean of the ground points.
  double terrain_height_m = 0.0;
  for (const GroundPoint& p : project.ground_points) {
    terrain_height_m +=
        p.position_in_mapping.z() / project.ground_points.size();
  }
  const ConstantTerrainHeight terrain(terrain_height_m);
  const std::vector<ImagePair> pairs =
      SelectPairsForProject(project, terrain, PairSelectionOptions(), nullptr);
  double max_distance_m = 0.0;
  for (const ImagePair& pair : pairs) {
    const auto a = eos.find(pair.image_id1), b = eos.find(pair.image_id2);
    if (a == eos.end() || b == eos.end()) continue;
    // spatial_matcher's default ignore_z: the horizontal distance.
    max_distance_m =
        std::max(max_distance_m,
                 (a->second.center_in_mapping - b->second.center_in_mapping)
                     .head<2>()
                     .norm());
  }
  std::cout << "num_pairs " << pairs.size() << "\n"
            << "max_pair_distance_m " << max_distance_m << std::endl;
  if (updated < 0) return 0;
  std::cout << "images_with_prior " << updated << std::endl;
  return updated > 0 ? 0 : 1;
}

}  // namespace
}  // namespace aat

int main(int argc, char** argv) {
  std::string database, ref;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--database") {
      database = argv[i + 1];
    } else if (flag == "--ref-images") {
      ref = argv[i + 1];
    } else {
      argc = 0;  // usage
    }
  }
  if (argc < 2 || argc % 2 != 0 || database.empty() != ref.empty()) {
    std::cerr << "usage: " << argv[0]
              << " PROJECT.yaml [--database DB --ref-images FILE]\n";
    return 2;
  }
  try {
    return aat::Run(argv[1], database, ref);
  } catch (const std::exception& e) {
    std::cerr << "aat_colmap_priors: " << e.what() << "\n";
    return 1;
  }
}

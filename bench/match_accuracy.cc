// SPDX-License-Identifier: BSD-3-Clause
// Accuracy of the verified matches of a COLMAP-schema database (an aat
// workspace's database.db or COLMAP's own) against the truth of a simulated
// project (issue 6): simulation/truth.h EvaluateMatchAccuracy. Images are
// identified by name; COLMAP's pixel-corner keypoints are converted by
// matching/database.h on reading.
//
//   aat_match_accuracy PROJECT.yaml DATABASE [--outlier-threshold PX]
//
// Prints the brief report, then one "key value" line per figure (for
// bench/vs_colmap.sh). The database is opened read-write (matching/
// database.h adds its aat_ bookkeeping tables, which COLMAP ignores).
#include "io/project_io.h"
#include "matching/database.h"
#include "simulation/truth.h"

#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: " << argv[0]
              << " PROJECT.yaml DATABASE [--outlier-threshold PX]\n";
    return 2;
  }
  try {
    aat::MatchAccuracyOptions options;
    for (int i = 3; i + 1 < argc; i += 2) {
      const std::string flag = argv[i];
      if (flag == "--outlier-threshold") {
        options.outlier_threshold_px = std::stod(argv[i + 1]);
      } else {
        std::cerr << "unknown option " << flag << "\n";
        return 2;
      }
    }
    const aat::Project project = aat::LoadProject(argv[1]);
    const aat::SimulationTruth truth = aat::LoadSimulationTruth(project);
    const aat::Database database(argv[2]);
    const aat::MatchAccuracyReport report =
        aat::EvaluateMatchAccuracy(database, project, truth, options);
    std::cout << report.BriefReport() << "\n";
    std::cout << "images " << report.num_images << "\n"
              << "verified_pairs " << report.num_verified_pairs << "\n"
              << "matches " << report.num_matches << "\n"
              << "inliers " << report.num_inliers << "\n"
              << "outliers " << report.num_outliers << "\n"
              << "outside " << report.num_outside << "\n"
              << "outlier_share " << report.OutlierShare() << "\n"
              << "rms_px " << report.rms_px << "\n"
              << "median_px " << report.median_px << "\n"
              << "matched_keypoints_per_image "
              << report.mean_matched_keypoints_per_image << "\n"
              << "keypoints_per_image " << report.mean_keypoints_per_image
              << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "aat_match_accuracy: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

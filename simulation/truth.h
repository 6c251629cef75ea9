// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The ground truth of a simulated project folder (simulation_writer.h) read
// back, and the checks against it that the matching tests and the
// benchmarks share (issues 6 and 7):
//   - the true pixel of a correspondence: a pixel of image 1 is cast as a
//     ray (true camera with the true distortion, true EO of
//     truth/orientation.csv) onto the true terrain (truth/terrain.tif placed
//     by truth/terrain.yaml) with the renderer's exact intersection
//     (renderer.h GroundPointOfPixel) and projected into image 2 with its true
//     EO. Because the images were rendered with exactly this camera, EO and
//     terrain, the result is the position a perfect matcher would report;
//   - the accuracy of the verified matches of a COLMAP-schema database
//     (ours or COLMAP's: matching/database.h converts COLMAP's pixel-corner
//     keypoints to our pixel-centre convention on reading), images found by
//     name;
//   - the project with its ground points at their true coordinates
//     (truth/points.csv), for check-point evaluations against the truth
//     instead of the survey (which carries survey noise).

#include "core/camera.h"
#include "core/scene.h"
#include "simulation/block_simulator.h"
#include "simulation/terrain.h"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace aat {

class Database;

struct SimulationTruth {
  // True cameras: the project's certificate plus the interior corrections of
  // truth/calibration.yaml.
  std::map<CameraId, Camera> cameras;
  // True EO of every image (truth/orientation.csv), by the project's ids.
  std::map<ImageId, ExteriorOrientation> eos;
  // The DEM the images were rendered on.
  Terrain terrain;
  // True mapping-frame coordinates of every point of truth/points.csv
  // (ground points and simulated tie points), by name.
  std::map<std::string, Eigen::Vector3d> points_in_mapping;

  const Camera& CameraOf(const Project& project, ImageId image_id) const;
};

// Reads project.base_dir/truth/ of a simulated project. Throws InputError
// (or std::runtime_error naming the path) when a truth file is missing or
// names an image or camera the project does not have.
SimulationTruth LoadSimulationTruth(const Project& project);

// The tie measurements of `project`'s images straight from a simulated block
// (observed image coordinates, mm; tie point id = its index among the
// block's points + 1), without writing and reading tie_measurements.csv.
std::vector<ImageMeasurement> SimulatedTieMeasurements(
    const SimulatedBlock& block, const Project& project);

// True pixel (col, row; centre of the top-left pixel at (0, 0)) in image
// `image_id2` of pixel `col_row1` of image `image_id1` (see above).
// std::nullopt when the ray misses the terrain, the point lies behind camera
// 2 or outside image 2 (beyond the pixel edges).
std::optional<Eigen::Vector2d> TruePixelInImage(
    const Project& project,
    const SimulationTruth& truth,
    ImageId image_id1,
    ImageId image_id2,
    const Eigen::Vector2d& col_row1);

// Accuracy of matches against the truth.
struct MatchAccuracyOptions {
  // A match whose second keypoint is further than this from the true pixel
  // is an outlier, px (> 0).
  double outlier_threshold_px = 2.0;

  bool Check() const;
};

struct MatchAccuracyReport {
  int num_images = 0;          // images of the database found in the project
  int num_verified_pairs = 0;  // pairs with verified matches
  int64_t num_matches = 0;     // verified matches
  int64_t num_inliers = 0;     // within outlier_threshold_px of the truth
  int64_t num_outliers = 0;    // further, or no true pixel in image 2
  int64_t num_outside = 0;     // of which: the true point is not in image 2
  // RMS of |matched - true| over the inliers, px (0 without inliers).
  double rms_px = 0.0;
  // Median of |matched - true| over all matches with a true pixel, px.
  double median_px = 0.0;
  // Mean number of keypoints per image with at least one verified match
  // ("tie points per image" of the matching stage).
  double mean_matched_keypoints_per_image = 0.0;
  // Mean number of keypoints per image stored in the database.
  double mean_keypoints_per_image = 0.0;
  double OutlierShare() const {
    return num_matches > 0 ? static_cast<double>(num_outliers) / num_matches
                           : 0.0;
  }
  std::string BriefReport() const;
};

// The verified matches (two_view_geometries) of `database` against the
// truth. Images of the database are identified with the project's by name;
// database images the project does not know are ignored.
MatchAccuracyReport EvaluateMatchAccuracy(const Database& database,
                                          const Project& project,
                                          const SimulationTruth& truth,
                                          const MatchAccuracyOptions& options);

// The tie measurements `measurements` (image mm of `project`'s cameras)
// against the truth: the measurement of each tie point in its first image
// (the lowest image id) is its reference; its true pixel in each of the
// point's other images (TruePixelInImage) is compared with the measured
// pixel there. num_matches counts these (reference, other) measurements,
// num_verified_pairs the image pairs they span; num_images the images
// measured; the keypoint means are 0.
MatchAccuracyReport EvaluateTieMeasurementAccuracy(
    const Project& project,
    const SimulationTruth& truth,
    const std::vector<ImageMeasurement>& measurements,
    const MatchAccuracyOptions& options);

// `project` with every ground point that truth/points.csv lists moved to its
// true mapping-frame (and CRS) coordinates.
Project WithTrueGroundPoints(const Project& project,
                             const SimulationTruth& truth);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Writes a simulated block (simulation/block_simulator.h) as project folders
// that the readers of io/ load unchanged (docs/project-file.md), each with
// its ground truth in truth/.
//
// A project folder holds (docs/project-file.md, "Simulated projects"):
//   project.yaml            crs, angle_unit, explicit origin, camera
//                           certificate, lever arm, stochastic model
//   gnss_imu.csv            observed antenna positions (project CRS) and IMU
//                           roll/pitch/yaw with a strip column
//   ground_points.csv       surveyed GCPs/ICPs with their role
//   image_measurements.csv  pixel measurements of the ground points
//   tie_measurements.csv    pixel measurements of the tie points (only when
//                           the block has simulated tie points)
//   images/                 rendered images (SimulatedImageOptions)
//   truth/orientation.csv   true EO (orientation-table columns)
//   truth/calibration.yaml  true system calibration (calibration YAML)
//   truth/gnss_imu.csv      true antenna positions, IMU angles, velocities
//   truth/points.csv        true coordinates of every GCP, ICP, tie point
//   truth/image_points.csv  true (noise-free) image coordinates
//   truth/terrain.tif       the DEM of a block simulated on one
//   truth/terrain.yaml      (SimulationOptions::terrain): 32-bit float
//                           heights, m, north-up, and its placement
// Numbers are written with fixed decimals in the classic locale, so the same
// block gives the same bytes. Every file is written under a temporary name
// and renamed (core/atomic_file.h).

#include "core/scene.h"
#include "simulation/block_simulator.h"
#include "simulation/renderer.h"
#include "simulation/texture.h"

#include <string>
#include <vector>

namespace aat {

// Which ground points of a project are check points (ICPs).
enum class CheckPointRule {
  // All ground points are control points (calibration projects).
  NONE,
  // The ground point nearest the field's south-west corner and the one
  // nearest its north-east corner stay control points (a named few for the
  // datum of an integrated adjustment); all others are check points: 51 - 2
  // = 49 ICPs for the Fredrikstad field, the seed's number.
  ALL_BUT_DIAGONAL_CORNERS,
  // Grid points (GroundPointOptions) alternate like a checkerboard: the
  // point in grid row r, column c is a check point when r + c is odd; the
  // extra points are control points.
  CHECKERBOARD,
};

// One project folder written from a block.
struct SimulatedProjectSpec {
  // Folder name below the output folder; letters, digits, '_' and '-'.
  std::string name;
  // One line for README.md and the project.yaml header.
  std::string description;
  // Flights (indices into SimulationOptions::flights) whose images the
  // project holds; non-empty, distinct.
  std::vector<int> flight_indices;
  CheckPointRule check_points = CheckPointRule::NONE;

  bool Check(int num_flights) const;
};

// Rendered images of the projects (rendered presets). Every exposure of a
// project is rendered (simulation/renderer.h) with the TRUE camera
// (certificate + true interior corrections, distortion included) at its true
// EO onto SimulationOptions::terrain (required) draped with the texture, and
// written as JPEG to images/<image name> (so image names should carry
// SimulationOptions::image_name_suffix = ".jpg"); project.yaml then names
// `images: images`. The render noise seed of image i is derived from the
// block's seed and the image id, so the same seed gives the same bytes.
struct SimulatedImageOptions {
  bool enabled = false;
  // JPEG quality of the written files, [1, 100].
  int jpeg_quality = 92;
  // Ground texture; centred at the mapping frame's origin by default.
  DefaultTextureOptions texture;
  // Renderer controls (noise_sigma in grey levels, supersampling, threads).
  // render.jpeg_quality must be 0 (the file is encoded once) and render.seed
  // is replaced per image.
  RenderOptions render;

  bool Check() const;
};

// Role of every ground point of the block (in block order) under a rule.
std::vector<GroundPointRole> GroundPointRoles(const SimulatedBlock& block,
                                              CheckPointRule rule);

// What writing the images cost (for the CLI and the benchmark figures).
struct SimulatedImagesSummary {
  int num_images = 0;
  double megapixels = 0.0;
  double render_seconds = 0.0;  // wall-clock time of RenderImage, s
  double write_seconds = 0.0;   // wall-clock time of JPEG encoding + writing
};

// Writes one project folder `dir` (created). Throws std::runtime_error
// naming the path when a file cannot be written. `summary` (optional)
// accumulates the image rendering figures.
void WriteSimulatedProject(const SimulatedBlock& block,
                           const SimulatedProjectSpec& spec,
                           const std::string& dir,
                           const SimulatedImageOptions& images = {},
                           SimulatedImagesSummary* summary = nullptr);

// Writes every project of `specs` to out_dir/<name>/ and out_dir/README.md
// (the list of projects, the seed and the preset's description).
void WriteSimulation(const SimulatedBlock& block,
                     const std::string& description,
                     const std::vector<SimulatedProjectSpec>& specs,
                     const std::string& out_dir,
                     const SimulatedImageOptions& images = {},
                     SimulatedImagesSummary* summary = nullptr);

}  // namespace aat

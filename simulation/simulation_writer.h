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
//   tie_measurements.csv    pixel measurements of the tie points
//   truth/orientation.csv   true EO (orientation-table columns)
//   truth/calibration.yaml  true system calibration (calibration YAML)
//   truth/gnss_imu.csv      true antenna positions, IMU angles, velocities
//   truth/points.csv        true coordinates of every GCP, ICP, tie point
//   truth/image_points.csv  true (noise-free) image coordinates
// Numbers are written with fixed decimals in the classic locale, so the same
// block gives the same bytes. Every file is written under a temporary name
// and renamed.

#include <string>
#include <vector>

#include "core/scene.h"
#include "simulation/block_simulator.h"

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

// Role of every ground point of the block (in block order) under a rule.
std::vector<GroundPointRole> GroundPointRoles(const SimulatedBlock& block,
                                              CheckPointRule rule);

// Writes one project folder `dir` (created). Throws std::runtime_error
// naming the path when a file cannot be written.
void WriteSimulatedProject(const SimulatedBlock& block,
                           const SimulatedProjectSpec& spec,
                           const std::string& dir);

// Writes every project of `specs` to out_dir/<name>/ and out_dir/README.md
// (the list of projects, the seed and the preset's description).
void WriteSimulation(const SimulatedBlock& block,
                     const std::string& description,
                     const std::vector<SimulatedProjectSpec>& specs,
                     const std::string& out_dir);

}  // namespace aat

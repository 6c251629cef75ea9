// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Ground points of a project (docs/project-file.md): the ground points CSV
// (`ground_points`: id, X, Y, Z or lat, lon, h, optional sigma_xy, sigma_z,
// role) or ODM's gcp_list.txt (`gcp_list`, io/gcp_list.h), whose lines are
// image measurements as well. Readers LoadProject (io/project_reader.cc)
// composes.

#include "core/geodesy.h"
#include "core/scene.h"
#include "io/csv_position.h"

#include <string>
#include <vector>

namespace aat {

// Appends one GroundPoint per row to project->ground_points (ids 1, 2, ...
// in file order; sigmas default to the project's stochastic model) and its
// position, still in the CRS, to `positions`. `crs` is the project CRS,
// null for `local`. Throws InputError naming file, line and column.
void ReadGroundPointsCsv(const std::string& path,
                         const CrsTransformer* crs,
                         Project* project,
                         std::vector<PendingPosition>* positions);

// Reads a gcp_list.txt: a ground point per distinct name (unnamed points:
// per distinct coordinates, named gcp<id>) appended as above, converted from
// the file's CRS into the project's, and each line's pixel appended to
// project->measurements; the images must already be in `project`. Throws
// InputError naming file, line and field.
void ReadGcpListFile(const std::string& gcp_list_path,
                     const CrsTransformer* crs,
                     Project* project,
                     std::vector<PendingPosition>* positions);

}  // namespace aat

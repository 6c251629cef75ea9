// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A project without a GNSS/IMU file (docs/project-file.md): its images,
// cameras, GNSS positions and attitudes read from the JPEGs' EXIF/XMP
// (io/exif_reader.h), positions (and attitudes) from ODM's geo.txt where
// one is named or lies beside the images (io/geo_file.h), and a
// consumer-grade stochastic model where the project gives none. One of the
// readers LoadProject (io/project_reader.cc) composes.

#include "core/scene.h"
#include "io/csv_position.h"
#include "io/project_yaml.h"

#include <string>
#include <vector>

namespace aat {

// ODM's project layout (project/images and project/geo.txt): sets
// `*geo_path` to a geo.txt in the image folder, else in its parent, when it
// is empty; notes (log) an OpenSfM/ODM image_groups.txt there, which is not
// used.
void FindGeoFileBesideImages(const Project& project, std::string* geo_path);

// Appends one Image per JPEG of project->images_dir (sorted by file name:
// ids 1, 2, ...) and its position, still in the CRS, to `positions`. Cameras
// come from the EXIF (one per distinct model, focal length, sensor and
// size) when the project has none, else the project's camera named like
// the EXIF model, else `settings.first_camera_id`. Logs once which tags
// each value came from. Throws InputError naming the image (or geo.txt) and
// the tag.
void ReadImagesFromExif(const ProjectYaml& settings,
                        Project* project,
                        std::vector<PendingPosition>* positions);

}  // namespace aat

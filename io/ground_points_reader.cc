// SPDX-License-Identifier: BSD-3-Clause
// Ground points of a project: the ground points CSV, or ODM's gcp_list.txt
// with its image measurements (docs/project-file.md).
#include "io/ground_points_reader.h"

#include "core/logging.h"
#include "io/csv.h"
#include "io/gcp_list.h"
#include "io/image_measurements_reader.h"

#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>

namespace aat {

void ReadGroundPointsCsv(const std::string& path,
                         const CrsTransformer* crs,
                         Project* project,
                         std::vector<PendingPosition>* positions) {
  const CsvTable csv = CsvTable::Read(
      path,
      {"id", "X", "Y", "Z", "lat", "lon", "h", "sigma_xy", "sigma_z", "role"});
  if (!csv.HasColumn("id")) csv.FailHeader("id", "required column is missing");
  const bool geodetic = CsvPositionForm(csv, true, crs);
  std::map<std::string, int> line_of_id;
  for (size_t row = 0; row < csv.NumRows(); ++row) {
    GroundPoint point;
    point.point_id = static_cast<PointId>(project->ground_points.size() + 1);
    point.name = csv.GetString(row, "id");
    const auto [it, inserted] = line_of_id.emplace(point.name, csv.LineOf(row));
    if (!inserted) {
      csv.Fail(row,
               "id",
               "duplicate point id '" + point.name + "' (first on line " +
                   std::to_string(it->second) + ")");
    }
    PendingPosition position;
    if (!ReadCsvPosition(csv, row, geodetic, crs, &position)) {
      csv.Fail(row, geodetic ? "lat" : "X", "empty, a value is required");
    }
    point.position_in_crs = position.in_crs;
    point.sigma_xy_m = csv.GetOptionalDouble(row, "sigma_xy")
                           .value_or(project->stochastic.gcp_sigma_xy_m);
    point.sigma_z_m = csv.GetOptionalDouble(row, "sigma_z")
                          .value_or(project->stochastic.gcp_sigma_z_m);
    if (!(point.sigma_xy_m > 0.0)) csv.Fail(row, "sigma_xy", "must be > 0");
    if (!(point.sigma_z_m > 0.0)) csv.Fail(row, "sigma_z", "must be > 0");
    const std::string role = csv.Field(row, "role");
    if (role.empty() || role == "control") {
      point.role = GroundPointRole::CONTROL;
    } else if (role == "check") {
      point.role = GroundPointRole::CHECK;
    } else {
      csv.Fail(
          row, "role", "unknown role '" + role + "' (known: control, check)");
    }
    project->ground_points.push_back(point);
    positions->push_back(position);
  }
}

void ReadGcpListFile(const std::string& gcp_list_path,
                     const CrsTransformer* crs,
                     Project* project,
                     std::vector<PendingPosition>* positions) {
  const GcpList list = ReadGcpList(gcp_list_path);
  const std::string& path = list.path;
  // The file's CRS may differ from the project's.
  std::unique_ptr<CrsTransformer> own;
  const bool local = MappingFrame::IsLocalCrs(list.crs);
  if (local != !crs) {
    ThrowInputError(path,
                    list.crs_line,
                    "crs",
                    "CRS '" + list.crs +
                        "' cannot be combined with the "
                        "project CRS '" +
                        project->crs + "'");
  }
  if (!local && list.crs != project->crs) {
    try {
      own = std::make_unique<CrsTransformer>(list.crs);
    } catch (const std::invalid_argument& e) {
      ThrowInputError(path, list.crs_line, "crs", e.what());
    }
  }
  // Point index and the coordinates as first written, by name (or, for
  // unnamed points, by coordinates).
  std::map<std::string, std::pair<size_t, Eigen::Vector3d>> point_of_key;
  std::set<std::pair<ImageId, PointId>> seen;
  for (const GcpListEntry& entry : list.entries) {
    const Image* image = project->FindImage(entry.image);
    if (image == nullptr) {
      ThrowInputError(
          path, entry.line, "image", "unknown image '" + entry.image + "'");
    }
    const std::string key =
        !entry.name.empty()
            ? "name:" + entry.name
            : "xyz:" + FormatDouble(entry.position_in_crs.x()) + "," +
                  FormatDouble(entry.position_in_crs.y()) + "," +
                  FormatDouble(entry.position_in_crs.z());
    auto it = point_of_key.find(key);
    if (it == point_of_key.end()) {
      GroundPoint point;
      point.point_id = static_cast<PointId>(project->ground_points.size() + 1);
      point.name = !entry.name.empty() ? entry.name
                                       : "gcp" + std::to_string(point.point_id);
      point.sigma_xy_m = project->stochastic.gcp_sigma_xy_m;
      point.sigma_z_m = project->stochastic.gcp_sigma_z_m;
      PendingPosition position;
      try {
        if (local) {
          position.in_crs = entry.position_in_crs;
        } else if (own) {
          position.lat_lon_h = own->GeodeticFromCrs(entry.position_in_crs);
          position.in_crs = crs->CrsFromGeodetic(position.lat_lon_h);
        } else {
          position.in_crs = entry.position_in_crs;
          position.lat_lon_h = crs->GeodeticFromCrs(position.in_crs);
        }
      } catch (const std::invalid_argument& e) {
        ThrowInputError(path, entry.line, "geo_x", e.what());
      }
      point.position_in_crs = position.in_crs;
      project->ground_points.push_back(point);
      positions->push_back(position);
      it = point_of_key
               .emplace(key,
                        std::make_pair(project->ground_points.size() - 1,
                                       entry.position_in_crs))
               .first;
    } else if (it->second.second != entry.position_in_crs) {
      ThrowInputError(path,
                      entry.line,
                      "geo_x",
                      "point '" + entry.name +
                          "' has other coordinates than on an earlier line");
    }
    const GroundPoint& point = project->ground_points[it->second.first];
    if (!seen.emplace(image->image_id, point.point_id).second) {
      ThrowInputError(path,
                      entry.line,
                      "image",
                      "point '" + point.name + "' measured twice in image '" +
                          image->name + "'");
    }
    project->measurements.push_back(MeasurementFromPixel(
        *project,
        *image,
        point.point_id,
        entry.col_row_px,
        std::nullopt,
        [&](const std::string& field, const std::string& what) {
          ThrowInputError(path, entry.line, field == "col" ? "px" : "py", what);
        }));
  }
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// Image measurements CSVs of a project: `image_measurements` of the ground
// points, `tie_points` (docs/project-file.md).
#include "io/image_measurements_reader.h"

#include "io/csv.h"

#include <map>
#include <utility>

namespace aat {

ImageMeasurement MeasurementFromPixel(const Project& project,
                                      const Image& image,
                                      PointId point_id,
                                      const Eigen::Vector2d& col_row,
                                      std::optional<double> sigma_px,
                                      const MeasurementFailFn& fail) {
  const Camera& camera = project.cameras.at(image.camera_id);
  if (col_row.x() < -0.5 || col_row.x() > camera.width_px - 0.5) {
    fail(
        "col",
        "outside the image (width " + std::to_string(camera.width_px) + " px)");
  }
  if (col_row.y() < -0.5 || col_row.y() > camera.height_px - 0.5) {
    fail("row",
         "outside the image (height " + std::to_string(camera.height_px) +
             " px)");
  }
  ImageMeasurement m;
  m.image_id = image.image_id;
  m.point_id = point_id;
  m.xy_mm = camera.ImageFromPixel(col_row);
  m.sigma_mm = sigma_px ? *sigma_px * camera.pixel_pitch_mm : 0.0;
  return m;
}

namespace {

// The rows of an image measurements CSV: ground points (`tie_names` null)
// or tie points, whose names are appended to `*tie_names` on their first
// appearance.
void ReadMeasurementRows(const std::string& path,
                         const Project& project,
                         std::vector<std::string>* tie_names,
                         std::vector<ImageMeasurement>* out) {
  const CsvTable csv =
      CsvTable::Read(path, {"image", "point", "col", "row", "sigma_px"});
  for (const char* name : {"image", "point", "col", "row"}) {
    if (!csv.HasColumn(name))
      csv.FailHeader(name, "required column is missing");
  }
  std::map<std::pair<ImageId, PointId>, int> line_of;
  std::map<std::string, PointId> tie_ids;
  for (size_t row = 0; row < csv.NumRows(); ++row) {
    const std::string image_name = csv.GetString(row, "image");
    const Image* image = project.FindImage(image_name);
    if (image == nullptr) {
      csv.Fail(row, "image", "unknown image '" + image_name + "'");
    }
    const std::string point_name = csv.GetString(row, "point");
    PointId point_id = kInvalidPointId;
    if (tie_names != nullptr) {
      if (point_name.empty()) csv.Fail(row, "point", "empty tie point name");
      const auto [it, inserted] = tie_ids.emplace(
          point_name, static_cast<PointId>(tie_names->size() + 1));
      if (inserted) tie_names->push_back(point_name);
      point_id = it->second;
    } else {
      const GroundPoint* point = project.FindGroundPoint(point_name);
      if (point == nullptr) {
        csv.Fail(row, "point", "unknown point '" + point_name + "'");
      }
      point_id = point->point_id;
    }
    const auto [it, inserted] = line_of.emplace(
        std::make_pair(image->image_id, point_id), csv.LineOf(row));
    if (!inserted) {
      csv.Fail(row,
               "point",
               "point '" + point_name + "' measured twice in image '" +
                   image_name + "' (first on line " +
                   std::to_string(it->second) + ")");
    }
    const Eigen::Vector2d col_row(csv.GetDouble(row, "col"),
                                  csv.GetDouble(row, "row"));
    const std::optional<double> sigma_px =
        csv.GetOptionalDouble(row, "sigma_px");
    if (sigma_px && !(*sigma_px > 0.0))
      csv.Fail(row, "sigma_px", "must be > 0");
    out->push_back(MeasurementFromPixel(
        project,
        *image,
        point_id,
        col_row,
        sigma_px,
        [&](const std::string& field, const std::string& what) {
          csv.Fail(row, field, what);
        }));
  }
}

}  // namespace

void ReadImageMeasurementsCsv(const std::string& path,
                              bool tie_points,
                              const Project& project,
                              std::vector<ImageMeasurement>* out) {
  std::vector<std::string> tie_names;
  ReadMeasurementRows(path, project, tie_points ? &tie_names : nullptr, out);
}

std::vector<ImageMeasurement> ReadTieMeasurements(
    const std::string& path,
    const Project& project,
    std::vector<std::string>* names) {
  std::vector<ImageMeasurement> measurements;
  ReadMeasurementRows(path, project, names, &measurements);
  return measurements;
}

}  // namespace aat

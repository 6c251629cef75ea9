// SPDX-License-Identifier: BSD-3-Clause
#include "io/tie_measurements_io.h"

#include "io/csv.h"

#include <optional>

namespace aat {

std::vector<ImageMeasurement> ReadTieMeasurements(
    const std::string& path,
    const Project& project,
    std::vector<std::string>* names) {
  const CsvTable table =
      CsvTable::Read(path, {"image", "point", "col", "row", "sigma_px"});
  std::map<std::string, PointId> ids;
  std::vector<ImageMeasurement> measurements;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    const std::string image_name = table.GetString(r, "image");
    const Image* image = project.FindImage(image_name);
    if (image == nullptr) table.Fail(r, "image", "unknown image " + image_name);
    const std::string point = table.GetString(r, "point");
    auto it = ids.find(point);
    if (it == ids.end()) {
      it = ids.emplace(point, static_cast<PointId>(names->size() + 1)).first;
      names->push_back(point);
    }
    const Camera& camera = project.CameraOf(*image);
    ImageMeasurement m;
    m.image_id = image->image_id;
    m.point_id = it->second;
    m.xy_mm = camera.ImageFromPixel(
        Eigen::Vector2d(table.GetDouble(r, "col"), table.GetDouble(r, "row")));
    const std::optional<double> sigma_px =
        table.GetOptionalDouble(r, "sigma_px");
    if (sigma_px) m.sigma_mm = *sigma_px * camera.pixel_pitch_mm;
    measurements.push_back(m);
  }
  return measurements;
}

std::map<std::string, TracksStagePoint> ReadTiePointObjectCsv(
    const std::string& path) {
  const CsvTable table = CsvTable::Read(
      path, {"point", "X_m", "Y_m", "Z_m", "rays", "max_angle_deg", "rms_px"});
  std::map<std::string, TracksStagePoint> points;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    TracksStagePoint p;
    p.position_in_mapping = Eigen::Vector3d(table.GetDouble(r, "X_m"),
                                            table.GetDouble(r, "Y_m"),
                                            table.GetDouble(r, "Z_m"));
    p.rms_px = table.GetDouble(r, "rms_px");
    if (!points.emplace(table.GetString(r, "point"), p).second) {
      table.Fail(r, "point", "repeated point " + table.GetString(r, "point"));
    }
  }
  return points;
}

}  // namespace aat

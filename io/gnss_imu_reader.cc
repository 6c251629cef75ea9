// SPDX-License-Identifier: BSD-3-Clause
// The GNSS/IMU CSV of a project (docs/project-file.md, "GNSS/IMU CSV").
#include "io/gnss_imu_reader.h"

#include "core/logging.h"
#include "core/units.h"
#include "io/csv.h"

#include <filesystem>
#include <map>
#include <optional>

namespace aat {

namespace {

namespace fs = std::filesystem;

// A per-row sigma triple (all three or none), times `scale`.
std::optional<Eigen::Vector3d> OptionalSigmas(
    const CsvTable& csv,
    size_t row,
    const std::vector<const char*>& names,
    double scale) {
  int present = 0;
  for (const char* name : names) present += csv.IsEmpty(row, name) ? 0 : 1;
  if (present == 0) return std::nullopt;
  Eigen::Vector3d sigma;
  for (int i = 0; i < 3; ++i) {
    if (!csv.HasColumn(names[i])) {
      csv.FailHeader(names[i], "give all three sigma columns or none");
    }
    sigma[i] = csv.GetDouble(row, names[i]);
    if (!(sigma[i] > 0.0)) csv.Fail(row, names[i], "must be > 0");
  }
  return scale * sigma;
}

}  // namespace

void ReadGnssImuCsv(const std::string& path,
                    const CrsTransformer* crs,
                    CameraId default_camera_id,
                    Project* project,
                    std::vector<PendingPosition>* positions) {
  const CsvTable csv = CsvTable::Read(path,
                                      {"image",
                                       "time",
                                       "X",
                                       "Y",
                                       "Z",
                                       "lat",
                                       "lon",
                                       "h",
                                       "roll",
                                       "pitch",
                                       "yaw",
                                       "camera",
                                       "strip",
                                       "sigma_X",
                                       "sigma_Y",
                                       "sigma_Z",
                                       "sigma_roll",
                                       "sigma_pitch",
                                       "sigma_yaw"});
  for (const char* name : {"image", "time", "roll", "pitch", "yaw"}) {
    if (!csv.HasColumn(name))
      csv.FailHeader(name, "required column is missing");
  }
  const bool geodetic = CsvPositionForm(csv, true, crs);
  const bool has_strip = csv.HasColumn("strip");
  project->strip_options.from_column = has_strip;
  if (csv.NumRows() == 0) {
    ThrowInputError(csv.path(), csv.header_line(), "", "no images listed");
  }
  std::map<std::string, int> line_of_name;
  for (size_t row = 0; row < csv.NumRows(); ++row) {
    Image image;
    image.image_id = static_cast<ImageId>(project->images.size() + 1);
    image.name = csv.GetString(row, "image");
    const auto [it, inserted] =
        line_of_name.emplace(image.name, csv.LineOf(row));
    if (!inserted) {
      csv.Fail(row,
               "image",
               "duplicate image name '" + image.name + "' (first on line " +
                   std::to_string(it->second) + ")");
    }
    if (!project->images_dir.empty() &&
        !fs::is_regular_file(fs::path(project->images_dir) / image.name)) {
      csv.Fail(row,
               "image",
               "no such file in the image folder " + project->images_dir);
    }
    image.time_s = csv.GetDouble(row, "time");
    PendingPosition position;
    image.gnss_imu.has_position =
        ReadCsvPosition(csv, row, geodetic, crs, &position);
    image.gnss_imu.position_in_crs = position.in_crs;
    const char* const angles[3] = {"roll", "pitch", "yaw"};
    int empty = 0;
    for (const char* name : angles) empty += csv.IsEmpty(row, name) ? 1 : 0;
    if (empty < 3) {
      for (int i = 0; i < 3; ++i) {
        image.gnss_imu.roll_pitch_yaw_rad[i] =
            ToRadians(csv.GetDouble(row, angles[i]), project->angle_unit);
      }
      image.gnss_imu.has_attitude = true;
    }
    image.gnss_imu.position_sigma_m =
        OptionalSigmas(csv, row, {"sigma_X", "sigma_Y", "sigma_Z"}, 1.0);
    image.gnss_imu.attitude_sigma_rad =
        OptionalSigmas(csv,
                       row,
                       {"sigma_roll", "sigma_pitch", "sigma_yaw"},
                       RadiansPerUnit(project->angle_unit));
    if (csv.HasColumn("camera") && !csv.IsEmpty(row, "camera")) {
      const long long id = csv.GetInteger(row, "camera");
      if (id < 1 || project->cameras.count(static_cast<CameraId>(id)) == 0) {
        csv.Fail(row,
                 "camera",
                 "unknown camera id " + std::to_string(id) +
                     " (not in the project's cameras)");
      }
      image.camera_id = static_cast<CameraId>(id);
    } else {
      if (project->cameras.empty()) {
        csv.Fail(row, "camera", "the project defines no camera");
      }
      image.camera_id = default_camera_id;
    }
    if (has_strip) {
      const long long strip = csv.GetInteger(row, "strip");
      if (strip < 1 || strip > 1000000000) {
        csv.Fail(row, "strip", "must be an integer >= 1");
      }
      image.strip_id = static_cast<StripId>(strip);
    }
    project->images.push_back(image);
    positions->push_back(position);
  }
}

}  // namespace aat

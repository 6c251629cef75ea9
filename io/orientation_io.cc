// SPDX-License-Identifier: BSD-3-Clause
// Orientation table reader/writer (docs/project-file.md, "Orientation
// table").
#include "core/atomic_file.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "io/csv.h"
#include "io/project_io.h"

#include <map>
#include <stdexcept>

namespace aat {

namespace {

const std::vector<std::string> kOrientationColumns = {"image",
                                                      "X0",
                                                      "Y0",
                                                      "Z0",
                                                      "X0_m",
                                                      "Y0_m",
                                                      "Z0_m",
                                                      "omega",
                                                      "phi",
                                                      "kappa",
                                                      "sigma_X0",
                                                      "sigma_Y0",
                                                      "sigma_Z0",
                                                      "sigma_omega",
                                                      "sigma_phi",
                                                      "sigma_kappa"};

[[noreturn]] void ThrowWriteError(const std::string& path,
                                  const std::string& what) {
  throw std::runtime_error("cannot write " + path + ": " + what);
}

}  // namespace

void WriteOrientationTable(const std::string& path,
                           const Project& project,
                           const std::vector<OrientationRow>& rows) {
  THROW_CHECK(project.frame != nullptr);
  std::map<ImageId, const Image*> images;
  for (const Image& image : project.images) images[image.image_id] = &image;
  const AngleUnit unit = project.angle_unit;
  std::string text = "# aat orientation table; crs: " + project.crs +
                     "; angle_unit: " + AngleUnitName(unit) +
                     "; R(omega,phi,kappa) = Rx Ry Rz maps image to mapping "
                     "frame\n";
  for (size_t i = 0; i < kOrientationColumns.size(); ++i) {
    text += (i ? "," : "") + kOrientationColumns[i];
  }
  text += "\n";
  for (const OrientationRow& row : rows) {
    const auto it = images.find(row.image_id);
    THROW_CHECK_MSG(it != images.end(), "unknown image id " << row.image_id);
    Eigen::Vector3d in_crs;
    try {
      in_crs = project.frame->CrsFromMapping(row.eo.center_in_mapping);
    } catch (const std::invalid_argument& e) {
      ThrowWriteError(path, "image " + it->second->name + ": " + e.what());
    }
    const Eigen::Vector3d opk = OpkFromRotation(row.eo.mapping_from_camera);
    text += QuoteCsvField(it->second->name);
    for (int k = 0; k < 3; ++k) text += "," + FormatDouble(in_crs[k]);
    for (int k = 0; k < 3; ++k) {
      text += "," + FormatDouble(row.eo.center_in_mapping[k]);
    }
    for (int k = 0; k < 3; ++k) {
      text += "," + FormatDouble(FromRadians(opk[k], unit));
    }
    for (int k = 0; k < 6; ++k) {
      text += ",";
      if (row.sigma) {
        const double s = (*row.sigma)[k];
        text += FormatDouble(k < 3 ? s : FromRadians(s, unit));
      }
    }
    text += "\n";
  }
  WriteFileAtomically(path, text);
}

std::vector<OrientationRow> ReadOrientationTable(const std::string& path,
                                                 const Project& project) {
  const CsvTable csv = CsvTable::Read(path, kOrientationColumns);
  const bool has_mapping = csv.HasColumn("X0_m");
  for (const char* name : {"image", "omega", "phi", "kappa"}) {
    if (!csv.HasColumn(name))
      csv.FailHeader(name, "required column is missing");
  }
  for (const char* name : has_mapping
                              ? std::vector<const char*>{"X0_m", "Y0_m", "Z0_m"}
                              : std::vector<const char*>{"X0", "Y0", "Z0"}) {
    if (!csv.HasColumn(name))
      csv.FailHeader(name, "required column is missing");
  }
  if (!has_mapping) THROW_CHECK(project.frame != nullptr);
  const AngleUnit unit = project.angle_unit;
  static const char* kSigmas[6] = {"sigma_X0",
                                   "sigma_Y0",
                                   "sigma_Z0",
                                   "sigma_omega",
                                   "sigma_phi",
                                   "sigma_kappa"};
  std::vector<OrientationRow> rows;
  std::map<std::string, int> line_of_name;
  for (size_t r = 0; r < csv.NumRows(); ++r) {
    OrientationRow row;
    const std::string name = csv.GetString(r, "image");
    const Image* image = project.FindImage(name);
    if (image == nullptr) csv.Fail(r, "image", "unknown image '" + name + "'");
    const auto [it, inserted] = line_of_name.emplace(name, csv.LineOf(r));
    if (!inserted) {
      csv.Fail(r,
               "image",
               "duplicate image name '" + name + "' (first on line " +
                   std::to_string(it->second) + ")");
    }
    row.image_id = image->image_id;
    if (has_mapping) {
      row.eo.center_in_mapping = Eigen::Vector3d(csv.GetDouble(r, "X0_m"),
                                                 csv.GetDouble(r, "Y0_m"),
                                                 csv.GetDouble(r, "Z0_m"));
    } else {
      const Eigen::Vector3d in_crs(csv.GetDouble(r, "X0"),
                                   csv.GetDouble(r, "Y0"),
                                   csv.GetDouble(r, "Z0"));
      try {
        row.eo.center_in_mapping = project.frame->MappingFromCrs(in_crs);
      } catch (const std::invalid_argument& e) {
        csv.Fail(r, "X0", e.what());
      }
    }
    row.eo.mapping_from_camera =
        RotationFromOpk(ToRadians(csv.GetDouble(r, "omega"), unit),
                        ToRadians(csv.GetDouble(r, "phi"), unit),
                        ToRadians(csv.GetDouble(r, "kappa"), unit));
    int present = 0;
    for (const char* name : kSigmas) present += csv.IsEmpty(r, name) ? 0 : 1;
    if (present > 0) {
      Eigen::Matrix<double, 6, 1> sigma;
      for (int k = 0; k < 6; ++k) {
        if (csv.IsEmpty(r, kSigmas[k])) {
          csv.Fail(r, kSigmas[k], "give all six sigmas of a row or none");
        }
        const double s = csv.GetDouble(r, kSigmas[k]);
        if (s < 0.0) csv.Fail(r, kSigmas[k], "must be >= 0");
        sigma[k] = k < 3 ? s : ToRadians(s, unit);
      }
      row.sigma = sigma;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace aat

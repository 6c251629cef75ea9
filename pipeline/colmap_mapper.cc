// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/colmap_mapper.h"

#include "io/colmap_model.h"
#include "matching/database.h"

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace aat {
namespace {

namespace fs = std::filesystem;

// POSIX shell quoting: 'text' with every ' written as '\''.
std::string Quote(const std::string& text) {
  std::string quoted = "'";
  for (const char ch : text) {
    if (ch == '\'') {
      quoted += "'\\''";
    } else {
      quoted += ch;
    }
  }
  return quoted + "'";
}

bool IsPlainPinholeOfExif(const Camera& camera) {
  return camera.nominal && camera.k1 == 0.0 && camera.k2 == 0.0 &&
         camera.k3 == 0.0 && camera.p1 == 0.0 && camera.p2 == 0.0 &&
         camera.principal_point_mm.isZero();
}

}  // namespace

std::string FindExecutable(const std::string& executable) {
  auto runnable = [](const fs::path& path) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    return !ec && fs::is_regular_file(status) &&
           (status.permissions() & fs::perms::owner_exec) != fs::perms::none;
  };
  if (executable.find('/') != std::string::npos) {
    return runnable(executable) ? executable : "";
  }
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / executable;
    if (runnable(candidate)) return candidate.string();
  }
  return "";
}

std::optional<ImageOrientationResult> OrientWithColmapMapper(
    const std::string& database_path,
    const std::string& image_dir,
    const std::string& work_dir,
    const Project& project,
    const ColmapMapperOptions& options,
    std::string* why) {
  const std::string colmap = FindExecutable(options.executable);
  if (colmap.empty()) {
    *why = "'" + options.executable + "' not found";
    return std::nullopt;
  }
  std::error_code ec;
  fs::remove_all(work_dir, ec);
  fs::create_directories(fs::path(work_dir) / "sparse");
  const std::string database = work_dir + "/database.db";
  fs::copy_file(database_path, database, fs::copy_options::overwrite_existing);

  // The project's cameras, and which of them COLMAP may refine.
  bool refine_extra = false;
  {
    Database db(database, Database::OpenMode::kReadWrite);
    for (const auto& [id, camera] : project.cameras) {
      if (IsPlainPinholeOfExif(camera)) {
        // COLMAP's RADIAL (f, cx, cy, k1, k2): what it refines is k1, k2
        // (the extra parameters of FULL_OPENCV would be k1 .. k6, p1, p2).
        const double p = camera.pixel_pitch_mm;
        db.WriteColmapCamera(id,
                             kColmapRadialModelId,
                             camera.width_px,
                             camera.height_px,
                             {camera.camera_constant_mm / p,
                              0.5 * camera.width_px,
                              0.5 * camera.height_px,
                              0.0,
                              0.0});
        refine_extra = true;
      } else {
        db.WriteCamera(camera);
      }
    }
  }
  const bool refine_focal = refine_extra && options.refine_focal_length;
  const std::string log = work_dir + "/colmap.log";
  std::ostringstream mapper;
  mapper << Quote(colmap) << " mapper --database_path " << Quote(database)
         << " --image_path " << Quote(image_dir.empty() ? "." : image_dir)
         << " --output_path " << Quote(work_dir + "/sparse")
         << " --Mapper.ba_refine_focal_length " << (refine_focal ? 1 : 0)
         << " --Mapper.ba_refine_principal_point 0"
         << " --Mapper.ba_refine_extra_params " << (refine_extra ? 1 : 0)
         << " --Mapper.num_threads " << options.num_threads << " > "
         << Quote(log) << " 2>&1";
  if (std::system(mapper.str().c_str()) != 0) {
    *why = "colmap mapper failed (see " + log + ")";
    return std::nullopt;
  }

  // The largest model.
  std::optional<ColmapTextModel> best;
  for (const auto& entry : fs::directory_iterator(work_dir + "/sparse")) {
    if (!entry.is_directory()) continue;
    const std::string text_dir =
        work_dir + "/text_" + entry.path().filename().string();
    fs::create_directories(text_dir);
    std::ostringstream converter;
    converter << Quote(colmap) << " model_converter --input_path "
              << Quote(entry.path().string()) << " --output_path "
              << Quote(text_dir) << " --output_type TXT >> " << Quote(log)
              << " 2>&1";
    if (std::system(converter.str().c_str()) != 0) continue;
    ColmapTextModel model = ReadColmapTextModel(text_dir);
    if (!best || model.images.size() > best->images.size()) {
      best = std::move(model);
    }
  }
  if (!best || best->images.size() < 2) {
    *why = "colmap mapper registered no model (see " + log + ")";
    return std::nullopt;
  }

  // Into the model frame of ImageOrientationResult: our camera convention,
  // the project's image ids (by name), the project's cameras.
  ImageOrientationResult result;
  std::map<ImageId, ImageId> project_id;  // COLMAP image id -> ours
  for (const auto& [colmap_id, image] : best->images) {
    const Image* ours = project.FindImage(image.name);
    if (ours == nullptr) continue;
    project_id[colmap_id] = ours->image_id;
    result.poses[ours->image_id] = FromColmapPose(image.qvec_wxyz, image.tvec);
  }
  for (const Image& image : project.images) {
    if (!result.poses.count(image.image_id)) {
      result.unregistered.push_back(image.image_id);
    }
  }
  for (const auto& [id, camera] : project.cameras) result.cameras[id] = camera;
  // COLMAP's c, k1, k2 of the cameras it refined (its camera ids are ours:
  // the copy's cameras table was written from the project above).
  for (auto& [id, camera] : result.cameras) {
    const auto refined = best->cameras.find(id);
    if (!IsPlainPinholeOfExif(project.cameras.at(id)) ||
        refined == best->cameras.end()) {
      continue;
    }
    const Camera estimated =
        FromColmapCamera(refined->second, camera.pixel_pitch_mm);
    camera.camera_constant_mm = estimated.camera_constant_mm;
    camera.k1 = estimated.k1;
    camera.k2 = estimated.k2;
  }
  double sum_error = 0.0, sum_length = 0.0;
  for (const auto& [id, point] : best->points) {
    ModelPoint model_point;
    model_point.position = point.position;
    for (const auto& [colmap_image, index] : point.track) {
      const auto ours = project_id.find(colmap_image);
      if (ours == project_id.end()) continue;
      model_point.track.elements.push_back(
          {ours->second, static_cast<uint32_t>(index)});
    }
    sum_error += point.error_px * point.error_px;
    sum_length += static_cast<double>(point.track.size());
    result.points.push_back(std::move(model_point));
  }
  if (!best->points.empty()) {
    result.rms_reprojection_error_px =
        std::sqrt(sum_error / static_cast<double>(best->points.size()));
    result.mean_track_length =
        sum_length / static_cast<double>(best->points.size());
  }
  return result;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "io/colmap_model.h"

#include "core/atomic_file.h"
#include "core/logging.h"

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <locale>
#include <sstream>

namespace aat {

void WriteColmapTextModel(const std::string& dir,
                          const Project& project,
                          const std::map<CameraId, Camera>& cameras,
                          const std::map<ImageId, ExteriorOrientation>& eos,
                          const std::vector<ColmapExportPoint>& points) {
  std::filesystem::create_directories(dir);
  auto stream = []() {
    std::ostringstream s;
    s.imbue(std::locale::classic());
    s << std::setprecision(17);
    return s;
  };

  std::ostringstream cams = stream();
  cams << "# Camera list with one line of data per camera:\n"
       << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
       << "# Number of cameras: " << cameras.size() << "\n";
  for (const auto& [id, camera] : cameras) {
    const ColmapCamera c = ToColmapCamera(camera);
    cams << id << " " << c.model << " " << c.width << " " << c.height;
    for (double p : c.params) cams << " " << p;
    cams << "\n";
  }

  // 2D points per image, in observation order; remember their indices.
  std::map<ImageId, std::vector<std::pair<Eigen::Vector2d, PointId>>> points2d;
  std::vector<std::vector<std::pair<ImageId, size_t>>> tracks(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    for (const ImageMeasurement& m : points[i].observations) {
      if (!eos.count(m.image_id)) continue;
      THROW_CHECK(m.image_id >= 1 && m.image_id <= project.images.size());
      const Image& image = project.images[m.image_id - 1];
      const Camera& camera = cameras.at(image.camera_id);
      auto& list = points2d[m.image_id];
      tracks[i].emplace_back(m.image_id, list.size());
      list.emplace_back(ColmapPixelFromImage(camera, m.xy_mm),
                        points[i].point_id);
    }
  }

  std::ostringstream imgs = stream();
  imgs << "# Image list with two lines of data per image:\n"
       << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
       << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
       << "# Number of images: " << eos.size() << "\n";
  for (const auto& [id, eo] : eos) {
    const Image& image = project.images.at(id - 1);
    Eigen::Vector4d q;
    Eigen::Vector3d t;
    ToColmapPose(eo, &q, &t);
    imgs << id << " " << q[0] << " " << q[1] << " " << q[2] << " " << q[3]
         << " " << t.x() << " " << t.y() << " " << t.z() << " "
         << image.camera_id << " " << image.name << "\n";
    const auto list = points2d.find(id);
    bool first = true;
    if (list != points2d.end()) {
      for (const auto& [xy, point_id] : list->second) {
        imgs << (first ? "" : " ") << xy.x() << " " << xy.y() << " "
             << point_id;
        first = false;
      }
    }
    imgs << "\n";
  }

  std::ostringstream pts = stream();
  pts << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, "
         "POINT2D_IDX)\n"
      << "# Number of points: " << points.size() << "\n";
  for (size_t i = 0; i < points.size(); ++i) {
    if (tracks[i].empty()) continue;
    const Eigen::Vector3d& x = points[i].position_in_mapping;
    pts << points[i].point_id << " " << x.x() << " " << x.y() << " " << x.z()
        << " 128 128 128 " << points[i].mean_reprojection_error_px;
    for (const auto& [image_id, index] : tracks[i]) {
      pts << " " << image_id << " " << index;
    }
    pts << "\n";
  }
  const std::filesystem::path base(dir);
  WriteFileAtomically((base / "cameras.txt").string(), cams.str());
  WriteFileAtomically((base / "images.txt").string(), imgs.str());
  WriteFileAtomically((base / "points3D.txt").string(), pts.str());
}

namespace {

// The data lines of a COLMAP text file (comments and empty lines skipped),
// each with its 1-based line number.
std::vector<std::pair<int, std::string>> ReadDataLines(
    const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::pair<int, std::string>> lines;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    lines.emplace_back(number, line);
  }
  return lines;
}

std::istringstream Fields(const std::string& line) {
  std::istringstream s(line);
  s.imbue(std::locale::classic());
  return s;
}

}  // namespace

ColmapTextModel ReadColmapTextModel(const std::string& dir) {
  const std::filesystem::path base(dir);
  ColmapTextModel model;

  const std::string cameras_path = (base / "cameras.txt").string();
  for (const auto& [number, line] : ReadDataLines(cameras_path)) {
    std::istringstream s = Fields(line);
    CameraId id = kInvalidCameraId;
    ColmapCamera camera;
    if (!(s >> id >> camera.model >> camera.width >> camera.height)) {
      ThrowInputError(cameras_path, number, "", "malformed camera line");
    }
    for (double p; s >> p;) camera.params.push_back(p);
    model.cameras[id] = camera;
  }

  // Two lines per image: the pose line, then POINTS2D (possibly empty, which
  // ReadDataLines would skip, so the file is read here line by line).
  const std::string images_path = (base / "images.txt").string();
  {
    std::ifstream in(images_path);
    if (!in) throw std::runtime_error(images_path + ": cannot open");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s = Fields(line);
      ColmapModelImage image;
      Eigen::Vector4d& q = image.qvec_wxyz;
      Eigen::Vector3d& t = image.tvec;
      if (!(s >> image.image_id >> q[0] >> q[1] >> q[2] >> q[3] >> t[0] >>
            t[1] >> t[2] >> image.camera_id >> image.name)) {
        ThrowInputError(images_path, number, "", "malformed image line");
      }
      std::string points_line;
      if (std::getline(in, points_line)) {
        ++number;
        std::istringstream p = Fields(points_line);
        double x = 0.0, y = 0.0;
        int64_t id = -1;
        while (p >> x >> y >> id) {
          image.points2d_px.emplace_back(x, y);
          image.point3d_ids.push_back(id);
        }
      }
      model.images[image.image_id] = image;
    }
  }

  const std::string points_path = (base / "points3D.txt").string();
  for (const auto& [number, line] : ReadDataLines(points_path)) {
    std::istringstream s = Fields(line);
    ColmapModelPoint point;
    int r = 0, g = 0, b = 0;
    if (!(s >> point.point3d_id >> point.position[0] >> point.position[1] >>
          point.position[2] >> r >> g >> b >> point.error_px)) {
      ThrowInputError(points_path, number, "", "malformed point line");
    }
    ImageId image_id = kInvalidImageId;
    int index = 0;
    while (s >> image_id >> index) point.track.emplace_back(image_id, index);
    model.points[point.point3d_id] = point;
  }
  return model;
}

std::map<std::string, ExteriorOrientation> PosesByName(
    const ColmapTextModel& model) {
  std::map<std::string, ExteriorOrientation> poses;
  for (const auto& [id, image] : model.images)
    poses[image.name] = FromColmapPose(image.qvec_wxyz, image.tvec);
  return poses;
}

}  // namespace aat

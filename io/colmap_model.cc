// SPDX-License-Identifier: BSD-3-Clause
#include "io/colmap_model.h"

#include <filesystem>
#include <iomanip>
#include <locale>
#include <sstream>

#include <Eigen/Geometry>

#include "core/logging.h"
#include "io/project_io.h"

namespace aat {

ColmapCamera ToColmapCamera(const Camera& camera) {
  ColmapCamera out;
  out.width = camera.width_px;
  out.height = camera.height_px;
  const double f = camera.camera_constant_mm / camera.pixel_pitch_mm;
  const Eigen::Vector2d c = ColmapPixelFromImage(camera, camera.principal_point_mm);
  out.params = {f, f, c.x(), c.y(), camera.k1, camera.k2, -camera.p2, camera.p1};
  if (camera.k3 != 0.0) {
    out.model = "FULL_OPENCV";
    out.params.insert(out.params.end(), {camera.k3, 0.0, 0.0, 0.0});
  } else {
    out.model = "OPENCV";
  }
  return out;
}

void ToColmapPose(const ExteriorOrientation& eo,
                  Eigen::Vector4d* qvec_wxyz,
                  Eigen::Vector3d* tvec) {
  const Eigen::Matrix3d cv_from_photo =
      Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  const Eigen::Matrix3d cam_from_world =
      cv_from_photo * eo.mapping_from_camera.transpose();
  const Eigen::Quaterniond q(cam_from_world);
  *qvec_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  *tvec = -cam_from_world * eo.center_in_mapping;
}

Eigen::Vector2d ColmapPixelFromImage(const Camera& camera,
                                     const Eigen::Vector2d& xy_mm) {
  return camera.PixelFromImage(xy_mm) + Eigen::Vector2d(0.5, 0.5);
}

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
      list.emplace_back(ColmapPixelFromImage(camera, m.xy_mm), points[i].point_id);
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
    imgs << id << " " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << " "
         << t.x() << " " << t.y() << " " << t.z() << " " << image.camera_id << " "
         << image.name << "\n";
    const auto list = points2d.find(id);
    bool first = true;
    if (list != points2d.end()) {
      for (const auto& [xy, point_id] : list->second) {
        imgs << (first ? "" : " ") << xy.x() << " " << xy.y() << " " << point_id;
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

}  // namespace aat

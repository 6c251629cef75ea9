// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Export of an oriented block as a COLMAP text model (cameras.txt,
// images.txt, points3D.txt), read by Debian's COLMAP 3.8 and current COLMAP,
// and the reading of such a model back (ours, or COLMAP's own after
// `colmap model_converter --output_type TXT`), for comparing orientations.
// The cameras and poses are converted between the photogrammetric and the
// computer-vision conventions by core/colmap_camera.h (one place for the
// text model and the workspace database).
// World coordinates are the mapping frame `m` (metric, ENU).

#include "core/colmap_camera.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace aat {

// One object point with its image observations (image coordinates in mm).
struct ColmapExportPoint {
  PointId point_id = kInvalidPointId;
  Eigen::Vector3d position_in_mapping = Eigen::Vector3d::Zero();
  std::vector<ImageMeasurement> observations;
  double mean_reprojection_error_px = 0.0;  // written as ERROR
};

// Writes dir/cameras.txt, images.txt, points3D.txt (dir created). Only
// images with an EO are written; observations in images without one are
// skipped. Image ids, camera ids and point ids are kept. Each file is written
// atomically.
void WriteColmapTextModel(const std::string& dir,
                          const Project& project,
                          const std::map<CameraId, Camera>& cameras,
                          const std::map<ImageId, ExteriorOrientation>& eos,
                          const std::vector<ColmapExportPoint>& points);

// A COLMAP text model as read, in COLMAP's conventions (poses cam_from_world
// in the computer-vision camera frame, pixels with the centre of the top-left
// pixel at (0.5, 0.5)); ids as in the files.
struct ColmapModelImage {
  ImageId image_id = kInvalidImageId;
  CameraId camera_id = kInvalidCameraId;
  std::string name;
  Eigen::Vector4d qvec_wxyz = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  // POINTS2D: COLMAP pixel and POINT3D_ID (-1: not triangulated).
  std::vector<Eigen::Vector2d> points2d_px;
  std::vector<int64_t> point3d_ids;
};
struct ColmapModelPoint {
  int64_t point3d_id = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double error_px = 0.0;  // COLMAP's mean reprojection error of the point
  // TRACK: (IMAGE_ID, POINT2D_IDX).
  std::vector<std::pair<ImageId, int>> track;
};
struct ColmapTextModel {
  std::map<CameraId, ColmapCamera> cameras;
  std::map<ImageId, ColmapModelImage> images;
  std::map<int64_t, ColmapModelPoint> points;
};

// Reads dir/cameras.txt, images.txt, points3D.txt. Throws InputError naming
// the file and line on a malformed line, std::runtime_error naming the path
// when a file is missing.
ColmapTextModel ReadColmapTextModel(const std::string& dir);

// The exterior orientation of every image of a model, by image name.
std::map<std::string, ExteriorOrientation> PosesByName(
    const ColmapTextModel& model);

}  // namespace aat

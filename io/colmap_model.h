// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Export of an oriented block as a COLMAP text model (cameras.txt,
// images.txt, points3D.txt), read by Debian's COLMAP 3.8 and current COLMAP,
// and the reading of such a model back (ours, or COLMAP's own after
// `colmap model_converter --output_type TXT`), for comparing orientations.
// All conversions between the photogrammetric and the computer-vision
// conventions happen here, in one place:
//  - camera frame: COLMAP's camera looks along +z with y down; ours along
//    -z' with y' up: cam_from_world = diag(1,-1,-1) R^T, t = -that * X0;
//  - quaternions are written QW QX QY QZ (Eigen stores x, y, z, w);
//  - pixels: COLMAP puts the centre of the top-left pixel at (0.5, 0.5),
//    we at (0, 0);
//  - camera model OPENCV (fx, fy, cx, cy, k1, k2, p1, p2), or FULL_OPENCV
//    (..., k3, k4 = k5 = k6 = 0) when k3 != 0; fx = fy = c / p,
//    cx = (W-1)/2 + x0/p + 0.5, cy = (H-1)/2 - y0/p + 0.5, and the decentring
//    terms p1_cv = -p2, p2_cv = p1 (core/camera.h).
// World coordinates are the mapping frame `m` (metric, ENU).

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

// COLMAP camera of one of ours: model name and parameters in COLMAP's order.
struct ColmapCamera {
  std::string model;  // "OPENCV" or "FULL_OPENCV"
  int width = 0, height = 0;
  std::vector<double> params;
};
ColmapCamera ToColmapCamera(const Camera& camera);

// COLMAP pose (cam_from_world) of an exterior orientation: quaternion
// (w, x, y, z) and translation.
void ToColmapPose(const ExteriorOrientation& eo,
                  Eigen::Vector4d* qvec_wxyz,
                  Eigen::Vector3d* tvec);

// COLMAP pixel (0.5 at the centre of the top-left pixel) of image mm.
Eigen::Vector2d ColmapPixelFromImage(const Camera& camera,
                                     const Eigen::Vector2d& xy_mm);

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

// The exterior orientation of a COLMAP pose (inverse of ToColmapPose).
ExteriorOrientation FromColmapPose(const Eigen::Vector4d& qvec_wxyz,
                                   const Eigen::Vector3d& tvec);

// The exterior orientation of every image of a model, by image name.
std::map<std::string, ExteriorOrientation> PosesByName(
    const ColmapTextModel& model);

// Our camera of a COLMAP camera (inverse of ToColmapCamera; COLMAP knows no
// pixel pitch, so it is given, > 0). Models SIMPLE_PINHOLE, PINHOLE,
// SIMPLE_RADIAL (f, cx, cy, k), RADIAL (f, cx, cy, k1, k2), OPENCV and
// FULL_OPENCV (k4 = k5 = k6 = 0); fx must equal fy. Throws on others.
Camera FromColmapCamera(const ColmapCamera& colmap_camera,
                        double pixel_pitch_mm);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The one converter between aat's cameras and exterior orientations and
// COLMAP's cameras and poses, used by the COLMAP text model
// (io/colmap_model.h) and the COLMAP-schema workspace database
// (matching/database.h):
//  - camera frame: COLMAP's camera looks along +z with y down; ours along
//    -z' with y' up: cam_from_world = diag(1,-1,-1) R^T, t = -that * X0;
//  - quaternions are (w, x, y, z), COLMAP's QW QX QY QZ (Eigen stores
//    x, y, z, w);
//  - pixels: COLMAP puts the centre of the top-left pixel at (0.5, 0.5),
//    we at (0, 0);
//  - camera model OPENCV (fx, fy, cx, cy, k1, k2, p1, p2) or FULL_OPENCV
//    (..., k3, k4 = k5 = k6 = 0): fx = fy = c / p, (cx, cy) the principal
//    point (x0, y0) as a COLMAP pixel, cx = (W-1)/2 + x0/p + 0.5,
//    cy = (H-1)/2 - y0/p + 0.5, and the decentring terms
//    p1_cv = -p2, p2_cv = p1 (derived in colmap_camera.cc).

#include "core/camera.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace aat {

// COLMAP's camera model ids (colmap/src/base/camera_models.h, 3.8), the
// `model` column of the database's cameras table.
constexpr int kColmapSimplePinholeModelId = 0;
constexpr int kColmapPinholeModelId = 1;
constexpr int kColmapSimpleRadialModelId = 2;
constexpr int kColmapRadialModelId = 3;
constexpr int kColmapOpenCvModelId = 4;
constexpr int kColmapFullOpenCvModelId = 6;

// The model name of one of the ids above ("OPENCV" for 4, ...); "" for
// another id.
std::string ColmapModelName(int model_id);
// The id of a model name, -1 for a model without one above.
int ColmapModelId(const std::string& model);

// A COLMAP camera: model name and parameters in COLMAP's order.
struct ColmapCamera {
  std::string model;  // e.g. "OPENCV", "FULL_OPENCV"
  int width = 0, height = 0;
  std::vector<double> params;
};

// COLMAP camera of one of ours: OPENCV, or FULL_OPENCV when k3 != 0 (the
// text model, smallest model that holds the camera).
ColmapCamera ToColmapCamera(const Camera& camera);
// The same camera always as FULL_OPENCV (12 parameters; the database gives
// every camera one model).
ColmapCamera ToFullOpenCvColmapCamera(const Camera& camera);

// Our camera of a COLMAP camera (inverse of ToColmapCamera; COLMAP knows no
// pixel pitch, so it is given, > 0). Models SIMPLE_PINHOLE, PINHOLE,
// SIMPLE_RADIAL (f, cx, cy, k), RADIAL (f, cx, cy, k1, k2), OPENCV and
// FULL_OPENCV (k4 = k5 = k6 = 0) with their exact number of parameters; fx
// must equal fy. Throws (THROW_CHECK) on others.
Camera FromColmapCamera(const ColmapCamera& colmap_camera,
                        double pixel_pitch_mm);

// COLMAP pixel (0.5 at the centre of the top-left pixel) of image mm.
Eigen::Vector2d ColmapPixelFromImage(const Camera& camera,
                                     const Eigen::Vector2d& xy_mm);

// COLMAP pose (cam_from_world) of an exterior orientation: quaternion
// (w, x, y, z) and translation.
void ToColmapPose(const ExteriorOrientation& eo,
                  Eigen::Vector4d* qvec_wxyz,
                  Eigen::Vector3d* tvec);
// The exterior orientation of a COLMAP pose (inverse of ToColmapPose; the
// quaternion is normalised first).
ExteriorOrientation FromColmapPose(const Eigen::Vector4d& qvec_wxyz,
                                   const Eigen::Vector3d& tvec);

}  // namespace aat

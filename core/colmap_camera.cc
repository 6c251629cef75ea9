// SPDX-License-Identifier: BSD-3-Clause
#include "core/colmap_camera.h"

#include "core/logging.h"

#include <Eigen/Geometry>

#include <cmath>

namespace aat {

namespace {

ColmapCamera ToColmap(const Camera& camera, bool full_opencv) {
  ColmapCamera out;
  out.width = camera.width_px;
  out.height = camera.height_px;
  const double f = camera.camera_constant_mm / camera.pixel_pitch_mm;
  const Eigen::Vector2d c =
      ColmapPixelFromImage(camera, camera.principal_point_mm);
  out.params = {
      f, f, c.x(), c.y(), camera.k1, camera.k2, -camera.p2, camera.p1};
  if (full_opencv || camera.k3 != 0.0) {
    out.model = "FULL_OPENCV";
    out.params.insert(out.params.end(), {camera.k3, 0.0, 0.0, 0.0});
  } else {
    out.model = "OPENCV";
  }
  return out;
}

// diag(1, -1, -1): the computer-vision camera frame of the photogrammetric
// one (y and z reversed).
Eigen::Matrix3d CvFromPhoto() {
  return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
}

}  // namespace

std::string ColmapModelName(int model_id) {
  switch (model_id) {
    case kColmapSimplePinholeModelId:
      return "SIMPLE_PINHOLE";
    case kColmapPinholeModelId:
      return "PINHOLE";
    case kColmapSimpleRadialModelId:
      return "SIMPLE_RADIAL";
    case kColmapRadialModelId:
      return "RADIAL";
    case kColmapOpenCvModelId:
      return "OPENCV";
    case kColmapFullOpenCvModelId:
      return "FULL_OPENCV";
    default:
      return "";
  }
}

int ColmapModelId(const std::string& model) {
  for (const int id : {kColmapSimplePinholeModelId,
                       kColmapPinholeModelId,
                       kColmapSimpleRadialModelId,
                       kColmapRadialModelId,
                       kColmapOpenCvModelId,
                       kColmapFullOpenCvModelId}) {
    if (ColmapModelName(id) == model) return id;
  }
  return -1;
}

// Derivation of the camera conversion. aat: P = R^T (X - X0) in the
// photogrammetric camera frame (z' backwards, y' up); the computer-vision
// frame is Pcv = diag(1, -1, -1) P. Ideal normalised coordinates: aat
// un = -Px/Pz = Xcv/Zcv = xn, vn = -Py/Pz = -Ycv/Zcv = -yn. aat's
//   x'/c - x0/c = un (1 + radial) + p1 (r^2 + 2 un^2) + 2 p2 un vn
//              = xn (1 + radial) + p1 (r^2 + 2 xn^2) - 2 p2 xn yn
// while OpenCV's xd = xn (1 + radial) + 2 P1 xn yn + P2 (r^2 + 2 xn^2),
// so P2 = p1 and P1 = -p2 (the y' row gives the same). Pixels: col =
// (W-1)/2 + x'/p, row = (H-1)/2 - y'/p, and COLMAP adds 0.5 to both; with
// x'/p = x0/p + f xd and -y'/p = -y0/p + f yd (f = c/p) this is
// u = f xd + W/2 + x0/p, v = f yd + H/2 - y0/p.
ColmapCamera ToColmapCamera(const Camera& camera) {
  return ToColmap(camera, false);
}

ColmapCamera ToFullOpenCvColmapCamera(const Camera& camera) {
  return ToColmap(camera, true);
}

Camera FromColmapCamera(const ColmapCamera& c, double pixel_pitch_mm) {
  THROW_CHECK_GT(pixel_pitch_mm, 0.0);
  Camera camera;
  camera.width_px = c.width;
  camera.height_px = c.height;
  camera.pixel_pitch_mm = pixel_pitch_mm;
  const std::vector<double>& p = c.params;
  auto need = [&](size_t n) {
    THROW_CHECK_MSG(
        p.size() == n,
        "COLMAP camera " << c.model << " has " << p.size() << " parameters");
  };
  double f = 0.0, cx = 0.0, cy = 0.0;
  if (c.model == "SIMPLE_PINHOLE" || c.model == "SIMPLE_RADIAL" ||
      c.model == "RADIAL") {
    need(c.model == "SIMPLE_PINHOLE" ? 3 : c.model == "SIMPLE_RADIAL" ? 4 : 5);
    f = p[0], cx = p[1], cy = p[2];
    if (p.size() > 3) camera.k1 = p[3];
    if (p.size() > 4) camera.k2 = p[4];
  } else if (c.model == "PINHOLE" || c.model == "OPENCV" ||
             c.model == "FULL_OPENCV") {
    need(c.model == "PINHOLE" ? 4 : c.model == "OPENCV" ? 8 : 12);
    THROW_CHECK_MSG(std::abs(p[0] - p[1]) <= 1e-9 * p[0],
                    "aat cameras have square pixels (fx == fy)");
    f = p[0], cx = p[2], cy = p[3];
    if (p.size() >= 8) {
      // OpenCV's (P1, P2) = (-p2, p1) (derivation above).
      camera.k1 = p[4];
      camera.k2 = p[5];
      camera.p2 = -p[6];
      camera.p1 = p[7];
    }
    if (p.size() == 12) {
      camera.k3 = p[8];
      THROW_CHECK_MSG(p[9] == 0.0 && p[10] == 0.0 && p[11] == 0.0,
                      "rational distortion (k4..k6) is not supported");
    }
  } else {
    THROW_CHECK_MSG(false, "unsupported COLMAP camera model " << c.model);
  }
  camera.camera_constant_mm = f * pixel_pitch_mm;
  // Inverse of ColmapPixelFromImage at the principal point.
  camera.principal_point_mm =
      camera.ImageFromPixel(Eigen::Vector2d(cx - 0.5, cy - 0.5));
  return camera;
}

Eigen::Vector2d ColmapPixelFromImage(const Camera& camera,
                                     const Eigen::Vector2d& xy_mm) {
  return camera.PixelFromImage(xy_mm) + Eigen::Vector2d(0.5, 0.5);
}

void ToColmapPose(const ExteriorOrientation& eo,
                  Eigen::Vector4d* qvec_wxyz,
                  Eigen::Vector3d* tvec) {
  const Eigen::Matrix3d cam_from_world =
      CvFromPhoto() * eo.mapping_from_camera.transpose();
  const Eigen::Quaterniond q(cam_from_world);
  *qvec_wxyz = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  *tvec = -cam_from_world * eo.center_in_mapping;
}

ExteriorOrientation FromColmapPose(const Eigen::Vector4d& qvec_wxyz,
                                   const Eigen::Vector3d& tvec) {
  const Eigen::Matrix3d cam_from_world =
      Eigen::Quaterniond(qvec_wxyz[0], qvec_wxyz[1], qvec_wxyz[2], qvec_wxyz[3])
          .normalized()
          .toRotationMatrix();
  // cam_from_world = diag(1, -1, -1) R^T (ToColmapPose), so R =
  // cam_from_world^T diag(1, -1, -1); X0 = -cam_from_world^T t.
  ExteriorOrientation eo;
  eo.mapping_from_camera = cam_from_world.transpose() * CvFromPhoto();
  eo.center_in_mapping = -cam_from_world.transpose() * tvec;
  return eo;
}

}  // namespace aat

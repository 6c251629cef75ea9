// SPDX-License-Identifier: BSD-3-Clause
// The COLMAP converter (core/colmap_camera.cc) against COLMAP parameters and
// poses written out by hand, and the round trips back to our camera and
// exterior orientation. (io/colmap_model_test.cc and
// matching/database_test.cc check the same conventions against
// cv::projectPoints and COLMAP itself.)
#include "core/colmap_camera.h"

#include "core/rotation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace aat {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;

// A camera whose COLMAP values are exact in binary: p = 2^-7 mm, c = 16 mm
// (f = c/p = 2048 px), principal point (5 p, -3 p), 1000 x 800 px. By hand:
// cx = (W-1)/2 + x0/p + 0.5 = 499.5 + 5 + 0.5 = 505,
// cy = (H-1)/2 - y0/p + 0.5 = 399.5 + 3 + 0.5 = 403;
// OpenCV's (p1, p2) = (-p2, p1) = (0.25e-3, 0.125e-3).
Camera KnownCamera() {
  Camera camera;
  camera.camera_id = 1;
  camera.pixel_pitch_mm = 0.0078125;
  camera.camera_constant_mm = 16.0;
  camera.principal_point_mm = Eigen::Vector2d(5.0, -3.0) * 0.0078125;
  camera.width_px = 1000;
  camera.height_px = 800;
  camera.k1 = -0.125;
  camera.k2 = 0.03125;
  camera.p1 = 0.125e-3;
  camera.p2 = -0.25e-3;
  return camera;
}

void ExpectSameIntrinsics(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.width_px, b.width_px);
  EXPECT_EQ(a.height_px, b.height_px);
  EXPECT_DOUBLE_EQ(a.pixel_pitch_mm, b.pixel_pitch_mm);
  for (int i = 0; i < kNumCameraParams; ++i) {
    EXPECT_NEAR(a.Params()[i], b.Params()[i], 1e-15) << CameraParamName(i);
  }
}

TEST(ColmapCamera, HandDerivedOpenCvParams) {
  const ColmapCamera c = ToColmapCamera(KnownCamera());
  EXPECT_EQ(c.model, "OPENCV");  // k3 = 0: the smaller model
  EXPECT_EQ(c.width, 1000);
  EXPECT_EQ(c.height, 800);
  EXPECT_THAT(
      c.params,
      ElementsAre(
          2048.0, 2048.0, 505.0, 403.0, -0.125, 0.03125, 0.25e-3, 0.125e-3));
}

TEST(ColmapCamera, HandDerivedFullOpenCvParams) {
  Camera camera = KnownCamera();
  // The database's model holds every camera: k3 = 0 is written as such.
  EXPECT_THAT(ToFullOpenCvColmapCamera(camera).params,
              ElementsAre(2048.0,
                          2048.0,
                          505.0,
                          403.0,
                          -0.125,
                          0.03125,
                          0.25e-3,
                          0.125e-3,
                          0.0,
                          0.0,
                          0.0,
                          0.0));
  camera.k3 = 0.5;
  for (const ColmapCamera& c :
       {ToColmapCamera(camera), ToFullOpenCvColmapCamera(camera)}) {
    EXPECT_EQ(c.model, "FULL_OPENCV");
    ASSERT_EQ(c.params.size(), 12u);
    EXPECT_EQ(c.params[8], 0.5);
  }
}

TEST(ColmapCamera, RoundTripsAndSimpleModels) {
  Camera camera = KnownCamera();
  ExpectSameIntrinsics(
      FromColmapCamera(ToColmapCamera(camera), camera.pixel_pitch_mm), camera);
  camera.k3 = 0.5;
  ExpectSameIntrinsics(
      FromColmapCamera(ToFullOpenCvColmapCamera(camera), camera.pixel_pitch_mm),
      camera);
  // COLMAP's own models, written by hand: f, cx, cy (and k).
  Camera radial = KnownCamera();
  radial.p1 = radial.p2 = 0.0;
  ExpectSameIntrinsics(
      FromColmapCamera(
          {"RADIAL", 1000, 800, {2048.0, 505.0, 403.0, -0.125, 0.03125}},
          0.0078125),
      radial);
  Camera pinhole = radial;
  pinhole.k1 = pinhole.k2 = 0.0;
  ExpectSameIntrinsics(
      FromColmapCamera({"SIMPLE_PINHOLE", 1000, 800, {2048.0, 505.0, 403.0}},
                       0.0078125),
      pinhole);
  ExpectSameIntrinsics(
      FromColmapCamera({"PINHOLE", 1000, 800, {2048.0, 2048.0, 505.0, 403.0}},
                       0.0078125),
      pinhole);
  // The principal point maps to (cx, cy) like every other image point.
  const Eigen::Vector2d c =
      ColmapPixelFromImage(camera, camera.principal_point_mm);
  EXPECT_EQ(c, Eigen::Vector2d(505.0, 403.0));
}

TEST(ColmapCamera, UnsupportedModelsThrow) {
  EXPECT_ANY_THROW(FromColmapCamera({"FOV", 10, 10, {1, 2, 3, 4, 5}}, 0.01));
  EXPECT_ANY_THROW(  // fx != fy
      FromColmapCamera({"PINHOLE", 10, 10, {100, 90, 5, 5}}, 0.01));
  EXPECT_ANY_THROW(  // k4..k6 != 0
      FromColmapCamera(
          {"FULL_OPENCV", 10, 10, {1, 1, 5, 5, 0, 0, 0, 0, 0, 0.1, 0, 0}},
          0.01));
}

TEST(ColmapCamera, ModelIds) {
  // COLMAP 3.8's ids (colmap/src/base/camera_models.h).
  EXPECT_EQ(ColmapModelId("SIMPLE_PINHOLE"), 0);
  EXPECT_EQ(ColmapModelId("PINHOLE"), 1);
  EXPECT_EQ(ColmapModelId("SIMPLE_RADIAL"), 2);
  EXPECT_EQ(ColmapModelId("RADIAL"), 3);
  EXPECT_EQ(ColmapModelId("OPENCV"), 4);
  EXPECT_EQ(ColmapModelId("FULL_OPENCV"), 6);
  EXPECT_EQ(ColmapModelId("FOV"), -1);
  for (int id : {0, 1, 2, 3, 4, 6}) {
    EXPECT_EQ(ColmapModelId(ColmapModelName(id)), id);
  }
  EXPECT_EQ(ColmapModelName(5), "");
}

TEST(ColmapPose, HandDerivedPoses) {
  // Camera looking down (our R = I: -z' is -Z): COLMAP's camera frame is
  // diag(1, -1, -1) of the world, a half turn about x, q = (0, 1, 0, 0);
  // t = -diag(1, -1, -1) X0 = (-10, 20, 30).
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Vector3d(10.0, 20.0, 30.0);
  Eigen::Vector4d q;
  Eigen::Vector3d t;
  ToColmapPose(eo, &q, &t);
  if (q[1] < 0.0) q = -q;  // q and -q are the same rotation
  EXPECT_LT((q - Eigen::Vector4d(0.0, 1.0, 0.0, 0.0)).norm(), 1e-15);
  EXPECT_LT((t - Eigen::Vector3d(-10.0, 20.0, 30.0)).norm(), 1e-13);
  // R = Rz(90 deg): cam_from_world = diag(1, -1, -1) Rz^T =
  // [0 1 0; 1 0 0; 0 0 -1], the half turn about (1, 1, 0)/sqrt(2):
  // q = (0, 1/sqrt(2), 1/sqrt(2), 0); X0 = (100, 0, 50) gives
  // t = -(0, 100, -50).
  eo.mapping_from_camera << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  eo.center_in_mapping = Eigen::Vector3d(100.0, 0.0, 50.0);
  ToColmapPose(eo, &q, &t);
  if (q[1] < 0.0) q = -q;
  const double s = std::sqrt(0.5);
  EXPECT_LT((q - Eigen::Vector4d(0.0, s, s, 0.0)).norm(), 1e-15);
  EXPECT_LT((t - Eigen::Vector3d(0.0, -100.0, 50.0)).norm(), 1e-13);
  // And back, from the hand-written pose.
  const ExteriorOrientation back =
      FromColmapPose(Eigen::Vector4d(0.0, s, s, 0.0), t);
  EXPECT_LT((back.mapping_from_camera - eo.mapping_from_camera).norm(), 1e-15);
  EXPECT_LT((back.center_in_mapping - eo.center_in_mapping).norm(), 1e-13);
}

TEST(ColmapPose, RoundTripOfATiltedCamera) {
  ExteriorOrientation eo;
  eo.mapping_from_camera = RotationFromOpk(0.05, -0.1, 2.0);
  eo.center_in_mapping = Eigen::Vector3d(-120.5, 431.25, 812.0);
  Eigen::Vector4d q;
  Eigen::Vector3d t;
  ToColmapPose(eo, &q, &t);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  const ExteriorOrientation back = FromColmapPose(q, t);
  EXPECT_LT((back.mapping_from_camera - eo.mapping_from_camera).norm(), 1e-14);
  EXPECT_LT((back.center_in_mapping - eo.center_in_mapping).norm(), 1e-10);
  // A non-unit quaternion (COLMAP writes rounded ones) is normalised.
  const ExteriorOrientation scaled = FromColmapPose(2.0 * q, t);
  EXPECT_LT((scaled.mapping_from_camera - eo.mapping_from_camera).norm(),
            1e-14);
}

}  // namespace
}  // namespace aat

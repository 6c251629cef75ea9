// SPDX-License-Identifier: BSD-3-Clause
#include "io/colmap_model.h"

#include "core/rotation.h"
#include "tests/test_utils.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace aat {
namespace {

// Two oriented images over a few points, a camera with every distortion term.
struct Block {
  Project project;
  std::map<CameraId, Camera> cameras;
  std::map<ImageId, ExteriorOrientation> eos;
  std::vector<ColmapExportPoint> points;
};

Block MakeBlock() {
  Block block;
  Camera camera;
  camera.camera_id = 1;
  camera.camera_constant_mm = 35.2;
  camera.principal_point_mm = Eigen::Vector2d(0.031, -0.052);
  camera.pixel_pitch_mm = 0.0039;
  camera.width_px = 6000;
  camera.height_px = 4000;
  camera.k1 = -0.052;
  camera.k2 = 0.011;
  camera.k3 = -0.002;
  camera.p1 = 4e-4;
  camera.p2 = -2.5e-4;
  block.cameras[1] = camera;
  block.project.cameras = block.cameras;
  for (int i = 0; i < 2; ++i) {
    Image image;
    image.image_id = i + 1;
    image.name = "img" + std::to_string(i) + ".jpg";
    image.camera_id = 1;
    block.project.images.push_back(image);
    ExteriorOrientation eo;
    eo.center_in_mapping = Eigen::Vector3d(100.0 * i, 5.0, 300.0);
    eo.mapping_from_camera =
        RotationFromOpk(0.02 * i - 0.01, 0.03, 0.5 + 0.1 * i);
    block.eos[image.image_id] = eo;
  }
  PointId id = 7;
  // Six points in the middle of the overlap, seen by both images (the
  // footprints are about 200 m x 133 m, the base 100 m).
  for (double x : {35.0, 50.0, 65.0}) {
    for (double y : {-20.0, 20.0}) {
      ColmapExportPoint point;
      point.point_id = id++;
      point.position_in_mapping = Eigen::Vector3d(x, y, 2.0 + 0.01 * x);
      for (const auto& [image_id, eo] : block.eos) {
        Eigen::Vector2d xy;
        if (camera.Project(eo.CameraFromMapping(point.position_in_mapping),
                           &xy) &&
            camera.IsInsideFormat(xy)) {
          ImageMeasurement m;
          m.image_id = image_id;
          m.point_id = point.point_id;
          m.xy_mm = xy;
          point.observations.push_back(m);
        }
      }
      block.points.push_back(point);
    }
  }
  return block;
}

TEST(ColmapModel, OpenCvProjectionMatchesOurs) {
  // OpenCV's projectPoints implements the same OPENCV/FULL_OPENCV model as
  // COLMAP: projecting through the exported camera and pose must reproduce
  // our collinearity projection in COLMAP pixels.
  const Block block = MakeBlock();
  const Camera& camera = block.cameras.at(1);
  const ColmapCamera c = ToColmapCamera(camera);
  ASSERT_EQ(c.model, "FULL_OPENCV");
  cv::Matx33d k(
      c.params[0], 0, c.params[2], 0, c.params[1], c.params[3], 0, 0, 1);
  // OpenCV order: k1, k2, p1, p2, k3.
  std::vector<double> dist = {
      c.params[4], c.params[5], c.params[6], c.params[7], c.params[8]};
  int checked = 0;
  for (const auto& [id, eo] : block.eos) {
    Eigen::Vector4d q;
    Eigen::Vector3d t;
    ToColmapPose(eo, &q, &t);
    const Eigen::Matrix3d r =
        Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    cv::Mat r_cv, rvec, tvec;
    cv::eigen2cv(r, r_cv);
    cv::Rodrigues(r_cv, rvec);
    cv::eigen2cv(t, tvec);
    for (const ColmapExportPoint& p : block.points) {
      std::vector<cv::Point3d> object = {{p.position_in_mapping.x(),
                                          p.position_in_mapping.y(),
                                          p.position_in_mapping.z()}};
      std::vector<cv::Point2d> projected;
      cv::projectPoints(object, rvec, tvec, k, dist, projected);
      Eigen::Vector2d xy;
      ASSERT_TRUE(
          camera.Project(eo.CameraFromMapping(p.position_in_mapping), &xy));
      const Eigen::Vector2d ours = ColmapPixelFromImage(camera, xy);
      EXPECT_NEAR(projected[0].x, ours.x(), 1e-7);
      EXPECT_NEAR(projected[0].y, ours.y(), 1e-7);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);  // 2 images x 6 points
}

TEST(ColmapModel, PixelConventionAndFlip) {
  Camera camera;
  camera.camera_constant_mm = 10;
  camera.pixel_pitch_mm = 0.01;
  camera.width_px = 4;
  camera.height_px = 2;
  // Top-left pixel centre: ours (0, 0), COLMAP (0.5, 0.5).
  EXPECT_TRUE(ColmapPixelFromImage(camera, camera.ImageFromPixel({0, 0}))
                  .isApprox(Eigen::Vector2d(0.5, 0.5)));
  // A vertical photograph (R = I) looking down: COLMAP's camera z (viewing
  // direction) is the world's -Z, its y (image down) the world's -Y.
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Vector3d(1, 2, 3);
  Eigen::Vector4d q;
  Eigen::Vector3d t;
  ToColmapPose(eo, &q, &t);
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  EXPECT_TRUE((r.transpose() * Eigen::Vector3d::UnitZ())
                  .isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((r.transpose() * Eigen::Vector3d::UnitY())
                  .isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((-r.transpose() * t).isApprox(eo.center_in_mapping));
}

TEST(ColmapModel, ReadBackGivesTheBlock) {
  const Block block = MakeBlock();
  testing::TempDir dir;
  const std::string model_dir = dir / "model";
  WriteColmapTextModel(
      model_dir, block.project, block.cameras, block.eos, block.points);
  const ColmapTextModel model = ReadColmapTextModel(model_dir);
  ASSERT_EQ(model.cameras.size(), 1u);
  const Camera& camera = block.cameras.at(1);
  const Camera back =
      FromColmapCamera(model.cameras.at(1), camera.pixel_pitch_mm);
  EXPECT_NEAR(back.camera_constant_mm, camera.camera_constant_mm, 1e-12);
  EXPECT_NEAR(
      (back.principal_point_mm - camera.principal_point_mm).norm(), 0.0, 1e-12);
  EXPECT_EQ(back.k1, camera.k1);
  EXPECT_EQ(back.k2, camera.k2);
  EXPECT_EQ(back.k3, camera.k3);
  EXPECT_EQ(back.p1, camera.p1);
  EXPECT_EQ(back.p2, camera.p2);
  ASSERT_EQ(model.images.size(), 2u);
  for (const auto& [id, image] : model.images) {
    const ExteriorOrientation eo = FromColmapPose(image.qvec_wxyz, image.tvec);
    EXPECT_LT(
        (eo.center_in_mapping - block.eos.at(id).center_in_mapping).norm(),
        1e-9);
    EXPECT_TRUE(eo.mapping_from_camera.isApprox(
        block.eos.at(id).mapping_from_camera, 1e-12));
    EXPECT_EQ(image.name, block.project.images.at(id - 1).name);
    // Every observation is in both images (6 points).
    EXPECT_EQ(image.points2d_px.size(), 6u);
  }
  ASSERT_EQ(model.points.size(), 6u);
  for (const ColmapExportPoint& p : block.points) {
    const ColmapModelPoint& q = model.points.at(p.point_id);
    EXPECT_LT((q.position - p.position_in_mapping).norm(), 1e-9);
    ASSERT_EQ(q.track.size(), 2u);
    // The 2D point of the track is the observation, in COLMAP's pixels.
    const auto& [image_id, index] = q.track[0];
    const Eigen::Vector2d colmap_px =
        model.images.at(image_id).points2d_px.at(index);
    EXPECT_LT(
        (colmap_px - ColmapPixelFromImage(camera, p.observations[0].xy_mm))
            .norm(),
        1e-9);
  }
}

TEST(ColmapModel, ColmapReadsWhatWeWrite) {
  if (!std::filesystem::exists("/usr/bin/colmap")) {
    GTEST_SKIP() << "colmap is not installed (scripts/setup.sh installs it)";
  }
  const Block block = MakeBlock();
  testing::TempDir dir;
  const std::string model = dir / "model";
  WriteColmapTextModel(
      model, block.project, block.cameras, block.eos, block.points);
  std::string output;
  ASSERT_EQ(
      testing::RunCommand("colmap model_analyzer --path " + model, &output), 0)
      << output;
  // 6 points, each in both images: 12 observations.
  int observations = 0;
  for (const auto& p : block.points) observations += p.observations.size();
  ASSERT_EQ(observations, 12);
  EXPECT_NE(output.find("Registered images: 2"), std::string::npos) << output;
  EXPECT_NE(output.find("Points: 6"), std::string::npos) << output;
  EXPECT_NE(output.find("Observations: " + std::to_string(observations)),
            std::string::npos)
      << output;
  // COLMAP converts it to binary and back: poses and camera survive.
  const std::string bin = dir / "bin", txt = dir / "txt";
  std::filesystem::create_directories(bin);
  std::filesystem::create_directories(txt);
  ASSERT_EQ(testing::RunCommand(
                "colmap model_converter --input_path " + model +
                    " --output_path " + bin +
                    " --output_type BIN && colmap model_converter"
                    " --input_path " +
                    bin + " --output_path " + txt + " --output_type TXT",
                &output),
            0)
      << output;
  std::ifstream images(txt + "/images.txt");
  std::string line;
  int poses = 0;
  while (std::getline(images, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    int id;
    Eigen::Vector4d q;
    Eigen::Vector3d t;
    s >> id >> q[0] >> q[1] >> q[2] >> q[3] >> t[0] >> t[1] >> t[2];
    Eigen::Vector4d q_ours;
    Eigen::Vector3d t_ours;
    ToColmapPose(block.eos.at(id), &q_ours, &t_ours);
    EXPECT_TRUE(q.isApprox(q_ours, 1e-9)) << id;
    EXPECT_TRUE(t.isApprox(t_ours, 1e-9)) << id;
    ++poses;
    std::getline(images, line);  // the POINTS2D line
  }
  EXPECT_EQ(poses, 2);
}

}  // namespace
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// A COLMAP text model (COLMAP's after model_aligner, or aat run's export
// DIR/colmap) of a simulated project against the truth (issue 7):
//   - registered images (model images the project knows), 3D points,
//     observations, mean track length;
//   - reprojection RMS, px: the points projected with the model's own
//     cameras and poses (io/colmap_model.h FromColmapCamera/FromColmapPose,
//     core/camera.h's model = COLMAP's OPENCV) against their 2D points,
//     sqrt(sum(dx^2 + dy^2) / (2 n)) (x and y pooled, as aat run's summary);
//   - RMS at the ICPs: the project's ICP image measurements intersected with
//     the model's poses and cameras held fixed (evaluation/
//     sensor_orientation_evaluation.h EvaluateCheckPoints), compared with the
//     TRUE ICP coordinates of truth/points.csv. The model must be in the
//     project's mapping frame (ENU, m): COLMAP's after aligning it to the
//     mapping-frame positions that aat_colmap_priors writes.
//
//   aat_model_accuracy PROJECT.yaml MODEL_DIR
//
// COLMAP refines fx and fy of an OPENCV camera separately; our camera has
// square pixels. A camera with fx != fy is represented exactly by the square
// camera f = fx with every pixel row v rescaled about cy: v' = cy + (v - cy)
// fx / fy (COLMAP: v = fy yd + cy). The ICP measurements are rescaled so
// before the intersection, and the reprojection residuals are taken back to
// the original rows.
//
// MODEL_DIR holds cameras.txt, images.txt, points3D.txt (convert a binary
// model with `colmap model_converter --output_type TXT`). Prints a brief
// report, then "key value" lines (for bench/vs_colmap.sh).
#include "core/logging.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/colmap_model.h"
#include "io/project_io.h"
#include "simulation/truth.h"

#include <cmath>
#include <exception>
#include <iostream>
#include <map>
#include <string>

namespace aat {
namespace {

// A model camera as a square-pixel camera (see above).
struct SquareCamera {
  Camera camera;
  double row_scale = 1.0;  // fx / fy
  double cy_px = 0.0;      // COLMAP pixels
  // COLMAP pixel of the square camera's pixel.
  Eigen::Vector2d Unscale(const Eigen::Vector2d& colmap_px) const {
    return Eigen::Vector2d(colmap_px.x(),
                           cy_px + (colmap_px.y() - cy_px) / row_scale);
  }
};

SquareCamera MakeSquareCamera(const ColmapCamera& colmap_camera,
                              const Camera& nominal) {
  THROW_CHECK_GE(colmap_camera.params.size(), 3u);
  SquareCamera out;
  ColmapCamera square = colmap_camera;
  const bool two_focals = colmap_camera.model == "PINHOLE" ||
                          colmap_camera.model == "OPENCV" ||
                          colmap_camera.model == "FULL_OPENCV";
  if (two_focals) {
    out.row_scale = colmap_camera.params[0] / colmap_camera.params[1];
    out.cy_px = colmap_camera.params[3];
    square.params[1] = square.params[0];
  }
  out.camera = FromColmapCamera(square, nominal.pixel_pitch_mm);
  out.camera.camera_id = nominal.camera_id;
  out.camera.name = nominal.name;
  return out;
}

int Run(const std::string& project_path, const std::string& model_dir) {
  const Project project = LoadProject(project_path);
  const SimulationTruth truth = LoadSimulationTruth(project);
  const ColmapTextModel model = ReadColmapTextModel(model_dir);

  // The model's images and cameras in the project's ids.
  OrientedBlock block;
  std::map<ImageId, const SquareCamera*> camera_of_model_image;
  std::map<CameraId, SquareCamera> model_cameras;  // by model camera id
  std::map<CameraId, const SquareCamera*> camera_of_project_camera;
  int num_cameras_mismatched = 0;
  for (const auto& [id, image] : model.images) {
    const Image* project_image = project.FindImage(image.name);
    if (project_image == nullptr) continue;
    const Camera& nominal = project.CameraOf(*project_image);
    if (!model_cameras.count(image.camera_id)) {
      model_cameras[image.camera_id] =
          MakeSquareCamera(model.cameras.at(image.camera_id), nominal);
    }
    const SquareCamera& camera = model_cameras.at(image.camera_id);
    camera_of_model_image[id] = &camera;
    camera_of_project_camera.emplace(nominal.camera_id, &camera);
    block.eos[project_image->image_id] =
        FromColmapPose(image.qvec_wxyz, image.tvec);
    // One model camera per project camera (COLMAP's single_camera); a second
    // one would be dropped here, so it is counted.
    const auto [it, inserted] =
        block.cameras.emplace(nominal.camera_id, camera.camera);
    if (!inserted && it->second.Params() != camera.camera.Params()) {
      ++num_cameras_mismatched;
    }
  }

  // Points, tracks and reprojection errors.
  int64_t num_observations = 0;
  double sum_sq_px = 0.0;
  int64_t num_residuals = 0;
  for (const auto& [id, point] : model.points) {
    num_observations += static_cast<int64_t>(point.track.size());
    for (const auto& [image_id, index] : point.track) {
      const auto camera = camera_of_model_image.find(image_id);
      if (camera == camera_of_model_image.end()) continue;
      const ColmapModelImage& image = model.images.at(image_id);
      const ExteriorOrientation eo =
          FromColmapPose(image.qvec_wxyz, image.tvec);
      Eigen::Vector2d xy_mm;
      if (!camera->second->camera.Project(eo.CameraFromMapping(point.position),
                                          &xy_mm)) {
        continue;
      }
      const Eigen::Vector2d predicted = camera->second->Unscale(
          ColmapPixelFromImage(camera->second->camera, xy_mm));
      sum_sq_px += (predicted - image.points2d_px.at(index)).squaredNorm();
      ++num_residuals;
    }
  }
  const double reprojection_rms_px =
      num_residuals > 0 ? std::sqrt(sum_sq_px / (2.0 * num_residuals)) : 0.0;
  const double mean_track_length =
      model.points.empty()
          ? 0.0
          : static_cast<double>(num_observations) / model.points.size();

  Project true_project = WithTrueGroundPoints(project, truth);
  for (ImageMeasurement& m : true_project.measurements) {
    const Image& image = true_project.images.at(m.image_id - 1);
    const auto camera = camera_of_project_camera.find(image.camera_id);
    if (camera == camera_of_project_camera.end()) continue;
    // Row in COLMAP pixels of the nominal conversion (ImageFromPixel does
    // not depend on the principal point), rescaled, and back.
    const Camera& nominal = project.CameraOf(image);
    Eigen::Vector2d colmap_px = ColmapPixelFromImage(nominal, m.xy_mm);
    colmap_px.y() =
        camera->second->cy_px +
        (colmap_px.y() - camera->second->cy_px) * camera->second->row_scale;
    m.xy_mm = nominal.ImageFromPixel(colmap_px - Eigen::Vector2d(0.5, 0.5));
  }
  const CheckPointAccuracy icp =
      EvaluateCheckPoints(true_project, block, EvaluationOptions());
  const double icp_rms_xy_m = std::sqrt(
      0.5 * (icp.rms_m.x() * icp.rms_m.x() + icp.rms_m.y() * icp.rms_m.y()));

  std::cout << "model " << model_dir << ": " << block.eos.size() << " of "
            << project.images.size() << " images registered, "
            << model.points.size() << " points, mean track length "
            << mean_track_length << ", reprojection RMS " << reprojection_rms_px
            << " px; ICPs " << icp.num_points << " (failed " << icp.num_failed
            << "), RMS X/Y/Z " << icp.rms_m.transpose() << " m\n";
  if (num_cameras_mismatched > 0) {
    std::cout << "warning: " << num_cameras_mismatched
              << " images have a second camera of the same project camera; "
                 "the ICPs used the first\n";
  }
  std::cout << "images " << project.images.size() << "\n"
            << "registered_images " << block.eos.size() << "\n"
            << "points " << model.points.size() << "\n"
            << "observations " << num_observations << "\n"
            << "mean_track_length " << mean_track_length << "\n"
            << "reprojection_rms_px " << reprojection_rms_px << "\n"
            << "icp_points " << icp.num_points << "\n"
            << "icp_failed " << icp.num_failed << "\n"
            << "icp_rms_x_m " << icp.rms_m.x() << "\n"
            << "icp_rms_y_m " << icp.rms_m.y() << "\n"
            << "icp_rms_z_m " << icp.rms_m.z() << "\n"
            << "icp_rms_xy_m " << icp_rms_xy_m << std::endl;
  return 0;
}

}  // namespace
}  // namespace aat

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: " << argv[0] << " PROJECT.yaml MODEL_DIR\n";
    return 2;
  }
  try {
    return aat::Run(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "aat_model_accuracy: " << e.what() << "\n";
    return 1;
  }
}

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The datum of an image-based model (orientation/image_orientation.h): a
// spatial similarity transform X_mapping = s R X_model + t fitted to the
// GNSS antenna positions of the exposures or to ground control points
// intersected in the model (Umeyama 1991, "Least-squares estimation of
// transformation parameters between two point patterns", IEEE PAMI 13(4),
// as Eigen::umeyama implements it). Check points never enter it: the caller
// passes only the points it may use as control.
//
// Degenerate configurations are reported, never solved: fewer than three
// points, or points so nearly collinear that the rotation about their line
// is undetermined (smallest to largest singular value of the centred
// coordinates below min_spread_ratio). For a single flight line with
// attitudes the rotation comes from the attitudes instead
// (FitSimilarityWithRotations).

#include "core/camera.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace aat {

struct Similarity {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const {
    return scale * rotation * x + translation;
  }
  // Centre transformed, mapping_from_camera rotated by R.
  ExteriorOrientation Apply(const ExteriorOrientation& eo) const;
};

struct SimilarityFitOptions {
  // Points whose residual exceeds this after the fit are removed, worst
  // first, while more than three remain, m (> 0).
  double max_residual_m = 10.0;
  // Second to largest singular value of the centred target points below
  // this: collinear, rotation about the line undetermined.
  double min_spread_ratio = 0.02;
};

struct SimilarityFit {
  std::string failure;  // empty on success
  Similarity transform;
  std::vector<char> inlier;        // per correspondence
  std::vector<double> residual_m;  // per correspondence, |target - s R x - t|
  double rms_m = 0.0;              // over the inliers
  int num_inliers = 0;
  bool Success() const { return failure.empty(); }
};

// target ~ s R model + t over the correspondences (same length).
SimilarityFit FitSimilarity(const std::vector<Eigen::Vector3d>& model,
                            const std::vector<Eigen::Vector3d>& target,
                            const SimilarityFitOptions& options);

// As FitSimilarity with R given as the chordal mean of the rotations
// target_rotations[i] * model_rotations[i]^T (each a mapping_from_camera
// in both frames), and s, t fitted to the points; for collinear points.
SimilarityFit FitSimilarityWithRotations(
    const std::vector<Eigen::Vector3d>& model,
    const std::vector<Eigen::Vector3d>& target,
    const std::vector<Eigen::Matrix3d>& model_rotations,
    const std::vector<Eigen::Matrix3d>& target_rotations,
    const SimilarityFitOptions& options);

// A ground point intersected in a model frame from its image measurements.
struct IntersectedGroundPoint {
  PointId point_id = kInvalidPointId;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  int num_rays = 0;
  double max_angle_deg = 0.0;
};

// The ground points of `point_ids` with two or more measurements in images
// of `poses` (model frame), intersected by their rays through `cameras`
// (by camera id); points whose rays meet at less than min_angle_deg are
// left out.
std::vector<IntersectedGroundPoint> IntersectGroundPoints(
    const Project& project,
    const std::set<PointId>& point_ids,
    const std::map<ImageId, ExteriorOrientation>& poses,
    const std::map<CameraId, Camera>& cameras,
    double min_angle_deg = 1.0);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "orientation/datum.h"

#include "core/logging.h"
#include "core/units.h"
#include "matching/tracks.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace aat {

ExteriorOrientation Similarity::Apply(const ExteriorOrientation& eo) const {
  ExteriorOrientation out;
  out.center_in_mapping = Apply(eo.center_in_mapping);
  out.mapping_from_camera = rotation * eo.mapping_from_camera;
  return out;
}

namespace {

Eigen::Matrix3Xd Columns(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<char>& use) {
  int n = 0;
  for (char u : use) n += u ? 1 : 0;
  Eigen::Matrix3Xd m(3, n);
  int j = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (use[i]) m.col(j++) = points[i];
  }
  return m;
}

// Second to largest singular value of the centred points.
double SpreadRatio(const Eigen::Matrix3Xd& points) {
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
  const Eigen::Vector3d s = svd.singularValues();
  return s(0) > 0 ? s(1) / s(0) : 0.0;
}

// The worst-first outlier loop shared by both fits: `fit` fits the
// transform to the points in `use`.
template <typename Fit>
SimilarityFit RobustFit(const std::vector<Eigen::Vector3d>& model,
                        const std::vector<Eigen::Vector3d>& target,
                        const SimilarityFitOptions& options,
                        Fit fit) {
  THROW_CHECK_EQ(model.size(), target.size());
  SimilarityFit result;
  result.inlier.assign(model.size(), 1);
  result.residual_m.assign(model.size(), 0.0);
  if (model.size() < 3) {
    result.failure =
        "fewer than 3 points (" + std::to_string(model.size()) + ")";
    return result;
  }
  while (true) {
    if (!fit(result.inlier, &result.transform, &result.failure)) return result;
    int worst = -1;
    double worst_residual = 0.0, sum_sq = 0.0;
    result.num_inliers = 0;
    for (size_t i = 0; i < model.size(); ++i) {
      result.residual_m[i] =
          (target[i] - result.transform.Apply(model[i])).norm();
      if (!result.inlier[i]) continue;
      ++result.num_inliers;
      sum_sq += result.residual_m[i] * result.residual_m[i];
      if (result.residual_m[i] > worst_residual) {
        worst_residual = result.residual_m[i];
        worst = static_cast<int>(i);
      }
    }
    result.rms_m = std::sqrt(sum_sq / std::max(1, result.num_inliers));
    if (worst_residual <= options.max_residual_m || result.num_inliers <= 3) {
      return result;
    }
    result.inlier[worst] = 0;
  }
}

}  // namespace

SimilarityFit FitSimilarity(const std::vector<Eigen::Vector3d>& model,
                            const std::vector<Eigen::Vector3d>& target,
                            const SimilarityFitOptions& options) {
  return RobustFit(
      model,
      target,
      options,
      [&](const std::vector<char>& use,
          Similarity* transform,
          std::string* failure) {
        const Eigen::Matrix3Xd from = Columns(model, use);
        const Eigen::Matrix3Xd to = Columns(target, use);
        const double spread = std::min(SpreadRatio(from), SpreadRatio(to));
        if (spread < options.min_spread_ratio) {
          std::ostringstream s;
          s << "the points are collinear (spread ratio " << spread
            << "): the rotation about their line is undetermined";
          *failure = s.str();
          return false;
        }
        const Eigen::Matrix4d t = Eigen::umeyama(from, to, true);
        const Eigen::Matrix3d sr = t.topLeftCorner<3, 3>();
        transform->scale = std::cbrt(sr.determinant());
        transform->rotation = sr / transform->scale;
        transform->translation = t.topRightCorner<3, 1>();
        if (!(transform->scale > 0) || !transform->rotation.allFinite()) {
          *failure = "no finite similarity transform";
          return false;
        }
        return true;
      });
}

SimilarityFit FitSimilarityWithRotations(
    const std::vector<Eigen::Vector3d>& model,
    const std::vector<Eigen::Vector3d>& target,
    const std::vector<Eigen::Matrix3d>& model_rotations,
    const std::vector<Eigen::Matrix3d>& target_rotations,
    const SimilarityFitOptions& options) {
  THROW_CHECK_EQ(model_rotations.size(), target_rotations.size());
  // Chordal L2 mean: the rotation nearest to the sum (Hartley et al. 2013,
  // "Rotation averaging", IJCV 103).
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < model_rotations.size(); ++i) {
    sum += target_rotations[i] * model_rotations[i].transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) =
      (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d rotation =
      svd.matrixU() * d * svd.matrixV().transpose();
  return RobustFit(
      model,
      target,
      options,
      [&](const std::vector<char>& use,
          Similarity* transform,
          std::string* failure) {
        if (model_rotations.empty()) {
          *failure = "no rotations";
          return false;
        }
        const Eigen::Matrix3Xd from = Columns(model, use);
        const Eigen::Matrix3Xd to = Columns(target, use);
        const Eigen::Vector3d mf = from.rowwise().mean();
        const Eigen::Vector3d mt = to.rowwise().mean();
        const Eigen::Matrix3Xd rf = rotation * (from.colwise() - mf);
        const Eigen::Matrix3Xd ct = to.colwise() - mt;
        const double denominator = rf.squaredNorm();
        if (!(denominator > 0)) {
          *failure = "the points coincide: no scale";
          return false;
        }
        transform->rotation = rotation;
        transform->scale = (rf.cwiseProduct(ct)).sum() / denominator;
        transform->translation = mt - transform->scale * rotation * mf;
        if (!(transform->scale > 0)) {
          *failure = "the rotations and the points disagree (negative scale)";
          return false;
        }
        return true;
      });
}

std::vector<IntersectedGroundPoint> IntersectGroundPoints(
    const Project& project,
    const std::set<PointId>& point_ids,
    const std::map<ImageId, ExteriorOrientation>& poses,
    const std::map<CameraId, Camera>& cameras,
    double min_angle_deg) {
  std::map<PointId, std::vector<const ImageMeasurement*>> by_point;
  for (const ImageMeasurement& m : project.measurements) {
    if (point_ids.count(m.point_id) && poses.count(m.image_id))
      by_point[m.point_id].push_back(&m);
  }
  std::vector<IntersectedGroundPoint> points;
  for (const auto& [id, measurements] : by_point) {
    if (measurements.size() < 2) continue;
    std::vector<Eigen::Vector3d> centres, directions;
    for (const ImageMeasurement* m : measurements) {
      const Image& image = project.images.at(m->image_id - 1);
      const Camera& camera = cameras.at(image.camera_id);
      const ExteriorOrientation& eo = poses.at(m->image_id);
      centres.push_back(eo.center_in_mapping);
      directions.push_back(eo.mapping_from_camera *
                           camera.RayFromImage(m->xy_mm));
    }
    IntersectedGroundPoint point;
    point.point_id = id;
    point.num_rays = static_cast<int>(centres.size());
    for (size_t i = 0; i < directions.size(); ++i) {
      for (size_t j = i + 1; j < directions.size(); ++j) {
        point.max_angle_deg =
            std::max(point.max_angle_deg,
                     RadToDeg(std::acos(std::clamp(
                         directions[i].dot(directions[j]), -1.0, 1.0))));
      }
    }
    if (point.max_angle_deg < min_angle_deg) continue;
    if (!IntersectRays(centres, directions, &point.position)) continue;
    points.push_back(point);
  }
  return points;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/sensor_orientation_evaluation.h"

#include "core/logging.h"
#include "core/sensor_orientation.h"
#include "evaluation/y_parallax.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

namespace aat {

bool EvaluationOptions::Check() const {
  CHECK_OPTION(intersection.Check());
  for (const double t : y_parallax_thresholds_um) CHECK_OPTION_GT(t, 0.0);
  CHECK_OPTION_GE(min_model_tie_points, 1);
  return true;
}

void SummarizeCheckPoints(CheckPointAccuracy* accuracy) {
  const auto& points = accuracy->points;
  accuracy->num_points = static_cast<int>(points.size());
  accuracy->rms_m.setZero();
  accuracy->mean_m.setZero();
  accuracy->max_abs_m.setZero();
  accuracy->predicted_rms_m.setZero();
  if (points.empty()) return;
  int num_predicted = 0;
  for (const CheckPointError& p : points) {
    accuracy->rms_m += p.error_m.cwiseAbs2();
    accuracy->mean_m += p.error_m;
    accuracy->max_abs_m = accuracy->max_abs_m.cwiseMax(p.error_m.cwiseAbs());
    if (p.predicted_sigma_m.squaredNorm() > 0) {
      accuracy->predicted_rms_m += p.predicted_sigma_m.cwiseAbs2();
      ++num_predicted;
    }
  }
  const double n = static_cast<double>(points.size());
  accuracy->rms_m = (accuracy->rms_m / n).cwiseSqrt();
  accuracy->mean_m /= n;
  if (num_predicted > 0) {
    accuracy->predicted_rms_m =
        (accuracy->predicted_rms_m / num_predicted).cwiseSqrt();
  }
}

std::map<CameraId, Camera> CalibratedCameras(
    const Project& project, const SystemCalibration& calibration) {
  std::map<CameraId, Camera> cameras = project.cameras;
  for (auto& [id, camera] : cameras) {
    camera.SetParams(camera.Params() + calibration.InteriorCorrection(id));
  }
  return cameras;
}

OrientedBlock DirectSensorOrientation(const Project& project,
                                      const SystemCalibration& calibration) {
  OrientedBlock block;
  block.cameras = CalibratedCameras(project, calibration);
  const auto velocities = EstimateVelocities(project);
  for (const Image& image : project.images) {
    if (!image.gnss_imu.has_position || !image.gnss_imu.has_attitude) continue;
    const auto v = velocities.find(image.image_id);
    block.eos[image.image_id] = DirectGeoreference(
        project,
        calibration,
        image,
        v == velocities.end() ? Eigen::Vector3d::Zero() : v->second);
  }
  return block;
}

namespace {

// Accumulates one intersection into an accuracy record.
void AddIntersection(const GroundPoint& point,
                     const IntersectionResult& result,
                     int num_rays,
                     int model_index,
                     CheckPointAccuracy* accuracy,
                     double* weighted_square_sum) {
  if (!result.success) {
    ++accuracy->num_failed;
    return;
  }
  CheckPointError error;
  error.name = point.name;
  error.known_in_mapping = point.position_in_mapping;
  error.error_m = result.point_in_mapping - point.position_in_mapping;
  error.num_rays = num_rays;
  error.model_index = model_index;
  accuracy->points.push_back(error);
  accuracy->redundancy += result.redundancy;
  *weighted_square_sum += result.sigma0 * result.sigma0 * result.redundancy;
}

void FinishSigma0(double weighted_square_sum,
                  double image_sigma_mm,
                  CheckPointAccuracy* accuracy) {
  accuracy->sigma0_um =
      accuracy->redundancy > 0
          ? std::sqrt(weighted_square_sum / accuracy->redundancy) *
                image_sigma_mm * 1e3
          : 0.0;
  SummarizeCheckPoints(accuracy);
}

std::vector<const GroundPoint*> CheckPointsOf(const Project& project) {
  std::vector<const GroundPoint*> points;
  for (const GroundPoint& p : project.ground_points) {
    if (p.role == GroundPointRole::CHECK) points.push_back(&p);
  }
  return points;
}

}  // namespace

CheckPointAccuracy EvaluateCheckPoints(const Project& project,
                                       const OrientedBlock& block,
                                       const EvaluationOptions& options) {
  THROW_CHECK(options.Check());
  std::unordered_map<PointId, std::vector<const ImageMeasurement*>> by_point;
  for (const ImageMeasurement& m : project.measurements) {
    by_point[m.point_id].push_back(&m);
  }
  CheckPointAccuracy accuracy;
  double weighted_square_sum = 0.0;
  for (const GroundPoint* point : CheckPointsOf(project)) {
    std::vector<IntersectionRay> rays;
    for (const ImageMeasurement* m : by_point[point->point_id]) {
      const auto eo = block.eos.find(m->image_id);
      if (eo == block.eos.end()) continue;
      const Image& image = project.images.at(m->image_id - 1);
      IntersectionRay ray;
      ray.camera = &block.cameras.at(image.camera_id);
      ray.eo = eo->second;
      ray.xy_mm = m->xy_mm;
      ray.sigma_mm =
          m->sigma_mm > 0 ? m->sigma_mm : project.stochastic.image_sigma_mm;
      rays.push_back(ray);
    }
    if (rays.empty()) continue;  // not measured at all: not evaluated
    if (rays.size() < 2) {
      ++accuracy.num_failed;
      continue;
    }
    AddIntersection(*point,
                    IntersectRays(rays, options.intersection),
                    static_cast<int>(rays.size()),
                    -1,
                    &accuracy,
                    &weighted_square_sum);
  }
  FinishSigma0(
      weighted_square_sum, project.stochastic.image_sigma_mm, &accuracy);
  return accuracy;
}

StereoModelsReport EvaluateStereoModels(
    const Project& project,
    const OrientedBlock& block,
    const std::vector<ImageMeasurement>& tie_measurements,
    const EvaluationOptions& options) {
  THROW_CHECK(options.Check());
  // Measurements per image, keyed by point id, for ties and ground points.
  std::map<ImageId, std::map<PointId, Eigen::Vector2d>> ties, grounds;
  std::map<ImageId, std::map<PointId, double>> ground_sigma;
  for (const ImageMeasurement& m : tie_measurements) {
    ties[m.image_id][m.point_id] = m.xy_mm;
  }
  for (const ImageMeasurement& m : project.measurements) {
    grounds[m.image_id][m.point_id] = m.xy_mm;
    ground_sigma[m.image_id][m.point_id] =
        m.sigma_mm > 0 ? m.sigma_mm : project.stochastic.image_sigma_mm;
  }
  std::map<PointId, const GroundPoint*> check_points;
  for (const GroundPoint* p : CheckPointsOf(project)) {
    check_points[p->point_id] = p;
  }

  std::map<StripId, std::vector<const Image*>> strips;
  for (const Image& image : project.images) {
    if (block.eos.count(image.image_id))
      strips[image.strip_id].push_back(&image);
  }
  StereoModelsReport report;
  report.thresholds_um = options.y_parallax_thresholds_um;
  report.share_above.assign(report.thresholds_um.size(), 0.0);
  double weighted_square_sum = 0.0;
  double parallax_sum = 0.0;
  for (auto& [strip_id, images] : strips) {
    std::sort(images.begin(), images.end(), [](const Image* a, const Image* b) {
      return a->time_s < b->time_s;
    });
    for (size_t i = 0; i + 1 < images.size(); ++i) {
      const Image& left = *images[i];
      const Image& right = *images[i + 1];
      StereoModel model;
      model.strip_id = strip_id;
      model.left = left.image_id;
      model.right = right.image_id;
      const ExteriorOrientation& eo_left = block.eos.at(left.image_id);
      const ExteriorOrientation& eo_right = block.eos.at(right.image_id);
      const Camera& cam_left = block.cameras.at(left.camera_id);
      const Camera& cam_right = block.cameras.at(right.camera_id);
      const int model_index = static_cast<int>(report.models.size());

      std::vector<Eigen::Vector2d> xy_left, xy_right;
      const auto& ties_left = ties[left.image_id];
      const auto& ties_right = ties[right.image_id];
      for (const auto& [point_id, xy] : ties_left) {
        const auto other = ties_right.find(point_id);
        if (other == ties_right.end()) continue;
        xy_left.push_back(xy);
        xy_right.push_back(other->second);
      }
      model.num_tie_points = static_cast<int>(xy_left.size());
      if (model.num_tie_points >= options.min_model_tie_points) {
        model.rms_y_parallax_um =
            1e3 *
            RmsYParallax(
                cam_left, eo_left, xy_left, cam_right, eo_right, xy_right);
        parallax_sum += *model.rms_y_parallax_um;
        ++report.num_models_with_parallax;
        for (size_t t = 0; t < report.thresholds_um.size(); ++t) {
          if (*model.rms_y_parallax_um > report.thresholds_um[t]) {
            report.share_above[t] += 1.0;
          }
        }
      }

      const auto& grounds_left = grounds[left.image_id];
      const auto& grounds_right = grounds[right.image_id];
      for (const auto& [point_id, xy] : grounds_left) {
        const auto cp = check_points.find(point_id);
        const auto other = grounds_right.find(point_id);
        if (cp == check_points.end() || other == grounds_right.end()) continue;
        std::vector<IntersectionRay> rays(2);
        rays[0].camera = &cam_left;
        rays[0].eo = eo_left;
        rays[0].xy_mm = xy;
        rays[0].sigma_mm = ground_sigma[left.image_id][point_id];
        rays[1].camera = &cam_right;
        rays[1].eo = eo_right;
        rays[1].xy_mm = other->second;
        rays[1].sigma_mm = ground_sigma[right.image_id][point_id];
        AddIntersection(*cp->second,
                        IntersectRays(rays, options.intersection),
                        2,
                        model_index,
                        &report.check_points,
                        &weighted_square_sum);
        ++model.num_check_points;
      }
      report.models.push_back(model);
    }
  }
  if (report.num_models_with_parallax > 0) {
    report.sigma0_rel_um = parallax_sum / report.num_models_with_parallax;
    for (double& share : report.share_above) {
      share /= report.num_models_with_parallax;
    }
  }
  FinishSigma0(weighted_square_sum,
               project.stochastic.image_sigma_mm,
               &report.check_points);
  return report;
}

OrientedBlock BlockOf(const BundleAdjustmentResult& result) {
  OrientedBlock block;
  block.cameras = result.cameras;
  for (const AdjustedImage& image : result.images) {
    block.eos[image.image_id] = image.eo;
  }
  return block;
}

CheckPointAccuracy EvaluateAdjustedCheckPoints(
    const Project& project,
    const BundleAdjustmentResult& result,
    const EvaluationOptions& options) {
  CheckPointAccuracy accuracy =
      EvaluateCheckPoints(project, BlockOf(result), options);
  std::map<std::string, const CheckPointPrediction*> predictions;
  for (const CheckPointPrediction& p : result.check_points) {
    predictions[p.name] = &p;
  }
  for (CheckPointError& error : accuracy.points) {
    const auto it = predictions.find(error.name);
    if (it != predictions.end() && it->second->covariance) {
      error.predicted_sigma_m = it->second->covariance->diagonal().cwiseSqrt();
    }
  }
  SummarizeCheckPoints(&accuracy);
  return accuracy;
}

void TieCalibrationToPrior(const std::map<std::string, double>& sigma_of,
                           BundleAdjustmentConfig* config) {
  auto tie = [&](const std::vector<std::string>& names,
                 ParameterGroupConfig* group) {
    std::vector<double> sigma;
    for (const std::string& name : names) {
      const auto it = sigma_of.find(name);
      if (it == sigma_of.end() || !(it->second > 0)) return;
      sigma.push_back(it->second);
    }
    group->mode = ParameterMode::PRIOR;
    group->sigma = sigma;
  };
  tie({"boresight_roll", "boresight_pitch", "boresight_yaw"},
      &config->boresight);
  tie({"gnss_shift_x", "gnss_shift_y", "gnss_shift_z"}, &config->gnss_shift);
  tie({"dc"}, &config->camera_constant);
  tie({"dx0", "dy0"}, &config->principal_point);
}

void HoldCalibrationWithCovariance(const std::vector<std::string>& names,
                                   const Eigen::VectorXd& sigma,
                                   const Eigen::MatrixXd& correlation,
                                   BundleAdjustmentConfig* config) {
  THROW_CHECK_EQ(static_cast<int>(names.size()), sigma.size());
  THROW_CHECK_EQ(correlation.rows(), sigma.size());
  THROW_CHECK_EQ(correlation.cols(), sigma.size());
  std::map<std::string, double> sigma_of;
  std::vector<int> kept;
  for (size_t i = 0; i < names.size(); ++i) {
    sigma_of[names[i]] = sigma[i];
    if (names[i].rfind("strip", 0) != 0 && sigma[i] > 0)
      kept.push_back(static_cast<int>(i));
  }
  TieCalibrationToPrior(sigma_of, config);
  BundleAdjustmentConfig::CalibrationPrior prior;
  const int n = static_cast<int>(kept.size());
  prior.covariance.resize(n, n);
  for (int a = 0; a < n; ++a) {
    prior.names.push_back(names[kept[a]]);
    for (int b = 0; b < n; ++b) {
      prior.covariance(a, b) =
          sigma[kept[a]] * sigma[kept[b]] * correlation(kept[a], kept[b]);
    }
  }
  if (n > 0) config->calibration_prior = prior;
}

}  // namespace aat

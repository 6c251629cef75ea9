// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/initial_values.h"

#include "adjustment/adjustment_state.h"
#include "adjustment/intersection.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"

#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace aat {
namespace internal {

bool HasDatum(const AdjustmentState& state) {
  int gnss = 0, gcps = 0;
  for (const Observation& obs : state.observations) {
    if (obs.group == ObservationGroup::GNSS) ++gnss;
    if (obs.group == ObservationGroup::GCP) ++gcps;
  }
  return gnss >= 2 || gcps >= 3;
}

ExteriorOrientation InitialOrientation(const AdjustmentState& state,
                                       const ImageBlock& image,
                                       const SystemCalibration& calibration) {
  return DirectGeoreference(
      state.project, calibration, *image.image, image.velocity);
}

void InitializeOrientations(AdjustmentState* state) {
  for (ImageBlock& image : state->images) {
    ExteriorOrientation eo;
    if (image.initial) {
      eo = *image.initial;
    } else if (image.image->gnss_imu.has_position &&
               image.image->gnss_imu.has_attitude) {
      eo = InitialOrientation(*state, image, state->calibration);
    }
    for (int i = 0; i < 3; ++i) image.center[i] = eo.center_in_mapping[i];
    EigenQuaternionFromRotation(eo.mapping_from_camera, image.rotation);
  }
}

double ScoreMounting(const AdjustmentState& state,
                     const Eigen::Matrix3d& body_from_camera,
                     const std::vector<std::vector<int>>& sample_observations) {
  SystemCalibration calibration = state.calibration;
  calibration.boresight_rpy_rad = BoresightFromMounting(
      state.project.nominal_body_from_camera, body_from_camera);
  std::unordered_map<int, ExteriorOrientation> eos;
  std::vector<Camera> cameras;
  for (const CameraBlock& block : state.cameras) {
    Camera camera = block.certificate;
    camera.SetParams(block.a_priori);
    cameras.push_back(camera);
  }
  std::vector<double> scores;
  for (const std::vector<int>& point_observations : sample_observations) {
    std::vector<IntersectionRay> rays;
    for (int k : point_observations) {
      const Observation& obs = state.observations[k];
      const ImageBlock& image = state.images[obs.image];
      if (!image.image->gnss_imu.has_position ||
          !image.image->gnss_imu.has_attitude) {
        continue;
      }
      auto it = eos.find(obs.image);
      if (it == eos.end()) {
        it = eos.emplace(obs.image,
                         InitialOrientation(state, image, calibration))
                 .first;
      }
      IntersectionRay ray;
      ray.camera = &cameras[image.camera];
      ray.eo = it->second;
      ray.xy_mm = obs.value.head<2>();
      ray.sigma_mm = obs.sigma[0];
      rays.push_back(ray);
    }
    if (rays.size() < 2) continue;
    Eigen::Vector3d x;
    double score = 1e6;
    if (IntersectRaysLinear(rays, &x)) {
      double sum = 0.0;
      bool ok = true;
      for (const IntersectionRay& ray : rays) {
        Eigen::Vector2d xy;
        if (!ray.camera->Project(ray.eo.CameraFromMapping(x), &xy)) {
          ok = false;
          break;
        }
        sum += (xy - ray.xy_mm).squaredNorm();
      }
      if (ok) score = std::sqrt(sum / rays.size());
    }
    scores.push_back(score);
  }
  if (scores.empty()) return 1e6;
  std::nth_element(
      scores.begin(), scores.begin() + scores.size() / 2, scores.end());
  return scores[scores.size() / 2];
}

void SearchBoresightYaw(AdjustmentState* state) {
  // Sample: the points with the most rays (at least 3 where possible).
  std::vector<int> rays(state->points.size(), 0);
  for (const Observation& obs : state->observations) {
    if (obs.point >= 0 && obs.size == 2) ++rays[obs.point];
  }
  std::vector<int> order;
  for (size_t p = 0; p < state->points.size(); ++p) {
    if (rays[p] >= 2) order.push_back(static_cast<int>(p));
  }
  if (order.size() < 5) return;
  std::stable_sort(order.begin(), order.end(), [&rays](int a, int b) {
    return rays[a] > rays[b];
  });
  // Spread the sample over the block rather than taking one corner.
  std::vector<int> sample;
  const size_t step = std::max<size_t>(1, order.size() / 300);
  for (size_t i = 0; i < order.size() && sample.size() < 300; i += step) {
    sample.push_back(order[i]);
  }
  std::unordered_map<int, int> sample_index;
  for (size_t i = 0; i < sample.size(); ++i)
    sample_index[sample[i]] = static_cast<int>(i);
  std::vector<std::vector<int>> sample_observations(sample.size());
  for (size_t k = 0; k < state->observations.size(); ++k) {
    const Observation& obs = state->observations[k];
    if (obs.point < 0 || obs.size != 2) continue;
    const auto it = sample_index.find(obs.point);
    if (it != sample_index.end())
      sample_observations[it->second].push_back(static_cast<int>(k));
  }

  const Eigen::Matrix3d nominal = state->project.nominal_body_from_camera;
  const Eigen::Vector3d a_priori = state->calibration.boresight_rpy_rad;
  auto mounting_for = [&](double yaw_offset) {
    return BodyFromCamera(nominal,
                          a_priori + Eigen::Vector3d(0.0, 0.0, yaw_offset));
  };
  const double base_score =
      ScoreMounting(*state, mounting_for(0.0), sample_observations);
  const double step_rad = state->options.boresight_search_step_rad;
  double best_offset = 0.0, best_score = base_score;
  const int n = static_cast<int>(std::ceil(2.0 * kPi / step_rad));
  for (int k = 1; k < n; ++k) {
    const double offset = WrapAngle(k * step_rad);
    const double score =
        ScoreMounting(*state, mounting_for(offset), sample_observations);
    if (score < best_score) {
      best_score = score;
      best_offset = offset;
    }
  }
  // Refine on a grid ten times finer around the best candidate.
  const double center = best_offset;
  for (int k = -10; k <= 10; ++k) {
    if (k == 0) continue;
    const double offset = WrapAngle(center + k * step_rad / 10.0);
    const double score =
        ScoreMounting(*state, mounting_for(offset), sample_observations);
    if (score < best_score) {
      best_score = score;
      best_offset = offset;
    }
  }
  if (best_offset != 0.0 && best_score < 0.5 * base_score) {
    state->calibration.boresight_rpy_rad =
        a_priori + Eigen::Vector3d(0, 0, best_offset);
    state->calibration.boresight_rpy_rad.z() =
        WrapAngle(state->calibration.boresight_rpy_rad.z());
    EigenQuaternionFromRotation(
        BodyFromCameraOf(state->project, state->calibration), state->mounting);
    state->summary.initial_boresight_yaw_rad =
        state->calibration.boresight_rpy_rad.z();
    LOG(INFO) << "adjustment: boresight yaw search moved the initial yaw by "
              << RadToDeg(best_offset) << " deg (median intersection residual "
              << base_score * 1e3 << " -> " << best_score * 1e3 << " um)";
  }
}

void UpdatePointActivity(AdjustmentState* state, const std::string& stage) {
  for (PointBlock& point : state->points) point.num_rays = 0;
  std::vector<int> last_ray(state->points.size(), -1);
  for (size_t k = 0; k < state->observations.size(); ++k) {
    const Observation& obs = state->observations[k];
    if (obs.pass.active && obs.point >= 0 && obs.size == 2 &&
        state->points[obs.point].active) {
      ++state->points[obs.point].num_rays;
      last_ray[obs.point] = static_cast<int>(k);
    }
  }
  for (size_t p = 0; p < state->points.size(); ++p) {
    PointBlock& point = state->points[p];
    if (!point.active) continue;
    const bool needs_two = point.kind != AdjustedPointKind::CONTROL;
    if ((needs_two && point.num_rays < 2) || point.num_rays == 0) {
      point.active = false;
      if (point.kind != AdjustedPointKind::CONTROL)
        ++state->summary.num_dropped_points;
      // A tie point left with one ray after a rejection: the error cannot be
      // attributed to either ray (two rays have one redundant coordinate), so
      // the remaining ray is listed as removed too.
      if (!stage.empty() && last_ray[p] >= 0) {
        Observation& obs = state->observations[last_ray[p]];
        obs.pass.active = false;
        int component = 0;
        RejectedObservation rejected;
        rejected.group = obs.group;
        rejected.image = state->ObservationImage(obs);
        rejected.point = state->ObservationPoint(obs);
        rejected.normalized_residual =
            obs.pass.whitened.head<2>().cwiseAbs().maxCoeff(&component);
        rejected.normalized_residual = obs.pass.whitened[component];
        rejected.component = component;
        rejected.stage = stage + " (last ray of its point)";
        state->summary.rejected.push_back(rejected);
      }
    }
  }
}

void InitializePoints(AdjustmentState* state) {
  std::vector<Camera> cameras;
  for (const CameraBlock& block : state->cameras) {
    Camera camera = block.certificate;
    camera.SetParams(block.a_priori);
    cameras.push_back(camera);
  }
  std::vector<std::vector<int>> obs_of_point(state->points.size());
  for (size_t k = 0; k < state->observations.size(); ++k) {
    const Observation& obs = state->observations[k];
    if (obs.point >= 0 && obs.size == 2) obs_of_point[obs.point].push_back(k);
  }
  IntersectionOptions intersection;
  intersection.min_angle_rad = state->options.min_intersection_angle_rad;
  for (size_t p = 0; p < state->points.size(); ++p) {
    PointBlock& point = state->points[p];
    if (point.kind == AdjustedPointKind::CONTROL) continue;
    std::vector<IntersectionRay> rays;
    for (int k : obs_of_point[p]) {
      const Observation& obs = state->observations[k];
      const ImageBlock& image = state->images[obs.image];
      IntersectionRay ray;
      ray.camera = &cameras[image.camera];
      ray.eo =
          OrientationAtRow(image, cameras[image.camera], obs.value.head<2>());
      ray.xy_mm = obs.value.head<2>();
      ray.sigma_mm = obs.sigma[0];
      rays.push_back(ray);
    }
    const IntersectionResult result = IntersectRays(rays, intersection);
    if (!result.success) {
      point.active = false;
      ++state->summary.num_dropped_points;
      continue;
    }
    for (int i = 0; i < 3; ++i) point.xyz[i] = result.point_in_mapping[i];
  }
}

void IntersectCheckPoints(AdjustmentState* state) {
  std::vector<Camera> cameras;
  for (const CameraBlock& camera : state->cameras) {
    Camera c = camera.certificate;
    c.SetParams(Eigen::Map<const Eigen::Matrix<double, kNumCameraParams, 1>>(
        camera.params));
    cameras.push_back(c);
  }
  for (CheckPointBlock& check : state->check_points) {
    check.intersected = false;
    check.covariance_valid = false;
    if (check.rays.size() < 2) continue;
    std::vector<IntersectionRay> rays;
    for (const CheckRay& r : check.rays) {
      const ImageBlock& image = state->images[r.image];
      IntersectionRay ray;
      ray.camera = &cameras[image.camera];
      ray.eo = OrientationAtRow(image, cameras[image.camera], r.xy_mm);
      ray.xy_mm = r.xy_mm;
      ray.sigma_mm = r.sigma_mm;
      rays.push_back(ray);
    }
    const IntersectionResult result = IntersectRays(rays);
    if (!result.success) continue;
    check.xyz = result.point_in_mapping;
    check.intersected = true;
  }
}

int CheckConnectivity(AdjustmentState* state) {
  const int num_images = static_cast<int>(state->images.size());
  if (num_images == 0) return 0;
  // Union-find over images; a point links every image that observes it.
  std::vector<int> parent(num_images);
  for (int i = 0; i < num_images; ++i) parent[i] = i;
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<int> first_image_of_point(state->points.size(), -1);
  for (const Observation& obs : state->observations) {
    if (obs.image < 0 || obs.point < 0) continue;
    int& first = first_image_of_point[obs.point];
    if (first < 0) {
      first = obs.image;
    } else {
      parent[find(obs.image)] = find(first);
    }
  }
  // The parts in order of their first image; what each has of a datum.
  struct Part {
    std::vector<int> images;
    int gnss = 0, gnss_and_imu = 0, gcps = 0, held = 0;
  };
  std::vector<Part> parts;
  std::vector<int> part_of_root(num_images, -1);
  std::vector<int> part_of_image(num_images);
  for (int i = 0; i < num_images; ++i) {
    int& part = part_of_root[find(i)];
    if (part < 0) {
      part = static_cast<int>(parts.size());
      parts.emplace_back();
    }
    part_of_image[i] = part;
    parts[part].images.push_back(i);
    parts[part].held += state->images[i].constant;
  }
  if (parts.size() < 2) return static_cast<int>(parts.size());
  std::vector<unsigned char> has_gnss(num_images, 0), has_imu(num_images, 0);
  for (const Observation& obs : state->observations) {
    if (obs.group == ObservationGroup::GNSS) has_gnss[obs.image] = 1;
    if (obs.group == ObservationGroup::IMU) has_imu[obs.image] = 1;
    if (obs.group == ObservationGroup::GCP &&
        first_image_of_point[obs.point] >= 0) {
      ++parts[part_of_image[first_image_of_point[obs.point]]].gcps;
    }
  }
  for (int i = 0; i < num_images; ++i) {
    parts[part_of_image[i]].gnss += has_gnss[i];
    parts[part_of_image[i]].gnss_and_imu += has_gnss[i] && has_imu[i];
  }
  auto names_of = [&](const Part& part) {
    constexpr size_t kMaxNames = 6;
    std::string names;
    for (size_t k = 0; k < part.images.size() && k < kMaxNames; ++k) {
      if (k > 0) names += ", ";
      names += state->images[part.images[k]].image->name;
    }
    if (part.images.size() > kMaxNames) names += ", ...";
    return std::to_string(part.images.size()) +
           (part.images.size() == 1 ? " image (" : " images (") + names + ")";
  };
  std::string list;
  for (size_t p = 0; p < parts.size(); ++p) {
    list += (p > 0 ? "; part " : "part ") + std::to_string(p + 1) + ": " +
            names_of(parts[p]);
  }
  const std::string warning =
      "the block falls into " + std::to_string(parts.size()) +
      " parts that no tie or control point connects, their relative "
      "orientation resting on GNSS/IMU alone: " +
      list;
  state->summary.warnings.push_back(warning);
  LOG(WARNING) << "adjustment: " << warning;
  for (size_t p = 0; p < parts.size(); ++p) {
    const Part& part = parts[p];
    if (part.held > 0 || part.gnss_and_imu > 0 || part.gnss >= 2 ||
        part.gcps >= 3) {
      continue;
    }
    state->Degenerate("part " + std::to_string(p + 1) + " of the block, " +
                      names_of(part) +
                      ", has no datum of its own (no image with GNSS and "
                      "IMU, fewer than two with GNSS, fewer than three "
                      "control points)");
  }
  return static_cast<int>(parts.size());
}

void CheckDatumGeometry(AdjustmentState* state) {
  for (const ImageBlock& image : state->images) {
    if (image.constant) return;
  }
  std::vector<Eigen::Vector3d> points;
  double sum_sigma = 0.0;
  int num_gnss = 0, num_gcps = 0;
  for (const Observation& obs : state->observations) {
    if (obs.group == ObservationGroup::IMU) return;
    if (obs.group != ObservationGroup::GNSS &&
        obs.group != ObservationGroup::GCP) {
      continue;
    }
    (obs.group == ObservationGroup::GNSS ? num_gnss : num_gcps)++;
    points.push_back(obs.value);
    sum_sigma += obs.sigma.head<2>().mean();
  }
  if (points.size() < 2) return;  // HasDatum's case
  const double n = static_cast<double>(points.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= n;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    scatter += (p - mean) * (p - mean).transpose();
  }
  // Eigenvalues in increasing order: the largest is along the line.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter / n);
  const Eigen::Vector3d lambda = eigen.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector3d axis = eigen.eigenvectors().col(2);
  double lowest = 0.0, highest = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const double t = axis.dot(p - mean);
    lowest = std::min(lowest, t);
    highest = std::max(highest, t);
  }
  const double length_m = highest - lowest;
  const double across_m = std::sqrt(lambda[0] + lambda[1]);  // RMS
  const double sigma_m = sum_sigma / n;
  const double rotation_sigma_rad =
      across_m > 0.0 ? sigma_m / (across_m * std::sqrt(n))
                     : std::numeric_limits<double>::infinity();
  if (rotation_sigma_rad <= kMaxDatumRotationSigmaRad) return;
  state->Degenerate(
      "the datum lies on a line: " + std::to_string(num_gnss) +
      " GNSS positions and " + std::to_string(num_gcps) +
      " control points along " + FormatDouble(length_m, 0) + " m, " +
      FormatDouble(across_m, 3) + " m RMS across it (position sigma " +
      FormatDouble(sigma_m, 3) + " m), and no IMU attitude: the block's " +
      "rotation about that line is not determined (sigma " +
      (RadToDeg(rotation_sigma_rad) >= 10.0
           ? std::string("over 10 deg")
           : "about " + FormatDouble(RadToDeg(rotation_sigma_rad), 1) +
                 " deg") +
      "); add attitudes, a strip beside it or control points off the line");
}

void CheckSeparability(AdjustmentState* state) {
  int num_gcps = 0;
  for (const Observation& obs : state->observations) {
    if (obs.group == ObservationGroup::GCP) ++num_gcps;
  }
  if (state->config.gnss_shift.mode == ParameterMode::FREE && num_gcps == 0) {
    state->Degenerate(
        "gnss_shift is free but there are no control points: the shift is "
        "not separable from the block position");
  }
  if (state->config.time_offset.IsEstimated()) {
    bool moving = false;
    for (const ImageBlock& image : state->images)
      moving |= image.velocity.norm() > 0;
    if (!moving)
      state->Degenerate("time_offset is free but no image has a velocity");
  }
}

}  // namespace internal
}  // namespace aat

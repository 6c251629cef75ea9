// SPDX-License-Identifier: BSD-3-Clause
#include "orientation/image_orientation.h"

#include "core/logging.h"
#include "core/units.h"

#include <Eigen/Geometry>
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <set>
#include <sstream>

namespace aat {

bool ImageOrientationOptions::Check() const {
  return min_pair_matches >= 5 && max_initial_candidates >= 1 &&
         min_initial_angle_deg > 0 && max_reprojection_error_px > 0 &&
         min_triangulation_angle_deg >= 0 && min_triangulation_angle_deg < 90 &&
         min_registration_inliers >= 4 && min_registration_inlier_share >= 0 &&
         min_registration_inlier_share <= 1 && ransac_iterations >= 1 &&
         camera_constant_prior_share > 0 && distortion_prior_sigma > 0 &&
         bundle_growth_factor > 1 && max_bundle_iterations >= 1 &&
         num_threads >= 1;
}

std::string ImageOrientationResult::BriefReport() const {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::fixed << std::setprecision(2);
  if (!Success()) {
    s << "image orientation failed: " << failure;
    return s.str();
  }
  s << poses.size() << " images registered, " << unregistered.size()
    << " not; initial pair " << initial_image1 << "/" << initial_image2
    << " (median angle " << std::setprecision(1) << initial_median_angle_deg
    << " deg); " << points.size() << " points, mean track length "
    << std::setprecision(2) << mean_track_length << ", RMS "
    << rms_reprojection_error_px << " px; " << num_bundle_adjustments
    << " bundle adjustments";
  return s.str();
}

namespace {

const Eigen::Matrix3d kCvFromCamera =
    Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();

// Pixel scale of a camera: mm per px and the camera constant in px.
double ConstantPx(const Camera& camera) {
  return camera.camera_constant_mm / camera.pixel_pitch_mm;
}

// Reprojection residual of one observation, px: pose (quaternion x, y, z, w
// of mapping_from_camera; centre), point, camera parameters.
struct ReprojectionFunctor {
  ReprojectionFunctor(const Eigen::Vector2d& xy_mm, double pitch_mm)
      : xy_mm(xy_mm), pitch_mm(pitch_mm) {}
  template <typename T>
  bool operator()(
      const T* q, const T* c, const T* x, const T* params, T* residual) const {
    // P = R^T (X - C): rotate by the conjugate quaternion.
    const T d[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    const T q_conj[4] = {q[3], -q[0], -q[1], -q[2]};  // w, x, y, z
    T p[3];
    ceres::UnitQuaternionRotatePoint(q_conj, d, p);
    T xy[2];
    if (!ProjectWithParams(params, p, xy)) {
      residual[0] = T(0);
      residual[1] = T(0);
      return true;
    }
    residual[0] = (xy[0] - T(xy_mm.x())) / T(pitch_mm);
    residual[1] = (xy[1] - T(xy_mm.y())) / T(pitch_mm);
    return true;
  }
  Eigen::Vector2d xy_mm;
  double pitch_mm;
};

// Weak prior of one camera parameter.
struct ParamPriorFunctor {
  ParamPriorFunctor(int index, double value, double sigma)
      : index(index), value(value), sigma(sigma) {}
  template <typename T>
  bool operator()(const T* params, T* residual) const {
    residual[0] = (params[index] - T(value)) / T(sigma);
    return true;
  }
  int index;
  double value;
  double sigma;
};

struct Pose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // mapping_from_camera
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  ExteriorOrientation Eo() const {
    ExteriorOrientation eo;
    eo.center_in_mapping = c;
    eo.mapping_from_camera = q.toRotationMatrix();
    return eo;
  }
};

class IncrementalOrientation {
 public:
  IncrementalOrientation(const std::map<ImageId, OrientationImage>& images,
                         const std::vector<PairMatches>& pairs,
                         const ImageOrientationOptions& options)
      : images_(images), pairs_(pairs), options_(options) {}

  ImageOrientationResult Run();

 private:
  struct Track {
    std::vector<TrackElement> elements;
    std::vector<char> active;  // element used as an observation
    bool has_point = false;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
  };

  const Camera& CameraOf(ImageId id) const {
    return cameras_.at(images_.at(id).camera->camera_id);
  }
  // Image coordinates (mm) of a keypoint and its undistorted ray (camera
  // frame, unit, pointing away from the camera).
  Eigen::Vector2d Xy(ImageId id, uint32_t index) const {
    const Keypoint& k = images_.at(id).keypoints->at(index);
    return CameraOf(id).ImageFromPixel(k.Pixel());
  }
  Eigen::Vector3d Ray(ImageId id, uint32_t index) const {
    return CameraOf(id).RayFromImage(Xy(id, index));
  }
  static cv::Point2d Normalised(const Eigen::Vector3d& ray) {
    const Eigen::Vector3d cv = kCvFromCamera * ray;
    return cv::Point2d(cv.x() / cv.z(), cv.y() / cv.z());
  }
  double ErrorPx(ImageId id, uint32_t index, const Eigen::Vector3d& x) const;
  double ThresholdNormalised(ImageId id) const {
    return options_.max_reprojection_error_px / ConstantPx(CameraOf(id));
  }

  bool InitialPair(const std::vector<PairMatches>& pairs);
  bool RegisterNext();
  // Triangulates the tracks without a point that have two or more
  // registered elements; adds the registered elements of triangulated tracks
  // that are not yet active when they fit.
  void Triangulate();
  bool TriangulateTrack(Track* track) const;
  void Bundle();
  void FilterObservations();

  const std::map<ImageId, OrientationImage>& images_;
  const std::vector<PairMatches>& pairs_;
  const ImageOrientationOptions& options_;
  std::map<CameraId, Camera> cameras_;           // as estimated
  std::map<CameraId, Camera> a_priori_cameras_;  // as given
  std::vector<Track> tracks_;
  // Per image: (track index, element index) of its observations.
  std::map<ImageId, std::vector<std::pair<int, int>>> image_tracks_;
  std::map<ImageId, Pose> poses_;
  std::set<ImageId> failed_;
  ImageOrientationResult result_;
  size_t registered_at_last_bundle_ = 0;
};

double IncrementalOrientation::ErrorPx(ImageId id,
                                       uint32_t index,
                                       const Eigen::Vector3d& x) const {
  const Camera& camera = CameraOf(id);
  const Eigen::Vector3d p = poses_.at(id).Eo().CameraFromMapping(x);
  Eigen::Vector2d xy;
  if (!camera.Project(p, &xy)) return std::numeric_limits<double>::infinity();
  return (xy - Xy(id, index)).norm() / camera.pixel_pitch_mm;
}

bool IncrementalOrientation::TriangulateTrack(Track* track) const {
  std::vector<int> use;
  for (size_t e = 0; e < track->elements.size(); ++e) {
    if (poses_.count(track->elements[e].image_id))
      use.push_back(static_cast<int>(e));
  }
  if (use.size() < 2) return false;
  // Drop the worst observation while the rest has two or more rays.
  while (use.size() >= 2) {
    std::vector<Eigen::Vector3d> centres, directions;
    for (int e : use) {
      const TrackElement& el = track->elements[e];
      const Pose& pose = poses_.at(el.image_id);
      centres.push_back(pose.c);
      directions.push_back(pose.q * Ray(el.image_id, el.point2d_index));
    }
    Eigen::Vector3d x;
    if (!IntersectRays(centres, directions, &x)) return false;
    double max_angle = 0.0;
    for (size_t i = 0; i < directions.size(); ++i) {
      for (size_t j = i + 1; j < directions.size(); ++j) {
        max_angle = std::max(
            max_angle,
            std::acos(std::clamp(directions[i].dot(directions[j]), -1.0, 1.0)));
      }
    }
    if (RadToDeg(max_angle) < options_.min_triangulation_angle_deg)
      return false;
    int worst = -1;
    double worst_error = 0.0;
    for (size_t i = 0; i < use.size(); ++i) {
      const TrackElement& el = track->elements[use[i]];
      const double error = ErrorPx(el.image_id, el.point2d_index, x);
      if (error > worst_error) {
        worst_error = error;
        worst = static_cast<int>(i);
      }
    }
    if (worst_error <= options_.max_reprojection_error_px) {
      track->has_point = true;
      track->x = x;
      std::fill(track->active.begin(), track->active.end(), 0);
      for (int e : use) track->active[e] = 1;
      return true;
    }
    use.erase(use.begin() + worst);
  }
  return false;
}

void IncrementalOrientation::Triangulate() {
  for (Track& track : tracks_) {
    if (!track.has_point) {
      TriangulateTrack(&track);
      continue;
    }
    for (size_t e = 0; e < track.elements.size(); ++e) {
      const TrackElement& el = track.elements[e];
      if (track.active[e] || !poses_.count(el.image_id)) continue;
      if (ErrorPx(el.image_id, el.point2d_index, track.x) <=
          options_.max_reprojection_error_px) {
        track.active[e] = 1;
      }
    }
  }
}

bool IncrementalOrientation::InitialPair(
    const std::vector<PairMatches>& pairs) {
  std::vector<const PairMatches*> candidates;
  for (const PairMatches& p : pairs) candidates.push_back(&p);
  std::sort(candidates.begin(),
            candidates.end(),
            [](const PairMatches* a, const PairMatches* b) {
              return a->matches.size() > b->matches.size();
            });
  if (candidates.size() > static_cast<size_t>(options_.max_initial_candidates))
    candidates.resize(options_.max_initial_candidates);
  struct Candidate {
    const PairMatches* pair = nullptr;
    Pose pose2;
    int inliers = 0;
    double median_angle_deg = 0.0;
  };
  Candidate best;
  double best_score = -1.0;
  for (const PairMatches* pair : candidates) {
    std::vector<cv::Point2d> p1, p2;
    std::vector<Eigen::Vector3d> r1, r2;
    for (const FeatureMatch& m : pair->matches) {
      r1.push_back(Ray(pair->image_id1, m.index1));
      r2.push_back(Ray(pair->image_id2, m.index2));
      p1.push_back(Normalised(r1.back()));
      p2.push_back(Normalised(r2.back()));
    }
    if (p1.size() < 5) continue;
    const double threshold = std::min(ThresholdNormalised(pair->image_id1),
                                      ThresholdNormalised(pair->image_id2));
    cv::Mat mask;
    const cv::Mat e = cv::findEssentialMat(p1,
                                           p2,
                                           cv::Mat::eye(3, 3, CV_64F),
                                           cv::RANSAC,
                                           0.9999,
                                           threshold,
                                           mask);
    if (e.rows != 3 || e.cols != 3) continue;
    cv::Mat r_cv, t_cv;
    const int inliers = cv::recoverPose(
        e, p1, p2, cv::Mat::eye(3, 3, CV_64F), r_cv, t_cv, mask);
    if (inliers < options_.min_registration_inliers) continue;
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    cv::cv2eigen(r_cv, r);
    cv::cv2eigen(t_cv, t);
    // Camera 1: R = D, C = 0; camera 2: x_cv2 = r x_cv1 + t.
    const Eigen::Matrix3d rotation2 = r.transpose() * kCvFromCamera;
    const Eigen::Vector3d centre2 = -r.transpose() * t;
    std::vector<double> angles;
    for (size_t i = 0; i < r1.size(); ++i) {
      if (!mask.at<uchar>(static_cast<int>(i))) continue;
      const Eigen::Vector3d d1 = kCvFromCamera * r1[i];
      const Eigen::Vector3d d2 = rotation2 * r2[i];
      angles.push_back(std::acos(std::clamp(d1.dot(d2), -1.0, 1.0)));
    }
    if (angles.empty()) continue;
    std::nth_element(
        angles.begin(), angles.begin() + angles.size() / 2, angles.end());
    const double median = RadToDeg(angles[angles.size() / 2]);
    const double score =
        inliers * std::min(1.0, median / options_.min_initial_angle_deg);
    if (score > best_score) {
      best_score = score;
      best.pair = pair;
      best.inliers = inliers;
      best.median_angle_deg = median;
      best.pose2.q = Eigen::Quaterniond(rotation2).normalized();
      best.pose2.c = centre2;
    }
  }
  if (best.pair == nullptr) return false;
  Pose pose1;
  pose1.q = Eigen::Quaterniond(Eigen::Matrix3d(kCvFromCamera));
  poses_[best.pair->image_id1] = pose1;
  poses_[best.pair->image_id2] = best.pose2;
  result_.initial_image1 = best.pair->image_id1;
  result_.initial_image2 = best.pair->image_id2;
  result_.initial_median_angle_deg = best.median_angle_deg;
  Triangulate();
  return true;
}

bool IncrementalOrientation::RegisterNext() {
  // Candidates by their number of triangulated tracks.
  std::vector<std::pair<int, ImageId>> counts;
  for (const auto& [id, refs] : image_tracks_) {
    if (poses_.count(id) || failed_.count(id)) continue;
    int n = 0;
    for (const auto& [t, e] : refs) n += tracks_[t].has_point ? 1 : 0;
    if (n >= options_.min_registration_inliers) counts.emplace_back(n, id);
  }
  std::sort(counts.rbegin(), counts.rend());
  for (const auto& [n, id] : counts) {
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    std::vector<std::pair<int, int>> refs;
    for (const auto& [t, e] : image_tracks_.at(id)) {
      if (!tracks_[t].has_point) continue;
      const Eigen::Vector3d& x = tracks_[t].x;
      object.emplace_back(x.x(), x.y(), x.z());
      image.push_back(
          Normalised(Ray(id, tracks_[t].elements[e].point2d_index)));
      refs.emplace_back(t, e);
    }
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    const bool ok =
        cv::solvePnPRansac(object,
                           image,
                           cv::Mat::eye(3, 3, CV_64F),
                           cv::Mat(),
                           rvec,
                           tvec,
                           false,
                           options_.ransac_iterations,
                           static_cast<float>(ThresholdNormalised(id)),
                           0.9999,
                           inliers,
                           cv::SOLVEPNP_AP3P);
    if (!ok ||
        static_cast<int>(inliers.size()) < options_.min_registration_inliers ||
        inliers.size() <
            options_.min_registration_inlier_share * object.size()) {
      failed_.insert(id);
      continue;
    }
    std::vector<cv::Point3d> object_in;
    std::vector<cv::Point2d> image_in;
    for (int i : inliers) {
      object_in.push_back(object[i]);
      image_in.push_back(image[i]);
    }
    cv::solvePnPRefineLM(
        object_in, image_in, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec);
    cv::Mat r_cv;
    cv::Rodrigues(rvec, r_cv);
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    cv::cv2eigen(r_cv, r);
    cv::cv2eigen(tvec, t);
    Pose pose;
    pose.q = Eigen::Quaterniond(Eigen::Matrix3d(r.transpose() * kCvFromCamera))
                 .normalized();
    pose.c = -r.transpose() * t;
    poses_[id] = pose;
    // The registration's inliers become observations at once.
    for (int i : inliers) tracks_[refs[i].first].active[refs[i].second] = 1;
    // A new image may make earlier failures registrable.
    failed_.clear();
    return true;
  }
  return false;
}

void IncrementalOrientation::Bundle() {
  ceres::Problem problem;
  std::map<ImageId, std::array<double, 4>> q;
  std::map<ImageId, std::array<double, 3>> c;
  std::map<CameraId, Eigen::Matrix<double, kNumCameraParams, 1>> params;
  for (const auto& [id, pose] : poses_) {
    q[id] = {pose.q.x(), pose.q.y(), pose.q.z(), pose.q.w()};
    c[id] = {pose.c.x(), pose.c.y(), pose.c.z()};
  }
  for (const auto& [id, camera] : cameras_) params[id] = camera.Params();
  ceres::LossFunction* loss = new ceres::HuberLoss(1.5);
  std::set<CameraId> used_cameras;
  for (Track& track : tracks_) {
    if (!track.has_point) continue;
    for (size_t e = 0; e < track.elements.size(); ++e) {
      if (!track.active[e]) continue;
      const TrackElement& el = track.elements[e];
      const Camera& camera = CameraOf(el.image_id);
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionFunctor,
                                                   2,
                                                   4,
                                                   3,
                                                   3,
                                                   kNumCameraParams>(
          new ReprojectionFunctor(Xy(el.image_id, el.point2d_index),
                                  camera.pixel_pitch_mm));
      problem.AddResidualBlock(cost,
                               loss,
                               q[el.image_id].data(),
                               c[el.image_id].data(),
                               track.x.data(),
                               params[camera.camera_id].data());
      used_cameras.insert(camera.camera_id);
    }
  }
  for (auto& [id, block] : q) {
    if (!problem.HasParameterBlock(block.data())) continue;
    problem.SetManifold(block.data(), new ceres::EigenQuaternionManifold);
  }
  // Gauge: the first image held, and the second image's centre along its
  // largest baseline component (scale).
  const ImageId first = result_.initial_image1;
  const ImageId second = result_.initial_image2;
  if (problem.HasParameterBlock(q[first].data())) {
    problem.SetParameterBlockConstant(q[first].data());
    problem.SetParameterBlockConstant(c[first].data());
  }
  if (problem.HasParameterBlock(c[second].data())) {
    const Eigen::Vector3d b = poses_.at(second).c - poses_.at(first).c;
    int axis = 0;
    b.cwiseAbs().maxCoeff(&axis);
    problem.SetManifold(c[second].data(),
                        new ceres::SubsetManifold(3, std::vector<int>{axis}));
  }
  for (const CameraId id : used_cameras) {
    double* block = params[id].data();
    const Camera& camera = cameras_.at(id);
    // A nominal camera seeded by a factory calibration (io/exif_reader.cc:
    // Pix4D Camera:Perspective*, DJI DewarpData) already has a principal
    // point or distortion: it is held, as a certificate is. Free c on a
    // near-nadir block trades against the relief (COLMAP's 12,258 px against
    // the factory 3,591 px on garfield_sequoia); only a camera known from
    // its EXIF focal length alone needs the images' estimate.
    const bool factory = camera.principal_point_mm.squaredNorm() > 0 ||
                         camera.k1 != 0 || camera.k2 != 0 || camera.k3 != 0 ||
                         camera.p1 != 0 || camera.p2 != 0;
    const bool refine = options_.refine_intrinsics && camera.nominal &&
                        !factory && poses_.size() >= 3;
    if (!refine) {
      problem.SetParameterBlockConstant(block);
      continue;
    }
    const Camera& prior = a_priori_cameras_.at(id);
    std::vector<int> held;
    for (int i = 0; i < kNumCameraParams; ++i) {
      const bool free = (i == kParamC && options_.refine_camera_constant) ||
                        i == kParamK1 || i == kParamK2;
      if (!free) held.push_back(i);
    }
    problem.SetManifold(block,
                        new ceres::SubsetManifold(kNumCameraParams, held));
    if (options_.refine_camera_constant)
      problem.AddResidualBlock(
          new ceres::
              AutoDiffCostFunction<ParamPriorFunctor, 1, kNumCameraParams>(
                  new ParamPriorFunctor(kParamC,
                                        prior.camera_constant_mm,
                                        options_.camera_constant_prior_share *
                                            prior.camera_constant_mm)),
          nullptr,
          block);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ParamPriorFunctor, 1, kNumCameraParams>(
            new ParamPriorFunctor(
                kParamK1, prior.k1, options_.distortion_prior_sigma)),
        nullptr,
        block);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ParamPriorFunctor, 1, kNumCameraParams>(
            new ParamPriorFunctor(
                kParamK2, prior.k2, options_.distortion_prior_sigma)),
        nullptr,
        block);
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type =
      poses_.size() <= 200 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver.max_num_iterations = options_.max_bundle_iterations;
  solver.num_threads = options_.num_threads;
  solver.function_tolerance = 1e-6;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  for (auto& [id, pose] : poses_) {
    pose.q =
        Eigen::Quaterniond(q[id][3], q[id][0], q[id][1], q[id][2]).normalized();
    pose.c = Eigen::Vector3d(c[id][0], c[id][1], c[id][2]);
  }
  for (auto& [id, camera] : cameras_) camera.SetParams(params[id]);
  ++result_.num_bundle_adjustments;
  registered_at_last_bundle_ = poses_.size();
}

void IncrementalOrientation::FilterObservations() {
  for (Track& track : tracks_) {
    if (!track.has_point) continue;
    int active = 0;
    for (size_t e = 0; e < track.elements.size(); ++e) {
      if (!track.active[e]) continue;
      const TrackElement& el = track.elements[e];
      if (ErrorPx(el.image_id, el.point2d_index, track.x) >
          options_.max_reprojection_error_px) {
        track.active[e] = 0;
      } else {
        ++active;
      }
    }
    if (active < 2) {
      track.has_point = false;
      std::fill(track.active.begin(), track.active.end(), 0);
    }
  }
}

ImageOrientationResult IncrementalOrientation::Run() {
  for (const auto& [id, image] : images_) {
    THROW_CHECK(image.camera != nullptr && image.keypoints != nullptr);
    a_priori_cameras_.emplace(image.camera->camera_id, *image.camera);
  }
  cameras_ = a_priori_cameras_;
  std::vector<PairMatches> usable;
  for (const PairMatches& p : pairs_) {
    if (static_cast<int>(p.matches.size()) >= options_.min_pair_matches &&
        images_.count(p.image_id1) && images_.count(p.image_id2)) {
      usable.push_back(p);
    }
  }
  TrackBuildingOptions track_options;
  for (const FeatureTrack& t : BuildTracks(usable, track_options)) {
    Track track;
    track.elements = t.elements;
    track.active.assign(t.elements.size(), 0);
    const int index = static_cast<int>(tracks_.size());
    for (size_t e = 0; e < t.elements.size(); ++e) {
      image_tracks_[t.elements[e].image_id].emplace_back(index,
                                                         static_cast<int>(e));
    }
    tracks_.push_back(std::move(track));
  }
  if (tracks_.empty()) {
    result_.failure = "no tie-point tracks between the images";
    return result_;
  }
  if (!InitialPair(usable)) {
    result_.failure =
        "no image pair with a relative orientation (too few matches or no "
        "intersection angle)";
    return result_;
  }
  Bundle();
  FilterObservations();
  Triangulate();
  while (RegisterNext()) {
    Triangulate();
    if (poses_.size() <= 10 ||
        poses_.size() >=
            options_.bundle_growth_factor * registered_at_last_bundle_) {
      Bundle();
      FilterObservations();
      Triangulate();
    }
  }
  // Final adjustment, twice with the filter between (outliers of the
  // grown model), then the points of every track that now fits.
  for (int round = 0; round < 2; ++round) {
    Bundle();
    FilterObservations();
    Triangulate();
  }
  for (const auto& [id, pose] : poses_) result_.poses[id] = pose.Eo();
  for (const auto& [id, image] : images_) {
    if (!poses_.count(id)) result_.unregistered.push_back(id);
  }
  result_.cameras = cameras_;
  double sum_sq = 0.0;
  int n = 0;
  for (const Track& track : tracks_) {
    if (!track.has_point) continue;
    ModelPoint point;
    point.position = track.x;
    for (size_t e = 0; e < track.elements.size(); ++e) {
      if (!track.active[e]) continue;
      point.track.elements.push_back(track.elements[e]);
      const double error = ErrorPx(
          track.elements[e].image_id, track.elements[e].point2d_index, track.x);
      sum_sq += error * error;
      ++n;
    }
    result_.points.push_back(std::move(point));
  }
  if (n > 0) {
    result_.rms_reprojection_error_px = std::sqrt(sum_sq / n);
    result_.mean_track_length =
        static_cast<double>(n) / static_cast<double>(result_.points.size());
  }
  return result_;
}

}  // namespace

ImageOrientationResult OrientImagesFromMatches(
    const std::map<ImageId, OrientationImage>& images,
    const std::vector<PairMatches>& pairs,
    const ImageOrientationOptions& options) {
  THROW_CHECK(options.Check());
  IncrementalOrientation orientation(images, pairs, options);
  return orientation.Run();
}

}  // namespace aat

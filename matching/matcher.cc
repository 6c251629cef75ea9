// SPDX-License-Identifier: BSD-3-Clause
#include "matching/matcher.h"

#include "core/logging.h"
#include "core/timer.h"
#include "matching/exhaustive_search.h"
#include "matching/point_grid.h"

#include <Eigen/Geometry>
#include <flann/flann.hpp>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace aat {
namespace {

const Eigen::Matrix3d kCvFromPhotogrammetric =
    Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Distance of point q from the segment [a, b] (2D).
double DistanceToSegment(const Eigen::Vector2d& q,
                         const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t =
      length2 > 0.0 ? std::clamp((q - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (q - (a + t * ab)).norm();
}

// The query-side geometry of one direction of the guided search.
class GuidanceGeometry {
 public:
  // Query image a -> candidate image b. `forward`: a = 1, b = 2.
  GuidanceGeometry(const EpipolarPrior& prior, bool forward, double focal_b)
      : prior_(prior), forward_(forward), focal_b_(focal_b) {}

  // Prepares the query with normalised coordinates n_a.
  void SetQuery(const Eigen::Vector2d& n_a) {
    const Eigen::Vector3d x(n_a.x(), n_a.y(), 1.0);
    line_ = forward_ ? Eigen::Vector3d(prior_.essential * x)
                     : Eigen::Vector3d(prior_.essential.transpose() * x);
    line_norm_ = line_.head<2>().norm();
    has_segment_ = false;
    if (!prior_.HasHeightRange()) return;
    const ExteriorOrientation& eo_a = forward_ ? prior_.eo1 : prior_.eo2;
    const ExteriorOrientation& eo_b = forward_ ? prior_.eo2 : prior_.eo1;
    const Eigen::Vector3d ray_in_mapping =
        eo_a.mapping_from_camera * (kCvFromPhotogrammetric * x);
    if (std::abs(ray_in_mapping.z()) < 1e-9) return;
    const Eigen::Matrix3d cv_from_mapping_b = CvCameraFromMapping(eo_b);
    Eigen::Vector2d ends[2];
    const double heights[2] = {prior_.min_height_m, prior_.max_height_m};
    for (int e = 0; e < 2; ++e) {
      const double lambda =
          (heights[e] - eo_a.center_in_mapping.z()) / ray_in_mapping.z();
      if (lambda <= 0.0) return;
      const Eigen::Vector3d ground =
          eo_a.center_in_mapping + lambda * ray_in_mapping;
      const Eigen::Vector3d p =
          cv_from_mapping_b * (ground - eo_b.center_in_mapping);
      if (p.z() <= 0.0) return;
      ends[e] = p.head<2>() / p.z();
    }
    segment_a_ = ends[0];
    segment_b_ = ends[1];
    has_segment_ = true;
  }

  // The segment of the current query (when the prior has a height range
  // and the query's ray reaches both heights), normalised coordinates of b.
  bool has_segment() const { return has_segment_; }
  const Eigen::Vector2d& segment_a() const { return segment_a_; }
  const Eigen::Vector2d& segment_b() const { return segment_b_; }

  bool Inside(const Eigen::Vector2d& n_b) const {
    if (has_segment_) {
      return focal_b_ * DistanceToSegment(n_b, segment_a_, segment_b_) <=
             prior_.band_px;
    }
    if (line_norm_ <= 0.0) return true;
    const double distance =
        std::abs(line_.x() * n_b.x() + line_.y() * n_b.y() + line_.z()) /
        line_norm_;
    return focal_b_ * distance <= prior_.band_px;
  }

 private:
  const EpipolarPrior& prior_;
  const bool forward_;
  const double focal_b_;
  Eigen::Vector3d line_ = Eigen::Vector3d::Zero();
  double line_norm_ = 0.0;
  bool has_segment_ = false;
  Eigen::Vector2d segment_a_, segment_b_;
};

// Squared L2 distance of two uint8 descriptor rows (exact in int32: 128 *
// 255^2 < 2^31), the distance FLANN computes on their float copies.
float SquaredDescriptorDistance(const uint8_t* a, const uint8_t* b) {
  int32_t sum = 0;
  for (int k = 0; k < 128; ++k) {
    const int32_t d = static_cast<int32_t>(a[k]) - static_cast<int32_t>(b[k]);
    sum += d * d;
  }
  return static_cast<float>(sum);
}

// The spatial search of MatchOneWay (see MatchingOptions::spatial_guided_search).
std::vector<int> MatchOneWaySpatial(const MatchableImage& a,
                                    const MatchableImage& b,
                                    const EpipolarPrior& prior,
                                    bool forward,
                                    const MatchingOptions& options,
                                    int* num_no_candidate,
                                    int* num_ratio_rejected) {
  const int n = static_cast<int>(a.features.size());
  std::vector<int> best(n, -1);
  if (n == 0 || b.features.size() == 0) return best;
  const double focal_b = b.FocalPx();
  const double band = prior.band_px / focal_b;  // normalised units of b
  const double wide = options.spatial_second_band_factor * band;
  const PointGrid grid(b.normalized, std::max(band, 16.0 / focal_b));
  GuidanceGeometry guidance(prior, forward, focal_b);
  const double ratio2 = options.spatial_max_ratio * options.spatial_max_ratio;
  // |a - b|^2 = 2 s^2 (1 - cos angle) for descriptors of norm s = 512
  // (ConvertSiftDescriptors).
  const double max_d2 =
      2.0 * 512.0 * 512.0 * (1.0 - std::cos(options.max_descriptor_angle_rad));
  for (int i = 0; i < n; ++i) {
    guidance.SetQuery(a.normalized[i]);
    if (!guidance.has_segment()) {
      ++*num_no_candidate;
      continue;
    }
    const Eigen::Vector2d& s0 = guidance.segment_a();
    const Eigen::Vector2d& s1 = guidance.segment_b();
    const uint8_t* query = a.features.descriptors.ptr<uint8_t>(i);
    // Best two inside the band, and best two inside the wide band.
    int first = -1, wide_first = -1;
    float d1 = std::numeric_limits<float>::infinity();
    float w1 = d1, w2 = d1;
    grid.ForEachInBox(s0.cwiseMin(s1) - Eigen::Vector2d::Constant(wide),
                      s0.cwiseMax(s1) + Eigen::Vector2d::Constant(wide),
                      [&](int j) {
                        const double distance =
                            DistanceToSegment(b.normalized[j], s0, s1);
                        if (distance > wide) return;
                        const float d = SquaredDescriptorDistance(
                            query, b.features.descriptors.ptr<uint8_t>(j));
                        if (d < w1) {
                          w2 = w1;
                          w1 = d;
                          wide_first = j;
                        } else if (d < w2) {
                          w2 = d;
                        }
                        if (distance > band) return;
                        if (d < d1) {
                          d1 = d;
                          first = j;
                        }
                      });
    if (first < 0 || d1 > max_d2) {
      ++*num_no_candidate;
      continue;
    }
    // The ratio test against the best other keypoint of the wide band (at
    // most d2, as the wide band holds the band): a similar descriptor just
    // outside the band makes the match as ambiguous as one inside, and a
    // better one there rejects it. No other keypoint near the segment: the
    // test cannot reject.
    const float second = wide_first == first ? w2 : w1;
    if (std::isfinite(second) && !(d1 < ratio2 * second)) {
      ++*num_ratio_rejected;
      continue;
    }
    best[i] = first;
  }
  return best;
}

// Sampson distance of a correspondence under E, in px of `focal_px`.
double SampsonDistancePx(const Eigen::Matrix3d& e,
                         const Eigen::Vector2d& n1,
                         const Eigen::Vector2d& n2,
                         double focal_px) {
  const Eigen::Vector3d x1(n1.x(), n1.y(), 1.0), x2(n2.x(), n2.y(), 1.0);
  const Eigen::Vector3d ex1 = e * x1;
  const Eigen::Vector3d etx2 = e.transpose() * x2;
  const double den = ex1.head<2>().squaredNorm() + etx2.head<2>().squaredNorm();
  if (den <= 0.0) return std::numeric_limits<double>::infinity();
  return focal_px * std::abs(x2.dot(ex1)) / std::sqrt(den);
}

// Best match in b of every keypoint of a (-1: none), with filter counts.
std::vector<int> MatchOneWay(const MatchableImage& a,
                             const MatchableImage& b,
                             const EpipolarPrior* prior,
                             bool forward,
                             const MatchingOptions& options,
                             int* num_no_candidate,
                             int* num_ratio_rejected) {
  if (prior != nullptr && options.spatial_guided_search &&
      prior->HasHeightRange()) {
    return MatchOneWaySpatial(
        a, b, *prior, forward, options, num_no_candidate, num_ratio_rejected);
  }
  const int n = static_cast<int>(a.features.size());
  std::vector<int> best(n, -1);
  if (n == 0 || b.index->size() == 0) return best;
  const int k =
      std::min(prior ? options.num_guided_neighbours : 2, b.index->size());
  std::vector<int> indices;
  std::vector<float> distances;
  b.index->Search(
      a.features.descriptors, k, options.num_checks, &indices, &distances);
  std::unique_ptr<GuidanceGeometry> guidance;
  if (prior) {
    guidance = std::make_unique<GuidanceGeometry>(*prior, forward, b.FocalPx());
  }
  const double ratio2 = options.max_ratio * options.max_ratio;
  const bool all_candidates_seen = k >= b.index->size();
  for (int i = 0; i < n; ++i) {
    if (guidance) guidance->SetQuery(a.normalized[i]);
    int first = -1;
    double d1 = 0.0, d2 = std::numeric_limits<double>::infinity();
    bool have_second = false;
    for (int r = 0; r < k; ++r) {
      const int j = indices[i * k + r];
      if (j < 0) break;
      if (guidance && !guidance->Inside(b.normalized[j])) continue;
      if (first < 0) {
        first = j;
        d1 = distances[i * k + r];
      } else {
        d2 = distances[i * k + r];
        have_second = true;
        break;
      }
    }
    if (first < 0) {
      ++*num_no_candidate;
      continue;
    }
    if (!have_second && !all_candidates_seen) {
      // Lower bound of the second distance inside the band.
      d2 = distances[i * k + k - 1];
    }
    if (std::isfinite(d2) && !(d1 < ratio2 * d2)) {
      ++*num_ratio_rejected;
      continue;
    }
    best[i] = first;
  }
  return best;
}

}  // namespace

bool MatchingOptions::Check() const {
  CHECK_OPTION_GT(max_ratio, 0.0);
  CHECK_OPTION_LE(max_ratio, 1.0);
  CHECK_OPTION_GE(num_trees, 1);
  CHECK_OPTION_GE(num_checks, 1);
  CHECK_OPTION_GE(num_threads, 0);
  CHECK_OPTION_GE(num_guided_neighbours, 2);
  CHECK_OPTION_GE(prior_position_sigma_m, 0.0);
  CHECK_OPTION_GE(prior_attitude_sigma_rad, 0.0);
  CHECK_OPTION_GT(num_sigmas, 0.0);
  CHECK_OPTION_GE(min_band_px, 0.0);
  CHECK_OPTION_GT(max_epipolar_error_px, 0.0);
  CHECK_OPTION_GT(ransac_confidence, 0.0);
  CHECK_OPTION_LT(ransac_confidence, 1.0);
  CHECK_OPTION_GE(ransac_max_iterations, 1);
  CHECK_OPTION_GE(min_num_inliers, 5);
  CHECK_OPTION_GE(spatial_second_band_factor, 1.0);
  CHECK_OPTION_GT(max_descriptor_angle_rad, 0.0);
  CHECK_OPTION_LE(max_descriptor_angle_rad, M_PI);
  CHECK_OPTION_GT(spatial_max_ratio, 0.0);
  CHECK_OPTION_LE(spatial_max_ratio, 1.0);
  CHECK_OPTION_GT(max_guided_band_share, 0.0);
  CHECK_OPTION_LE(max_guided_band_share, 1.0);
  return true;
}

double PriorBandPx(double focal_px,
                   double object_distance_m,
                   const MatchingOptions& options) {
  THROW_CHECK_GT(object_distance_m, 0.0);
  const double sa = options.prior_attitude_sigma_rad;
  const double sx = options.prior_position_sigma_m / object_distance_m;
  return options.num_sigmas * focal_px * std::sqrt(2.0 * (sa * sa + sx * sx)) +
         options.min_band_px;
}

bool PriorGuidanceApplies(const EpipolarPrior& prior,
                          const Camera& camera1,
                          const Camera& camera2,
                          const MatchingOptions& options) {
  if (!options.use_prior_guidance) return false;
  const int shorter = std::min({camera1.width_px,
                                camera1.height_px,
                                camera2.width_px,
                                camera2.height_px});
  return prior.band_px <= options.max_guided_band_share * shorter;
}

Eigen::Matrix3d CvCameraFromMapping(const ExteriorOrientation& eo) {
  return kCvFromPhotogrammetric * eo.mapping_from_camera.transpose();
}

Eigen::Vector2d NormalizedFromPixel(const Camera& camera,
                                    const Eigen::Vector2d& col_row) {
  const Eigen::Vector3d ray =
      camera.RayFromImage(camera.ImageFromPixel(col_row));
  // Photogrammetric ray (z' < 0 in front) to CV: (x, -y, -z).
  return Eigen::Vector2d(ray.x() / -ray.z(), -ray.y() / -ray.z());
}

Eigen::Vector2d PixelFromNormalized(const Camera& camera,
                                    const Eigen::Vector2d& normalized) {
  const Eigen::Vector3d point_in_camera(normalized.x(), -normalized.y(), -1.0);
  Eigen::Vector2d xy_mm;
  THROW_CHECK(camera.Project(point_in_camera, &xy_mm));
  return camera.PixelFromImage(xy_mm);
}

EpipolarPrior PredictEpipolarGeometry(const Camera& camera1,
                                      const ExteriorOrientation& eo1,
                                      const Camera& camera2,
                                      const ExteriorOrientation& eo2,
                                      double object_distance_m,
                                      double min_height_m,
                                      double max_height_m,
                                      const MatchingOptions& options) {
  THROW_CHECK_GT(object_distance_m, 0.0);
  EpipolarPrior prior;
  prior.eo1 = eo1;
  prior.eo2 = eo2;
  const Eigen::Matrix3d r1 = CvCameraFromMapping(eo1);
  const Eigen::Matrix3d r2 = CvCameraFromMapping(eo2);
  // P2 = R2 (X - C2) = R2 R1^T P1 + R2 (C1 - C2).
  prior.rotation = r2 * r1.transpose();
  prior.translation = r2 * (eo1.center_in_mapping - eo2.center_in_mapping);
  prior.essential = Skew(prior.translation) * prior.rotation;
  const double focal_px =
      std::max(camera1.camera_constant_mm / camera1.pixel_pitch_mm,
               camera2.camera_constant_mm / camera2.pixel_pitch_mm);
  prior.band_px = PriorBandPx(focal_px, object_distance_m, options);
  prior.min_height_m = min_height_m;
  prior.max_height_m = max_height_m;
  return prior;
}

struct FeatureIndex::Impl {
  std::vector<float> data;
  std::unique_ptr<flann::Index<flann::L2<float>>> index;
};

FeatureIndex::FeatureIndex(const cv::Mat& descriptors, int num_trees)
    : impl_(std::make_unique<Impl>()), size_(descriptors.rows) {
  THROW_CHECK(descriptors.empty() || descriptors.type() == CV_8UC1);
  THROW_CHECK_GE(num_trees, 0);
  if (size_ == 0) return;
  THROW_CHECK_EQ(descriptors.cols, 128);
  impl_->data.resize(static_cast<size_t>(size_) * 128);
  for (int r = 0; r < size_; ++r) {
    const uint8_t* row = descriptors.ptr<uint8_t>(r);
    std::copy(
        row, row + 128, impl_->data.begin() + static_cast<size_t>(r) * 128);
  }
  flann::Matrix<float> data(impl_->data.data(), size_, 128);
  if (num_trees == 0) {
    impl_->index = std::make_unique<flann::Index<flann::L2<float>>>(
        data, flann::KDTreeSingleIndexParams());
  } else {
    impl_->index = std::make_unique<flann::Index<flann::L2<float>>>(
        data, flann::KDTreeIndexParams(num_trees));
  }
  impl_->index->buildIndex();
}

FeatureIndex::~FeatureIndex() = default;

void FeatureIndex::Search(const cv::Mat& queries,
                          int k,
                          int num_checks,
                          std::vector<int>* indices,
                          std::vector<float>* squared_distances) const {
  const int n = queries.rows;
  indices->assign(static_cast<size_t>(n) * k, -1);
  squared_distances->assign(static_cast<size_t>(n) * k,
                            std::numeric_limits<float>::infinity());
  if (n == 0 || size_ == 0) return;
  THROW_CHECK_EQ(queries.type(), CV_8UC1);
  THROW_CHECK_EQ(queries.cols, 128);
  THROW_CHECK_LE(k, size_);
  std::vector<float> query_data(static_cast<size_t>(n) * 128);
  for (int r = 0; r < n; ++r) {
    const uint8_t* row = queries.ptr<uint8_t>(r);
    std::copy(
        row, row + 128, query_data.begin() + static_cast<size_t>(r) * 128);
  }
  flann::Matrix<float> query(query_data.data(), n, 128);
  flann::Matrix<int> out_indices(indices->data(), n, k);
  flann::Matrix<float> out_distances(squared_distances->data(), n, k);
  flann::SearchParams params(num_checks);
  params.cores = 1;  // parallelism is over pairs
  impl_->index->knnSearch(query, out_indices, out_distances, k, params);
}

MatchableImage PrepareForMatching(ImageId image_id,
                                  const Camera& camera,
                                  FeatureSet features,
                                  const MatchingOptions& options) {
  THROW_CHECK(options.Check());
  MatchableImage image;
  image.image_id = image_id;
  image.camera = camera;
  image.features = std::move(features);
  image.normalized.reserve(image.features.size());
  for (const Keypoint& kp : image.features.keypoints) {
    image.normalized.push_back(NormalizedFromPixel(camera, kp.Pixel()));
  }
  image.index = std::make_shared<FeatureIndex>(
      image.features.descriptors,
      options.randomized_trees ? options.num_trees : 0);
  const cv::Mat& d = image.features.descriptors;
  image.descriptors_float.resize(d.rows, d.empty() ? 128 : d.cols);
  image.squared_norms.resize(d.rows);
  for (int r = 0; r < d.rows; ++r) {
    const uint8_t* row = d.ptr<uint8_t>(r);
    int32_t norm = 0;
    for (int c = 0; c < d.cols; ++c) {
      image.descriptors_float(r, c) = static_cast<float>(row[c]);
      norm += static_cast<int32_t>(row[c]) * row[c];
    }
    image.squared_norms[r] = static_cast<float>(norm);
  }
  return image;
}

std::vector<FeatureMatch> MatchDescriptors(const MatchableImage& image1,
                                           const MatchableImage& image2,
                                           const EpipolarPrior* prior,
                                           const MatchingOptions& options,
                                           PairMatchStats* stats) {
  THROW_CHECK(options.Check());
  PairMatchStats local;
  if (stats == nullptr) stats = &local;
  stats->num_features1 = static_cast<int>(image1.features.size());
  stats->num_features2 = static_cast<int>(image2.features.size());
  const EpipolarPrior* guidance = options.use_prior_guidance ? prior : nullptr;
  if (guidance == nullptr) {
    stats->num_no_candidate = stats->num_ratio_rejected = 0;
    stats->num_mutual_rejected = 0;
    // Two candidates per keypoint: the exact best two, Lowe's test.
    return SelectMutual(
        ExhaustiveSearch(image1, image2, 2),
        options,
        [](int, int) { return true; },
        stats);
  }
  int no_candidate = 0, ratio_rejected = 0;
  const std::vector<int> forward = MatchOneWay(
      image1, image2, guidance, true, options, &no_candidate, &ratio_rejected);
  stats->num_no_candidate = no_candidate;
  stats->num_ratio_rejected = ratio_rejected;
  std::vector<int> backward;
  if (options.mutual_check) {
    int unused1 = 0, unused2 = 0;
    backward = MatchOneWay(
        image2, image1, guidance, false, options, &unused1, &unused2);
  }
  std::vector<FeatureMatch> matches;
  int mutual_rejected = 0;
  for (int i = 0; i < static_cast<int>(forward.size()); ++i) {
    const int j = forward[i];
    if (j < 0) continue;
    if (options.mutual_check && backward[j] != i) {
      ++mutual_rejected;
      continue;
    }
    matches.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j)});
  }
  stats->num_mutual_rejected = mutual_rejected;
  stats->num_putative = static_cast<int>(matches.size());
  return matches;
}

TwoViewGeometry VerifyMatches(const MatchableImage& image1,
                              const MatchableImage& image2,
                              const std::vector<FeatureMatch>& matches,
                              const MatchingOptions& options) {
  THROW_CHECK(options.Check());
  TwoViewGeometry geometry;
  if (static_cast<int>(matches.size()) < options.min_num_inliers) {
    return geometry;
  }
  // Normalised coordinates scaled by a common focal length, so that the
  // threshold is in (approximately) pixels of both images.
  const double focal = 0.5 * (image1.FocalPx() + image2.FocalPx());
  std::vector<cv::Point2d> points1, points2;
  points1.reserve(matches.size());
  points2.reserve(matches.size());
  for (const FeatureMatch& m : matches) {
    const Eigen::Vector2d& a = image1.normalized[m.index1];
    const Eigen::Vector2d& b = image2.normalized[m.index2];
    points1.emplace_back(focal * a.x(), focal * a.y());
    points2.emplace_back(focal * b.x(), focal * b.y());
  }
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << focal, 0, 0, 0, focal, 0, 0, 0, 1);
  cv::Mat mask;
  cv::Mat e_cv;
  try {
    e_cv = cv::findEssentialMat(points1,
                                points2,
                                k,
                                cv::USAC_MAGSAC,
                                options.ransac_confidence,
                                options.max_epipolar_error_px,
                                options.ransac_max_iterations,
                                mask);
  } catch (const cv::Exception& e) {
    LOG(WARNING) << "essential matrix estimation failed for images "
                 << image1.image_id << ", " << image2.image_id << ": "
                 << e.what();
    return geometry;
  }
  if (e_cv.rows < 3 || e_cv.cols != 3) return geometry;
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) e(r, c) = e_cv.at<double>(r, c);
  }
  // Inliers by Sampson distance in the scaled normalised coordinates.
  const double threshold2 =
      options.max_epipolar_error_px * options.max_epipolar_error_px;
  std::vector<FeatureMatch> inliers;
  std::vector<cv::Point2d> in1, in2;
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eigen::Vector3d x1(image1.normalized[matches[i].index1].x(),
                             image1.normalized[matches[i].index1].y(),
                             1.0);
    const Eigen::Vector3d x2(image2.normalized[matches[i].index2].x(),
                             image2.normalized[matches[i].index2].y(),
                             1.0);
    const Eigen::Vector3d ex1 = e * x1;
    const Eigen::Vector3d etx2 = e.transpose() * x2;
    const double num = x2.dot(ex1);
    const double den =
        ex1.head<2>().squaredNorm() + etx2.head<2>().squaredNorm();
    if (den <= 0.0) continue;
    const double sampson2 = focal * focal * num * num / den;
    if (sampson2 <= threshold2) {
      inliers.push_back(matches[i]);
      in1.push_back(points1[i]);
      in2.push_back(points2[i]);
    }
  }
  if (static_cast<int>(inliers.size()) < options.min_num_inliers) {
    return geometry;
  }
  geometry.config = TwoViewConfig::CALIBRATED;
  geometry.essential = e;
  geometry.inlier_matches = std::move(inliers);
  // Relative pose for COLMAP's qvec/tvec.
  cv::Mat r_cv, t_cv;
  cv::recoverPose(e_cv.rowRange(0, 3), in1, in2, k, r_cv, t_cv);
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = r_cv.at<double>(i, j);
  }
  const Eigen::Quaterniond q(r);
  geometry.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  geometry.tvec = Eigen::Vector3d(
      t_cv.at<double>(0), t_cv.at<double>(1), t_cv.at<double>(2));
  // F in COLMAP pixels (distortion ignored): F = K2^-T E K1^-1.
  auto colmap_k = [](const Camera& camera) {
    const std::vector<double> p = ToFullOpenCvColmapCamera(camera).params;
    Eigen::Matrix3d km;
    km << p[0], 0.0, p[2], 0.0, p[1], p[3], 0.0, 0.0, 1.0;
    return km;
  };
  geometry.fundamental = colmap_k(image2.camera).inverse().transpose() * e *
                         colmap_k(image1.camera).inverse();
  return geometry;
}

PairMatchResult MatchImagePair(const MatchableImage& image1,
                               const MatchableImage& image2,
                               const EpipolarPrior* prior,
                               const MatchingOptions& options) {
  const Clock::time_point start = Clock::now();
  PairMatchResult result;
  result.guided =
      prior != nullptr &&
      PriorGuidanceApplies(*prior, image1.camera, image2.camera, options);
  if (result.guided) {
    Clock::time_point t = Clock::now();
    result.putative =
        MatchDescriptors(image1, image2, prior, options, &result.stats);
    result.guided_search_seconds = SecondsSince(t);
    t = Clock::now();
    result.geometry = VerifyMatches(image1, image2, result.putative, options);
    result.guided_verify_seconds = SecondsSince(t);
    result.success = result.geometry.config != TwoViewConfig::UNDEFINED;
  }
  if (!result.success) {
    // The guided search trusts the prior's band; with a prior that is wrong
    // (a gross heading error of consumer-grade attitude) it finds too few
    // correct matches, and without a usable prior it is not tried: the
    // exhaustive search, which assumes nothing of the prior.
    result.exhaustive = true;
    Clock::time_point t = Clock::now();
    const int k = std::max(2, options.num_guided_neighbours);
    const ExhaustiveCandidates candidates = ExhaustiveSearch(image1, image2, k);
    PairMatchStats stats;
    stats.num_features1 = static_cast<int>(image1.features.size());
    stats.num_features2 = static_cast<int>(image2.features.size());
    // Lowe's test on the best two of all the other image.
    result.putative = SelectMutual(
        candidates, options, [](int, int) { return true; }, &stats);
    result.exhaustive_search_seconds = SecondsSince(t);
    t = Clock::now();
    result.geometry = VerifyMatches(image1, image2, result.putative, options);
    result.success = result.geometry.config != TwoViewConfig::UNDEFINED;
    result.stats = stats;
    if (result.success) {
      // Guided by the verified geometry: the best two among the k nearest
      // that lie within max_epipolar_error_px of the epipolar line (the
      // candidates that verification would accept), so that a similar
      // descriptor elsewhere in the image (repetitive texture) no longer
      // rejects a match; verified again. Kept when it verifies more.
      const Eigen::Matrix3d e = result.geometry.essential;
      const double focal = 0.5 * (image1.FocalPx() + image2.FocalPx());
      std::vector<FeatureMatch> guided = SelectMutual(
          candidates,
          options,
          [&](int i, int j) {
            return SampsonDistancePx(
                       e, image1.normalized[i], image2.normalized[j], focal) <=
                   options.max_epipolar_error_px;
          },
          &stats);
      TwoViewGeometry geometry = VerifyMatches(image1, image2, guided, options);
      if (geometry.inlier_matches.size() >
          result.geometry.inlier_matches.size()) {
        result.putative = std::move(guided);
        result.geometry = std::move(geometry);
        result.stats = stats;
      }
    }
    result.exhaustive_verify_seconds = SecondsSince(t);
  }
  result.stats.num_inliers =
      static_cast<int>(result.geometry.inlier_matches.size());
  result.stats.seconds = SecondsSince(start);
  return result;
}

std::string PairMatchResult::BriefReport() const {
  std::ostringstream out;
  out << (success ? "verified" : "failed")
      << (guided ? (exhaustive ? " (guided failed, exhaustive)" : " (guided)")
                 : " (exhaustive)")
      << ": features " << stats.num_features1 << "/" << stats.num_features2
      << ", no candidate " << stats.num_no_candidate << ", ratio rejected "
      << stats.num_ratio_rejected << ", mutual rejected "
      << stats.num_mutual_rejected << ", putative " << stats.num_putative
      << ", inliers " << stats.num_inliers << ", " << stats.seconds
      << " s (guided search " << guided_search_seconds << " + verification "
      << guided_verify_seconds << ", exhaustive search "
      << exhaustive_search_seconds << " + verification "
      << exhaustive_verify_seconds << ")";
  return out.str();
}

}  // namespace aat

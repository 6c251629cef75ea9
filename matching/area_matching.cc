// SPDX-License-Identifier: BSD-3-Clause
#include "matching/area_matching.h"

#include "core/logging.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "matching/track_footprint.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

namespace aat {
namespace {

// One projection to search: point t in the target image, from the point's
// observation `reference` (index into its observations: its track's
// keypoints, then its matches of earlier rounds).
struct Search {
  int point = -1;
  int reference = -1;
  Eigen::Vector2d predicted = Eigen::Vector2d::Zero();  // target pixel
  // d target pixel / d template pixel: the geometric map times the
  // template's sampling step.
  Eigen::Matrix2d affine = Eigen::Matrix2d::Identity();
  double radius_px = 0.0;
  float scale_px = 0.0f;  // the reference keypoint's scale, in the target
  // Tried only when the search before it (same point, the first reference)
  // found nothing.
  bool fallback = false;
};

// The template's level for a keypoint of SIFT scale `scale_px`: grey values
// every 2^level px, where the feature's scale is about 2 samples.
int LevelOf(const Keypoint& kp) {
  if (!(kp.scale_px > 4.0f)) return 0;
  return std::min(3,
                  static_cast<int>(std::floor(std::log2(kp.scale_px / 2.0f))));
}

enum class Outcome {
  kFound,
  kTextureless,
  kLowCorrelation,
  kAmbiguous,
  kNotConverged,
};

bool InsideWithMargin(const Eigen::Vector2d& pixel,
                      const Camera& camera,
                      double margin) {
  return pixel.x() >= margin && pixel.y() >= margin &&
         pixel.x() <= camera.width_px - 1.0 - margin &&
         pixel.y() <= camera.height_px - 1.0 - margin;
}

// The target pixel of reference pixel `pixel`: its ray cut with the plane
// through `point` of normal `normal`.
std::optional<Eigen::Vector2d> Transfer(const TriangulationInput& reference,
                                        const TriangulationInput& target,
                                        const Eigen::Vector3d& point,
                                        const Eigen::Vector3d& normal,
                                        const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d d = RayInMapping(reference, pixel);
  const double denominator = normal.dot(d);
  if (std::abs(denominator) < 1e-9) return std::nullopt;
  const double lambda =
      normal.dot(point - reference.eo.center_in_mapping) / denominator;
  if (!(lambda > 0.0)) return std::nullopt;
  return PixelInImage(target, reference.eo.center_in_mapping + lambda * d);
}

// The affine part of the reference -> target map at the reference
// observation: central differences over the template's half size.
std::optional<Eigen::Matrix2d> LocalAffine(const TriangulationInput& reference,
                                           const TriangulationInput& target,
                                           const Eigen::Vector3d& point,
                                           const Eigen::Vector2d& at,
                                           double step) {
  const Eigen::Vector3d normal =
      ((reference.eo.center_in_mapping - point).normalized() +
       (target.eo.center_in_mapping - point).normalized())
          .normalized();
  Eigen::Matrix2d a;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector2d delta = step * Eigen::Vector2d::Unit(k);
    const auto plus = Transfer(reference, target, point, normal, at + delta);
    const auto minus = Transfer(reference, target, point, normal, at - delta);
    if (!plus || !minus) return std::nullopt;
    a.col(k) = (*plus - *minus) / (2.0 * step);
  }
  return a;
}

// The template of a keypoint: (2r+1)^2 grey values around it, every
// 2^level px; pyramid[l] is the image reduced l times by cv::pyrDown, whose
// pixel i lies at 2i of the level above.
cv::Mat CutTemplate(const std::vector<cv::Mat>& pyramid,
                    const Keypoint& kp,
                    int radius) {
  const int level = LevelOf(kp);
  const float f = 1.0f / static_cast<float>(1 << level);
  cv::Mat patch;
  cv::getRectSubPix(pyramid[level],
                    cv::Size(2 * radius + 1, 2 * radius + 1),
                    cv::Point2f(kp.x_px * f, kp.y_px * f),
                    patch,
                    CV_32F);
  return patch;
}

// The coarse search and the refinement of one projection. Where the map
// shrinks the target (it sees the point larger), the target is low-passed
// before it is resampled into the template's frame; where it enlarges it,
// the template is: both then carry the detail of the coarser one.
Outcome MatchOne(const cv::Mat& target,
                 const cv::Mat& full_patch,
                 const Search& s,
                 const AreaMatchingOptions& options,
                 Eigen::Vector2d* pixel,
                 double* correlation) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(full_patch, mean, stddev);
  if (stddev[0] < options.min_template_std) return Outcome::kTextureless;
  const int r = options.patch_radius_px;
  const Eigen::Vector2d sv =
      Eigen::JacobiSVD<Eigen::Matrix2d>(s.affine).singularValues();
  const int reach = static_cast<int>(std::ceil(s.radius_px / sv(1)));
  // The target around the projection, as far as the search window reaches.
  const int half = static_cast<int>(std::ceil(sv(0) * (r + reach))) + 3;
  const cv::Rect crop =
      cv::Rect(static_cast<int>(std::floor(s.predicted.x())) - half,
               static_cast<int>(std::floor(s.predicted.y())) - half,
               2 * half + 2,
               2 * half + 2) &
      cv::Rect(0, 0, target.cols, target.rows);
  const Eigen::Vector2d corner(crop.x, crop.y);
  cv::Mat input;
  target(crop).convertTo(input, CV_32F);
  // Anti-aliasing: sigma 0.5 sqrt(s^2 - 1) px of the finer image.
  if (sv(0) > 1.05) {
    cv::GaussianBlur(
        input, input, cv::Size(), 0.5 * std::sqrt(sv(0) * sv(0) - 1.0));
  }
  // A new buffer for the blurred template: `full_patch` is shared by the
  // searches of every target (a Mat copy would share it, and the blur would
  // write into it, for the other searches and threads too).
  cv::Mat patch;
  if (sv(1) < 1.0 / 1.05) {
    const double s_inv = 1.0 / sv(1);
    cv::GaussianBlur(
        full_patch, patch, cv::Size(), 0.5 * std::sqrt(s_inv * s_inv - 1.0));
  } else {
    patch = full_patch;
  }
  // The target resampled into the template's frame over the search window:
  // window pixel (u, v) is target pixel predicted + A ((u, v) - (r + reach)).
  const int size = 2 * (r + reach) + 1;
  const Eigen::Vector2d origin =
      s.predicted - s.affine * Eigen::Vector2d::Constant(r + reach) - corner;
  const cv::Matx23d to_input(s.affine(0, 0),
                             s.affine(0, 1),
                             origin.x(),
                             s.affine(1, 0),
                             s.affine(1, 1),
                             origin.y());
  cv::Mat window;
  cv::warpAffine(input,
                 window,
                 to_input,
                 cv::Size(size, size),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  cv::Mat ncc;
  cv::matchTemplate(window, patch, ncc, cv::TM_CCOEFF_NORMED);
  double best = -1.0;
  cv::Point at;
  cv::minMaxLoc(ncc, nullptr, &best, nullptr, &at);
  if (!(best >= options.min_coarse_correlation)) {
    return Outcome::kLowCorrelation;
  }
  // The shift of the peak, in template pixels, and in target pixels.
  const Eigen::Vector2d shift(at.x - reach, at.y - reach);
  if ((s.affine * shift).norm() > s.radius_px + 0.5) {
    return Outcome::kLowCorrelation;  // the best fit lies outside the radius
  }
  // The best other local peak more than 2 px away.
  double second = -1.0;
  for (int v = 0; v < ncc.rows; ++v) {
    for (int u = 0; u < ncc.cols; ++u) {
      if (std::abs(u - at.x) <= 2 && std::abs(v - at.y) <= 2) continue;
      const float c = ncc.at<float>(v, u);
      if (c <= second) continue;
      bool peak = true;
      for (int dv = -1; dv <= 1 && peak; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= ncc.cols ||
              vv >= ncc.rows) {
            continue;
          }
          if (ncc.at<float>(vv, uu) > c) {
            peak = false;
            break;
          }
        }
      }
      if (peak) second = c;
    }
  }
  if (best - second < options.min_peak_margin) return Outcome::kAmbiguous;

  // Refinement on the same crop, from the coarse match.
  const Eigen::Vector2d coarse = s.predicted + s.affine * shift;
  // Template pixel (u, v) -> crop pixel: coarse + A ((u, v) - r) - corner.
  const Eigen::Vector2d t0 =
      coarse - s.affine * Eigen::Vector2d::Constant(r) - corner;
  cv::Mat warp = (cv::Mat_<float>(2, 3) << s.affine(0, 0),
                  s.affine(0, 1),
                  t0.x(),
                  s.affine(1, 0),
                  s.affine(1, 1),
                  t0.y());
  double rho = 0.0;
  try {
    rho = cv::findTransformECC(
        patch,
        input,
        warp,
        cv::MOTION_AFFINE,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                         options.max_iterations,
                         1e-4),
        cv::noArray(),
        1);
  } catch (const cv::Exception&) {
    return Outcome::kNotConverged;  // the correlation diverged
  }
  Eigen::Matrix2d refined;
  refined << warp.at<float>(0, 0), warp.at<float>(0, 1), warp.at<float>(1, 0),
      warp.at<float>(1, 1);
  const Eigen::Vector2d found =
      refined * Eigen::Vector2d::Constant(r) +
      Eigen::Vector2d(warp.at<float>(0, 2), warp.at<float>(1, 2)) + corner;
  const Eigen::Vector2d change =
      Eigen::JacobiSVD<Eigen::Matrix2d>(s.affine.inverse() * refined)
          .singularValues();
  if (!found.allFinite() || (found - s.predicted).norm() > s.radius_px + 0.5 ||
      change(0) > 1.2 || change(1) < 1.0 / 1.2) {
    return Outcome::kNotConverged;
  }
  if (!(rho >= options.min_correlation)) return Outcome::kLowCorrelation;
  *pixel = found;
  *correlation = rho;
  return Outcome::kFound;
}

// A match as a keypoint of its image.
Keypoint KeypointOf(const AreaMatch& m) {
  Keypoint kp;
  kp.x_px = static_cast<float>(m.pixel.x());
  kp.y_px = static_cast<float>(m.pixel.y());
  kp.scale_px = m.scale_px;
  return kp;
}

// An observation of a point: a keypoint of its track or a match of an
// earlier round.
struct Observation {
  ImageId image_id = kInvalidImageId;
  Keypoint keypoint;
};

struct Searches {
  std::vector<ImageId> targets;
  std::vector<std::vector<Search>> of_target;
};

// A point as the searches see it: its position and the RMS reprojection
// error of its observations, px.
struct PointState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double rms_px = 0.0;
};

// The point intersected again from its observations (linear, as the first
// triangulation); unchanged when the rays do not intersect.
PointState Reintersect(const PointState& before,
                       const std::vector<Observation>& observations,
                       const std::map<ImageId, TriangulationInput>& images) {
  std::vector<Eigen::Vector3d> centers, directions;
  for (const Observation& o : observations) {
    const TriangulationInput& input = images.at(o.image_id);
    centers.push_back(input.eo.center_in_mapping);
    directions.push_back(RayInMapping(input, o.keypoint.Pixel()));
  }
  PointState after;
  if (!IntersectRays(centers, directions, &after.position)) return before;
  double sum = 0.0;
  for (const Observation& o : observations) {
    const auto pixel = PixelInImage(images.at(o.image_id), after.position);
    if (!pixel) return before;
    sum += (*pixel - o.keypoint.Pixel()).squaredNorm();
  }
  after.rms_px = std::sqrt(sum / static_cast<double>(observations.size()));
  return after;
}

// The searches of the `active` points (geometry only), per target image.
Searches PlanSearches(const std::vector<PointState>& points,
                      const std::vector<std::vector<Observation>>& observations,
                      const std::vector<char>& active,
                      const std::map<ImageId, TriangulationInput>& images,
                      const TrackPoints& track_points,
                      const AreaMatchingOptions& options,
                      AreaMatchingReport* report) {
  const int r = options.patch_radius_px;
  Searches searches;
  for (const auto& [image_id, input] : images) {
    if (input.camera == nullptr || input.keypoints == nullptr) continue;
    std::vector<Search> own;
    for (int t : track_points.SeenBy(input)) {
      if (!active[t]) continue;
      const Eigen::Vector3d& x = points[t].position;
      bool observed = false;
      for (const Observation& o : observations[t]) {
        observed |= o.image_id == image_id;
      }
      if (observed) continue;
      const auto predicted = PixelInImage(input, x);
      if (!predicted || !InsideWithMargin(*predicted, *input.camera, r)) {
        continue;
      }
      const double radius =
          std::clamp(options.residual_factor * points[t].rms_px,
                     options.min_search_radius_px,
                     options.max_search_radius_px);
      // The references: the observations whose maps into the target are the
      // least distorted (largest |log| of the affine's singular values); the
      // second is tried where the first finds nothing.
      struct Candidate {
        double distortion = 0.0;
        int k = -1;
        Eigen::Matrix2d affine;
        Eigen::Vector2d sv;
      };
      std::vector<Candidate> candidates;
      for (size_t k = 0; k < observations[t].size(); ++k) {
        const Observation& o = observations[t][k];
        const TriangulationInput& ref = images.at(o.image_id);
        if (!InsideWithMargin(o.keypoint.Pixel(),
                              *ref.camera,
                              (1 << LevelOf(o.keypoint)) * (r + 2.0))) {
          continue;
        }
        const auto a = LocalAffine(
            ref, input, x, o.keypoint.Pixel(), static_cast<double>(r));
        if (!a) continue;
        const Eigen::Vector2d v =
            Eigen::JacobiSVD<Eigen::Matrix2d>(*a).singularValues();
        candidates.push_back(
            {std::max(std::abs(std::log(v(0))), std::abs(std::log(v(1)))),
             static_cast<int>(k),
             *a,
             v});
      }
      std::sort(candidates.begin(),
                candidates.end(),
                [](const Candidate& a, const Candidate& b) {
                  return a.distortion < b.distortion;
                });
      bool counted = false;
      bool first = true;
      for (const Candidate& c : candidates) {
        const Keypoint& kp = observations[t][c.k].keypoint;
        const double step = static_cast<double>(1 << LevelOf(kp));
        // The window of the coarse search must lie inside the format.
        const double reach = std::ceil(
            radius /
            (step * std::max(c.sv(1), 1.0 / options.max_affine_scale)));
        if (!InsideWithMargin(
                *predicted,
                *input.camera,
                step * std::min(c.sv(0), options.max_affine_scale) *
                        (r + reach) +
                    4.0)) {
          continue;
        }
        if (!counted) {
          ++report->num_searches;
          counted = true;
        }
        if (!(c.sv(0) <= options.max_affine_scale) ||
            !(c.sv(1) >= 1.0 / options.max_affine_scale)) {
          if (first) ++report->num_distorted;
          break;  // the later candidates are more distorted still
        }
        const float scale =
            kp.scale_px * static_cast<float>(std::sqrt(c.sv(0) * c.sv(1)));
        own.push_back(
            {t, c.k, *predicted, step * c.affine, radius, scale, !first});
        if (!first) break;
        first = false;
      }
    }
    if (!own.empty()) {
      searches.targets.push_back(image_id);
      searches.of_target.push_back(std::move(own));
    }
  }
  return searches;
}

// The images of the searches, read through `load` by any thread: an image
// that cannot be read or is not of its camera's size is empty. Decoded
// images are kept when `cache` (all fit in memory), so that the passes and
// rounds read each once.
class ImageCache {
 public:
  ImageCache(const std::map<ImageId, TriangulationInput>& images,
             const ImageSource& load,
             bool cache)
      : images_(images), load_(load), cache_(cache) {}

  cv::Mat Read(ImageId image_id) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = cached_.find(image_id);
      if (it != cached_.end()) return it->second;
    }
    cv::Mat image = load_(image_id);
    const Camera& camera = *images_.at(image_id).camera;
    if (image.empty() || image.type() != CV_8UC1 ||
        image.cols != camera.width_px || image.rows != camera.height_px) {
      image = cv::Mat();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (image.empty()) unreadable_.insert(image_id);
    if (cache_) cached_[image_id] = image;
    return image;
  }

  // Images found unreadable so far (not thread-safe: once the reads are
  // done).
  int NumUnreadable() const { return static_cast<int>(unreadable_.size()); }

 private:
  const std::map<ImageId, TriangulationInput>& images_;
  const ImageSource& load_;
  const bool cache_;
  std::mutex mutex_;
  std::map<ImageId, cv::Mat> cached_;
  std::set<ImageId> unreadable_;
};

// Templates by (point, observation index).
using Templates = std::map<std::pair<int, int>, cv::Mat>;

// The templates the searches use, cut image by image in parallel (each
// reference image read and its pyramid built once); an unreadable
// reference image leaves its templates empty.
Templates CutTemplates(
    const Searches& searches,
    const std::vector<std::vector<Observation>>& observations,
    ImageCache* cache,
    const AreaMatchingOptions& options) {
  std::map<ImageId, std::vector<std::pair<int, int>>> wanted;
  Templates patches;
  for (const std::vector<Search>& own : searches.of_target) {
    for (const Search& s : own) {
      wanted[observations[s.point][s.reference].image_id].emplace_back(
          s.point, s.reference);
      patches[{s.point, s.reference}];
    }
  }
  std::vector<ImageId> references;
  for (auto& [image_id, list] : wanted) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    references.push_back(image_id);
  }
  ParallelFor(
      static_cast<int64_t>(references.size()),
      options.num_threads,
      [&](int64_t i) {
        const ImageId image_id = references[i];
        const cv::Mat image = cache->Read(image_id);
        if (image.empty()) return;
        const auto& list = wanted.at(image_id);
        int levels = 0;
        for (const auto& [t, k] : list) {
          levels = std::max(levels, LevelOf(observations[t][k].keypoint));
        }
        std::vector<cv::Mat> pyramid = {image};
        for (int l = 0; l < levels; ++l) {
          cv::Mat down;
          cv::pyrDown(pyramid.back(), down);
          pyramid.push_back(down);
        }
        for (const auto& [t, k] : list) {
          // Distinct map entries, created above: no lock needed.
          patches.at({t, k}) = CutTemplate(
              pyramid, observations[t][k].keypoint, options.patch_radius_px);
        }
      });
  return patches;
}

// What the searches in one target image gave: its matches in search order
// and the count of each Outcome.
struct TargetResult {
  std::vector<AreaMatch> found;
  std::array<int, 5> outcomes = {0, 0, 0, 0, 0};
};

// The searches of one target image: a fallback search only where the one
// before it (the point's first reference) found nothing.
TargetResult SearchTarget(
    const cv::Mat& image,
    ImageId image_id,
    const std::vector<Search>& own,
    const Templates& patches,
    const std::vector<std::vector<Observation>>& observations,
    const AreaMatchingOptions& options) {
  TargetResult result;
  bool previous_found = false;
  for (size_t j = 0; j < own.size(); ++j) {
    const Search& s = own[j];
    if (s.fallback && previous_found) continue;
    previous_found = false;
    const cv::Mat& patch = patches.at({s.point, s.reference});
    if (patch.empty()) continue;  // reference image unreadable
    Eigen::Vector2d pixel;
    double rho = 0.0;
    const Outcome outcome = MatchOne(image, patch, s, options, &pixel, &rho);
    // A failure is counted once, by the projection's last attempt.
    const bool retried =
        outcome != Outcome::kFound && j + 1 < own.size() && own[j + 1].fallback;
    if (!retried) ++result.outcomes[static_cast<int>(outcome)];
    if (outcome != Outcome::kFound) continue;
    previous_found = true;
    result.found.push_back({s.point,
                            image_id,
                            pixel,
                            rho,
                            observations[s.point][s.reference].image_id,
                            s.scale_px});
  }
  return result;
}

// Bytes of all the images' grey values (one byte a pixel).
int64_t TotalImageBytes(const std::map<ImageId, TriangulationInput>& images) {
  int64_t total_bytes = 0;
  for (const auto& [image_id, input] : images) {
    if (input.camera == nullptr) continue;
    total_bytes +=
        static_cast<int64_t>(input.camera->width_px) * input.camera->height_px;
  }
  return total_bytes;
}

}  // namespace

bool AreaMatchingOptions::Check() const {
  CHECK_OPTION_GE(patch_radius_px, 2);
  CHECK_OPTION_GT(min_search_radius_px, 0.0);
  CHECK_OPTION_GE(max_search_radius_px, min_search_radius_px);
  CHECK_OPTION_GE(residual_factor, 0.0);
  CHECK_OPTION_GT(min_coarse_correlation, 0.0);
  CHECK_OPTION_LE(min_coarse_correlation, 1.0);
  CHECK_OPTION_GT(min_correlation, 0.0);
  CHECK_OPTION_LE(min_correlation, 1.0);
  CHECK_OPTION_GE(min_peak_margin, 0.0);
  CHECK_OPTION_GE(min_template_std, 0.0);
  CHECK_OPTION_GE(max_affine_scale, 1.0);
  CHECK_OPTION_GT(max_iterations, 0);
  CHECK_OPTION_GE(max_rounds, 1);
  CHECK_OPTION_GE(max_cached_image_bytes, 0);
  return true;
}

std::string AreaMatchingReport::BriefReport() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << "area matching: " << num_added << " observations added to "
      << num_extended_points << " of " << num_points << " points ("
      << num_searches << " projections searched; not found: textureless "
      << num_textureless << ", foreshortened " << num_distorted
      << ", low correlation " << num_low_correlation << ", ambiguous "
      << num_ambiguous << ", not converged " << num_not_converged;
  if (num_unreadable_images > 0) {
    out << ", images unreadable " << num_unreadable_images;
  }
  out << "); mean track length " << mean_length_before << " -> "
      << mean_length_after;
  out.precision(1);
  out << "; " << seconds << " s";
  return out.str();
}

std::vector<AreaMatch> MatchTracksByArea(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const ImageSource& load,
    const AreaMatchingOptions& options,
    AreaMatchingReport* report) {
  THROW_CHECK(options.Check());
  const auto start = Clock::now();
  // OpenCV's own threads off while the searches run in ours (restored on
  // return).
  struct OpenCvThreads {
    int saved = cv::getNumThreads();
    OpenCvThreads() { cv::setNumThreads(0); }
    ~OpenCvThreads() { cv::setNumThreads(saved); }
  } opencv_threads;
  AreaMatchingReport local;
  if (report == nullptr) report = &local;
  *report = AreaMatchingReport();
  report->num_points = static_cast<int>(points.size());
  std::vector<size_t> lengths;
  for (const TriangulatedTrack& p : points) {
    lengths.push_back(p.track.elements.size());
  }
  report->mean_length_before = MeanTrackLength(lengths);
  report->mean_length_after = report->mean_length_before;
  if (!options.enabled || points.empty()) return {};

  // Each point's observations: its track's keypoints, then its matches.
  std::vector<std::vector<Observation>> observations(points.size());
  for (size_t t = 0; t < points.size(); ++t) {
    for (const TrackElement& e : points[t].track.elements) {
      const auto it = images.find(e.image_id);
      if (it == images.end() || it->second.keypoints == nullptr) continue;
      observations[t].push_back(
          {e.image_id, (*it->second.keypoints)[e.point2d_index]});
    }
  }
  ImageCache cache(
      images, load, TotalImageBytes(images) <= options.max_cached_image_bytes);
  const TrackPoints track_points(points);
  std::vector<PointState> states;
  states.reserve(points.size());
  for (const TriangulatedTrack& p : points) {
    states.push_back({p.position_in_mapping, p.RmsErrorPx()});
  }
  std::vector<AreaMatch> matches;
  // Round 1 searches every point; a later round only the points the round
  // before extended, whose new observations may be closer to an image that
  // failed.
  std::vector<char> active(points.size(), 1);
  for (int round = 0; round < options.max_rounds; ++round) {
    ++report->num_rounds;
    const Searches searches = PlanSearches(
        states, observations, active, images, track_points, options, report);
    const Templates patches =
        CutTemplates(searches, observations, &cache, options);
    const size_t num_targets = searches.targets.size();
    std::vector<TargetResult> results(num_targets);
    ParallelFor(
        static_cast<int64_t>(num_targets), options.num_threads, [&](int64_t i) {
          const ImageId image_id = searches.targets[i];
          const cv::Mat image = cache.Read(image_id);
          if (image.empty()) return;
          results[i] = SearchTarget(image,
                                    image_id,
                                    searches.of_target[i],
                                    patches,
                                    observations,
                                    options);
        });

    std::fill(active.begin(), active.end(), 0);
    int added = 0;
    for (const TargetResult& result : results) {
      report->num_textureless += result.outcomes[1];
      report->num_low_correlation += result.outcomes[2];
      report->num_ambiguous += result.outcomes[3];
      report->num_not_converged += result.outcomes[4];
      for (const AreaMatch& m : result.found) {
        observations[m.point].push_back({m.image_id, KeypointOf(m)});
        active[m.point] = 1;
        matches.push_back(m);
        ++added;
      }
    }
    for (size_t t = 0; t < points.size(); ++t) {
      if (active[t])
        states[t] = Reintersect(states[t], observations[t], images);
    }
    // Rounds stop when they find little (below 2 % of all found so far).
    if (added == 0 ||
        (round > 0 && added < 0.02 * static_cast<double>(matches.size()))) {
      break;
    }
  }

  std::sort(matches.begin(),
            matches.end(),
            [](const AreaMatch& a, const AreaMatch& b) {
              return std::tie(a.point, a.image_id) <
                     std::tie(b.point, b.image_id);
            });
  report->num_unreadable_images = cache.NumUnreadable();
  report->num_added = static_cast<int>(matches.size());
  for (const AreaMatch& m : matches) ++lengths[m.point];
  for (size_t i = 0; i < matches.size(); ++i) {
    if (i == 0 || matches[i].point != matches[i - 1].point) {
      ++report->num_extended_points;
    }
  }
  report->mean_length_after = MeanTrackLength(lengths);
  report->seconds = SecondsSince(start);
  return matches;
}

std::vector<FeatureTrack> AddAreaMatches(
    const std::vector<TriangulatedTrack>& points,
    const std::vector<AreaMatch>& matches,
    std::map<ImageId, std::vector<Keypoint>>* keypoints) {
  std::vector<FeatureTrack> tracks;
  tracks.reserve(points.size());
  for (const TriangulatedTrack& p : points) tracks.push_back(p.track);
  for (const AreaMatch& m : matches) {
    THROW_CHECK_GE(m.point, 0);
    THROW_CHECK_LT(m.point, static_cast<int>(points.size()));
    std::vector<Keypoint>& own = (*keypoints)[m.image_id];
    own.push_back(KeypointOf(m));
    tracks[m.point].elements.push_back(
        {m.image_id, static_cast<uint32_t>(own.size() - 1)});
  }
  for (FeatureTrack& t : tracks) {
    std::sort(t.elements.begin(), t.elements.end());
  }
  return tracks;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Descriptor matching of an image pair guided by the GNSS/IMU priors, and
// its geometric verification (DESIGN.md section 5).
//
// 1. Nearest neighbours (L2 on the uint8 RootSIFT values): by position
//    within the prior band (the spatial guided search, the default), by an
//    exact exhaustive search (no usable prior, or the fallback; step 2), or
//    (spatial_guided_search off) by a FLANN kd-tree (Muja & Lowe 2009, "Fast
//    approximate nearest neighbors with automatic algorithm configuration",
//    VISAPP) over the descriptors of each image.
// 2. Guidance by the priors: the relative orientation predicted by the two
//    prior EOs gives the essential matrix E = [t]x R (cam2_from_cam1 in the
//    computer-vision camera frame Pcv = diag(1,-1,-1) R^T (X - X0)). A
//    candidate must lie within `band_px` of the epipolar line of the query
//    and, when a terrain height range is known, within `band_px` of the
//    segment of that line between the projections of the query ray's
//    intersections with the heights min and max. The band follows from the
//    priors' sigmas: a position error s_X shifts an image point by about
//    f s_X / D (D: object distance), an attitude error s_a by f s_a, both
//    images contribute, so band = n_sigma f sqrt(2 (s_a^2 + (s_X/D)^2)) +
//    min_band_px (f: focal length in px).
//    With spatial_guided_search (the default) the candidates are found by
//    position: every keypoint inside the band around the segment (see
//    MatchingOptions). Otherwise the
//    query's k nearest descriptors are searched (k = num_guided_neighbours
//    with guidance, 2 without); the best two inside the band enter Lowe's
//    ratio test (Lowe 2004, section 7.1). When fewer than two of the k lie
//    inside the band, the k-th distance serves as the second: a lower bound
//    of the true second distance, so the test never accepts what the exact
//    test would reject.
//    Without guidance (no prior, or a prior too uncertain to narrow the
//    search, see max_guided_band_share) the search is exhaustive and exact
//    (exhaustive_search.h):
//    every descriptor of image 1 against every descriptor of image 2 by one
//    matrix product of the descriptor matrices (squared L2 distance
//    |a|^2 + |b|^2 - 2 a.b; the uint8 descriptors make every product and
//    sum an integer below 2^24, so the float products are exact and the
//    result does not depend on the order of summation), the best two per
//    row and per column giving both directions of the search at once; as
//    COLMAP's CPU brute-force matcher (ratio test, maximum descriptor angle,
//    cross check).
// 3. Mutual check: the same search from image 2 to image 1 must return the
//    same pair.
// 4. Verification: the essential matrix of the putative matches by OpenCV's
//    USAC with MAGSAC++ scoring (Barath et al. 2020, "MAGSAC++, a fast,
//    reliable and accurate robust estimator", CVPR) on undistorted
//    normalised coordinates scaled by a common focal length; inliers are the
//    matches whose Sampson distance under the estimate is at most
//    max_epipolar_error_px; the pair is verified when at least
//    min_num_inliers remain.
// 5. Fallback (MatchImagePair): a guided pair that fails verification (a
//    prior that is grossly wrong, e.g. a heading off by 180 deg) is matched
//    again by the exhaustive search of step 2; a pair whose prior band is too
//    wide to guide (PriorGuidanceApplies) goes to it directly.

#include "core/camera.h"
#include "core/scene.h"
#include "core/units.h"
#include "matching/database.h"
#include "matching/feature_types.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace aat {

struct MatchingOptions {
  // Lowe's ratio of the best to the second-best descriptor distance (L2),
  // (0, 1], of the exhaustive and the kd-tree search.
  double max_ratio = 0.8;
  // Keep only matches that are mutual nearest neighbours.
  bool mutual_check = true;
  // FLANN index of the guided descriptor search (spatial_guided_search
  // off): by default one kd-tree (FLANN's KDTreeSingleIndex), built
  // deterministically, so a run (and a resumed run) gives the same matches
  // every time. With `randomized_trees`, `num_trees` randomised kd-trees
  // (KDTreeIndex): FLANN 1.9 shuffles them from std::random_device, so the
  // matches vary from run to run. Leaves checked per query: `num_checks`
  // (>= 1; more: more exact, slower).
  bool randomized_trees = false;
  int num_trees = 4;
  int num_checks = 256;
  // Pairs matched in parallel by `aat match`; 0 = hardware concurrency.
  int num_threads = 2;

  // Guidance by the prior epipolar geometry (needs both prior EOs).
  bool use_prior_guidance = true;
  // Neighbours searched per query when guided, >= 2 (descriptor search).
  int num_guided_neighbours = 10;
  // Guided search by position instead of by descriptor (when the prior has
  // a height range): the candidates of a query are exactly the keypoints of
  // the other image within band_px of its segment (found on a grid of the
  // keypoints), compared by descriptor distance one by one; the ratio test
  // compares the best of them with the best other keypoint within
  // spatial_second_band_factor (>= 1) times the band (stricter than the best
  // two inside the band: a similar descriptor just outside it is as
  // ambiguous).
  // With GNSS/IMU priors a segment holds a few to a few dozen keypoints, so
  // this replaces the kd-tree search (most of the matching time) by a few
  // dozen distance computations per query; the kd-tree path serves pairs
  // without guidance.
  bool spatial_guided_search = true;
  double spatial_second_band_factor = 3.0;
  // Spatial and exhaustive search: the best candidate's descriptor must lie
  // within this angle of the query's (unit-norm descriptors; COLMAP's
  // SiftMatching.max_distance), rad in (0, pi]. Where a segment holds few
  // keypoints the ratio test has little to compare with; this rejects the
  // candidates that resemble the query in no way.
  double max_descriptor_angle_rad = 0.7;
  // Spatial search: Lowe's ratio, (0, 1]. Stricter than max_ratio because
  // the candidates are only those near the segment, not the whole image.
  double spatial_max_ratio = 0.75;
  // Guided search only when the prior's band (band_px) is at most this
  // share of the shorter side of either image, in (0, 1]; a wider band
  // (consumer-grade attitudes: degrees) narrows the candidates of the
  // spatial search (spatial_second_band_factor times the band on both sides
  // of the segment) to most of the image, so the pair goes straight to the
  // exhaustive search. 0.1: the wide band of the spatial search covers at
  // most 60 % of the shorter side.
  double max_guided_band_share = 0.1;
  // Sigmas of the prior EOs (per image): position in m (>= 0), attitude in
  // rad (>= 0). Include the uncertainty of an uncalibrated boresight here.
  double prior_position_sigma_m = 0.1;
  double prior_attitude_sigma_rad = MgonToRad(10.0);
  // Width of the band in sigmas (> 0) plus a floor for the keypoint
  // localisation and the lens model, px (>= 0).
  double num_sigmas = 3.0;
  double min_band_px = 3.0;

  // Verification: maximum Sampson distance of an inlier, px (> 0).
  double max_epipolar_error_px = 1.0;
  // USAC confidence in (0, 1) and maximum iterations (>= 1).
  double ransac_confidence = 0.9999;
  int ransac_max_iterations = 10000;
  // Minimum number of verified matches of a pair, >= 5.
  int min_num_inliers = 15;

  bool Check() const;
};

// Prior epipolar geometry of a pair from the prior EOs.
struct EpipolarPrior {
  ExteriorOrientation eo1, eo2;
  // cam2_from_cam1 in the computer-vision frames: P2 = R P1 + t.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();  // n2^T E n1 = 0
  double band_px = 0.0;
  // Terrain height range (mapping frame Z, m) for the segment test; used
  // when min < max.
  double min_height_m = 0.0;
  double max_height_m = 0.0;
  bool HasHeightRange() const { return min_height_m < max_height_m; }
};

// Half-width of the prior's band in px for a focal length of `focal_px` and
// a camera-to-terrain distance D (> 0): num_sigmas f sqrt(2 (sa^2 + (sx/D)^2))
// + min_band_px, with sa, sx the prior attitude and position sigmas (the
// prior errors of two images). It also bounds the reprojection error of a
// tie point triangulated from prior EOs.
double PriorBandPx(double focal_px,
                   double object_distance_m,
                   const MatchingOptions& options);

// Whether a guided search can work for the pair: band_px at most
// max_guided_band_share of the shorter side of both cameras' images (and
// use_prior_guidance set). Depends on the cameras, the EOs' heights and the
// sigmas only, so it is known before any feature is read.
bool PriorGuidanceApplies(const EpipolarPrior& prior,
                          const Camera& camera1,
                          const Camera& camera2,
                          const MatchingOptions& options);

// E, band and height range predicted from the prior EOs. `object_distance_m`
// (> 0) is the typical camera-to-terrain distance D of the band formula.
EpipolarPrior PredictEpipolarGeometry(const Camera& camera1,
                                      const ExteriorOrientation& eo1,
                                      const Camera& camera2,
                                      const ExteriorOrientation& eo2,
                                      double object_distance_m,
                                      double min_height_m,
                                      double max_height_m,
                                      const MatchingOptions& options);

// Computer-vision camera frame of an EO: Pcv = CvCameraFromMapping(eo) (X -
// X0).
Eigen::Matrix3d CvCameraFromMapping(const ExteriorOrientation& eo);

// Undistorted normalised CV coordinates (X/Z, Y/Z) of pixels of `camera`.
Eigen::Vector2d NormalizedFromPixel(const Camera& camera,
                                    const Eigen::Vector2d& col_row);
// And back (with distortion): pixel of a normalised CV coordinate.
Eigen::Vector2d PixelFromNormalized(const Camera& camera,
                                    const Eigen::Vector2d& normalized);

// Descriptor index of one image (FLANN kd-trees; the FLANN types stay in
// matcher.cc). Thread-safe for concurrent searches once built.
class FeatureIndex {
 public:
  // num_trees 0: a single deterministic kd-tree; > 0: randomised trees.
  FeatureIndex(const cv::Mat& descriptors, int num_trees);
  ~FeatureIndex();
  // k nearest neighbours of each row of `queries` (CV_8UC1 x 128):
  // indices (-1 when fewer than k) and squared L2 distances, row-major k per
  // query.
  void Search(const cv::Mat& queries,
              int k,
              int num_checks,
              std::vector<int>* indices,
              std::vector<float>* squared_distances) const;
  int size() const { return size_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int size_ = 0;
};

// Everything matching needs of one image, prepared once per image.
struct MatchableImage {
  ImageId image_id = kInvalidImageId;
  Camera camera;
  FeatureSet features;
  std::vector<Eigen::Vector2d> normalized;  // per keypoint, CV normalised
  std::shared_ptr<FeatureIndex> index;
  // The descriptors as floats (row i: keypoint i) and their squared norms,
  // for the exhaustive search.
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
      descriptors_float;
  std::vector<float> squared_norms;
  double FocalPx() const {
    return camera.camera_constant_mm / camera.pixel_pitch_mm;
  }
};

MatchableImage PrepareForMatching(ImageId image_id,
                                  const Camera& camera,
                                  FeatureSet features,
                                  const MatchingOptions& options);

struct PairMatchResult {
  bool success = false;  // verified with >= min_num_inliers
  std::vector<FeatureMatch> putative;
  TwoViewGeometry geometry;  // inlier_matches empty unless success
  PairMatchStats stats;      // of the attempt whose result is kept
  bool guided = false;       // a guided attempt was made
  bool exhaustive = false;   // the exhaustive search was made (and kept)
  // Wall time of the attempts, s: search (steps 1-3) and verification.
  double guided_search_seconds = 0.0;
  double guided_verify_seconds = 0.0;
  double exhaustive_search_seconds = 0.0;
  double exhaustive_verify_seconds = 0.0;
  std::string BriefReport() const;
};

// Matches and verifies one pair: the guided search when `prior` is given and
// PriorGuidanceApplies, else (or when it fails verification) the exhaustive
// search; `prior` may be nullptr (unguided).
PairMatchResult MatchImagePair(const MatchableImage& image1,
                               const MatchableImage& image2,
                               const EpipolarPrior* prior,
                               const MatchingOptions& options);

// The putative matching alone (steps 1-3), for tests and benchmarks: guided
// by `prior` when given (and use_prior_guidance), whatever its band; else
// exhaustive.
std::vector<FeatureMatch> MatchDescriptors(const MatchableImage& image1,
                                           const MatchableImage& image2,
                                           const EpipolarPrior* prior,
                                           const MatchingOptions& options,
                                           PairMatchStats* stats);

// Verification alone (step 4). Returns the geometry with its inliers; config
// UNDEFINED and no inliers when fewer than min_num_inliers survive.
TwoViewGeometry VerifyMatches(const MatchableImage& image1,
                              const MatchableImage& image2,
                              const std::vector<FeatureMatch>& matches,
                              const MatchingOptions& options);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Initial orientation from the images alone (issue 13 item 5): incremental
// structure from motion on the verified tie-point matches, in a model frame
// of arbitrary position, rotation and scale, for blocks whose GNSS/IMU priors
// are missing or too loose to triangulate with (consumer attitudes degrees
// off, kite and hand-held cameras). The datum is brought in afterwards by a
// similarity transform (orientation/datum.h); the result is only the initial
// value of the integrated adjustment, never an observation.
//
// Method (as in Schoenberger & Frahm 2016, "Structure-from-motion
// revisited", CVPR, in its plain form):
//  1. Tracks from the pairwise matches (matching/tracks.h, SPLIT policy).
//  2. Initial pair: among the pairs with most matches, the one whose
//     essential matrix (Nister's five-point solver in RANSAC, OpenCV
//     findEssentialMat on rays undistorted with the camera's model) has the
//     most inliers with a median intersection angle of at least
//     min_initial_angle_deg; relative pose by recoverPose (cheirality).
//  3. Repeatedly the unregistered image seeing most triangulated tracks is
//     registered by P3P in RANSAC (OpenCV solvePnPRansac, SOLVEPNP_AP3P) on
//     undistorted rays, followed by a pose-only refinement.
//  4. Tracks with two or more registered observations are triangulated
//     (linear intersection of rays, matching/tracks.h IntersectRays);
//     observations beyond max_reprojection_error_px are dropped.
//  5. Bundle adjustment of all registered poses and points (Ceres, Huber
//     loss) whenever the model has grown by a share, and at the end; with
//     refine_intrinsics the camera constant and k1, k2 of nominal cameras are
//     estimated too, each with a weak prior at its a-priori value.
//
// Frames. Poses are aat exterior orientations (core/scene.h): R maps camera
// vectors to the model frame, camera frame x' right, y' up, looking along
// -z'. OpenCV's camera frame (x right, y down, looking along +z) is
// D = diag(1, -1, -1) of it: x_cv = D R^T (X - C).

#include "core/camera.h"
#include "core/scene.h"
#include "matching/feature_types.h"
#include "matching/tracks.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace aat {

struct ImageOrientationOptions {
  // Pairs with fewer verified matches are not used at all, >= 5.
  int min_pair_matches = 15;
  // Candidate initial pairs tried (most matches first), >= 1.
  int max_initial_candidates = 40;
  // Median intersection angle an initial pair should reach, deg (> 0).
  double min_initial_angle_deg = 15.0;
  // Inlier threshold of the essential matrix, PnP and triangulation, px.
  double max_reprojection_error_px = 6.0;
  // Smallest largest-intersection-angle of a triangulated track, deg.
  double min_triangulation_angle_deg = 1.5;
  // Registration: PnP inliers needed, absolute and as share of the
  // correspondences.
  int min_registration_inliers = 20;
  double min_registration_inlier_share = 0.2;
  // RANSAC iterations of the essential matrix and of PnP.
  int ransac_iterations = 2000;
  // Estimate c, k1, k2 of nominal cameras (Camera::nominal) known from
  // their EXIF focal length alone; certificate cameras and nominal cameras
  // seeded by a factory calibration (a principal point or distortion
  // already set) are held.
  bool refine_intrinsics = true;
  // With refine_intrinsics: also c (else only k1, k2). A block whose datum
  // will be its GNSS positions cannot determine c (it trades against the
  // flying height), so the caller holds it there.
  bool refine_camera_constant = true;
  // Weak priors of refine_intrinsics: c as a share of its a-priori value,
  // k1 and k2 absolute.
  double camera_constant_prior_share = 0.1;
  double distortion_prior_sigma = 0.5;
  // Global bundle adjustment once the number of registered images has grown
  // by this factor since the last one (and always for the first ten).
  double bundle_growth_factor = 1.25;
  int max_bundle_iterations = 50;
  int num_threads = 1;
  bool Check() const;
};

// One image: its camera and keypoints (both outlive the call).
struct OrientationImage {
  const Camera* camera = nullptr;
  const std::vector<Keypoint>* keypoints = nullptr;
};

// A triangulated tie point of the model: its registered observations.
struct ModelPoint {
  FeatureTrack track;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct ImageOrientationResult {
  // Poses of the registered images in the model frame.
  std::map<ImageId, ExteriorOrientation> poses;
  // The cameras as estimated (copies of the input cameras; only nominal
  // ones change, and only with refine_intrinsics).
  std::map<CameraId, Camera> cameras;
  std::vector<ModelPoint> points;
  std::vector<ImageId> unregistered;
  ImageId initial_image1 = kInvalidImageId;
  ImageId initial_image2 = kInvalidImageId;
  double initial_median_angle_deg = 0.0;
  int num_bundle_adjustments = 0;
  double rms_reprojection_error_px = 0.0;
  double mean_track_length = 0.0;
  // Empty on success, else why nothing could be oriented.
  std::string failure;
  bool Success() const { return failure.empty(); }
  std::string BriefReport() const;
};

// Orients the images of `images` from `pairs` (verified matches, indices
// into the keypoints). Never throws on bad geometry: a block without a
// usable initial pair comes back with `failure` set; images that cannot be
// registered are listed in `unregistered`.
ImageOrientationResult OrientImagesFromMatches(
    const std::map<ImageId, OrientationImage>& images,
    const std::vector<PairMatches>& pairs,
    const ImageOrientationOptions& options);

}  // namespace aat

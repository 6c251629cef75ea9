// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Types shared by the matching stages: keypoints and descriptors of one
// image, matches between two images, and the verified two-view geometry.
//
// Pixel convention (DESIGN.md section 2): a keypoint's (x_px, y_px) is
// (col, row) with the centre of the top-left pixel at (0, 0), as in OpenCV
// and core/camera.h. Only matching/database.cc converts to COLMAP's (0.5, 0.5)
// convention, on write and read.

#include "core/types.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace aat {

// One SIFT keypoint.
struct Keypoint {
  float x_px = 0.0f;             // column, centre of top-left pixel at 0
  float y_px = 0.0f;             // row, same convention
  float scale_px = 0.0f;         // SIFT scale sigma in full-resolution px
  float orientation_rad = 0.0f;  // dominant gradient direction, image axes
  float response = 0.0f;         // |DoG| contrast, for selection
  Eigen::Vector2d Pixel() const { return Eigen::Vector2d(x_px, y_px); }
};

// Features of one image: keypoint i has descriptor row i.
struct FeatureSet {
  int width_px = 0;
  int height_px = 0;
  std::vector<Keypoint> keypoints;
  // CV_8UC1, keypoints.size() x 128 (RootSIFT or SIFT, scaled as COLMAP's
  // uint8 descriptors: 512 * unit-norm value, clamped to 255).
  cv::Mat descriptors;
  size_t size() const { return keypoints.size(); }
};

// A putative or verified correspondence: keypoint indices in image 1 and 2.
struct FeatureMatch {
  uint32_t index1 = 0;
  uint32_t index2 = 0;
  bool operator==(const FeatureMatch& other) const {
    return index1 == other.index1 && index2 == other.index2;
  }
};

// COLMAP's TwoViewGeometry::ConfigurationType values (3.8), stored as is in
// two_view_geometries.config.
enum class TwoViewConfig : int {
  UNDEFINED = 0,
  DEGENERATE = 1,
  CALIBRATED = 2,
  UNCALIBRATED = 3,
  PLANAR = 4,
  PANORAMIC = 5,
  PLANAR_OR_PANORAMIC = 6,
  WATERMARK = 7,
  MULTIPLE = 8,
};

// The verified geometry of an image pair, as COLMAP stores it.
struct TwoViewGeometry {
  TwoViewConfig config = TwoViewConfig::UNDEFINED;
  // Essential matrix: n2^T E n1 = 0 for normalised camera coordinates in the
  // computer-vision convention (x right, y down, z forward; n = (X/Z, Y/Z)).
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();
  // Fundamental matrix in COLMAP pixel coordinates (centre of the top-left
  // pixel at (0.5, 0.5)), ignoring lens distortion.
  Eigen::Matrix3d fundamental = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d homography = Eigen::Matrix3d::Zero();
  // Relative pose cam2_from_cam1 (CV convention): quaternion (w, x, y, z)
  // and translation (unit length, from the prior EO when known).
  Eigen::Vector4d qvec = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  std::vector<FeatureMatch> inlier_matches;
};

// An unordered image pair, stored with image_id1 < image_id2.
struct ImagePair {
  ImageId image_id1 = kInvalidImageId;
  ImageId image_id2 = kInvalidImageId;
  double overlap_share = 0.0;  // footprint overlap (pairs.h); 0 if unknown
  bool same_strip = false;
};

}  // namespace aat

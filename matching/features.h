// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Feature extraction (DESIGN.md section 5): SIFT keypoints (Lowe 2004,
// "Distinctive image features from scale-invariant keypoints", IJCV 60(2))
// from OpenCV, RootSIFT descriptors (Arandjelovic & Zisserman 2012, "Three
// things everyone should know to improve object retrieval", CVPR), a cap per
// image distributed over a grid of image regions, so that every region (the
// von Gruber positions of a 3 x 3 grid) keeps its share instead of the cap
// going to the one strongly textured field.
//
// Selection. All SIFT keypoints are detected; each grid cell gets an equal
// quota of the cap; cells with fewer keypoints keep all of theirs and their
// unused quota is shared equally among the others (water-filling); within a
// cell the keypoints with the largest DoG response are kept.
//
// Reduced-level detection. With detection_level L > 0, SIFT runs on the L-th
// level of a Gaussian pyramid (cv::pyrDown, level-L pixel i sits at full-res
// pixel 2^L i), which is about 4^L times faster; keypoints are scaled to full
// resolution and, when refine_at_full_resolution, re-localised there: Newton
// iterations on the difference-of-Gaussians D = G(k s) * I - G(s) * I at the
// keypoint's own scale s (the 2D part of Lowe's sub-pixel localisation,
// section 4) on a patch of the full-resolution image. Orientation and
// descriptor come from the detection image (one SIFT pass builds one
// pyramid: detection and description share it), so only the position is a
// full-resolution measurement.
//
// Cost. OpenCV's SIFT doubles the image for its first octave, so a 12 MP
// image at level 0 runs on a 48 MP base; level 1 on 12 MP, level 2 on 3 MP.
// Every detected keypoint is described (detectAndCompute) and the selection
// keeps the descriptor rows of the selected ones: describing only those
// would need a second pyramid.
//
// Pixel offset. OpenCV 4.6's SIFT doubles the image with INTER_LINEAR (pixel
// centres aligned), so a blob centred on pixel x is reported at x + 0.25
// (verified by features_test on synthetic blobs); the extractor removes this
// quarter pixel, since it would otherwise act as a principal-point shift.

#include "matching/feature_types.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace aat {

// The default --max-detection-size of `aat run` and `aat extract`: for 12 MP
// aerial frames, detection on a ~1000 px image (level 2 of 4000 x 3000).
inline constexpr int kRunMaxDetectionSizePx = 1600;

// The highest pyramid level detection can run on (1/8 of each side).
inline constexpr int kMaxDetectionLevel = 3;

struct FeatureExtractionOptions {
  // Maximum number of keypoints per image, >= 1.
  int max_num_features = 8000;
  // Grid of image regions over which the cap is distributed, each >= 1.
  int grid_cols = 3;
  int grid_rows = 3;
  // RootSIFT (true) or plain L2-normalised SIFT descriptors.
  bool root_sift = true;
  // Keep one keypoint per location where SIFT returns several orientations
  // (the first one OpenCV reports). Halves track conflicts.
  bool single_orientation = true;
  // Pyramid level of detection, [0, kMaxDetectionLevel]; 0 = full
  // resolution.
  int detection_level = 0;
  // When > 0: the level is raised from detection_level (at most to
  // kMaxDetectionLevel) until the
  // longer side of the detection image is at most this, px (see
  // DetectionLevelFor). 0: detection_level as given.
  int max_detection_size_px = 0;
  // The largest detection image, in pixels: OpenCV's SIFT doubles the image
  // for its first octave and keeps about 11 float images per octave, about
  // 180 bytes per pixel of the detection image (18 GB for 100 MP, per
  // thread). A larger one is an error naming the level to use.
  int64_t max_detection_pixels = 40000000;
  // With detection_level > 0: re-localise each keypoint at full resolution.
  bool refine_at_full_resolution = true;
  // Keypoints with a full-resolution scale above this are not re-localised
  // (their patch would be large and their position is coarse anyway), px.
  double max_refinement_scale_px = 12.0;
  // OpenCV SIFT parameters (cv::SIFT::create): layers per octave [1, 8],
  // contrast threshold (0, 1) (lower: more, weaker keypoints), edge threshold
  // > 1, base blur sigma > 0.
  int num_octave_layers = 3;
  double contrast_threshold = 0.02;
  double edge_threshold = 10.0;
  double sigma = 1.6;
  // Images extracted in parallel by `aat extract`; 0 = hardware concurrency.
  int num_threads = 2;

  bool Check() const;
};

// The pyramid level ExtractFeatures detects on for an image of the given
// size: options.detection_level, raised while max_detection_size_px > 0 and
// ceil(max(W, H) / 2^L) exceeds it, at most kMaxDetectionLevel.
int DetectionLevelFor(int width_px,
                      int height_px,
                      const FeatureExtractionOptions& options);

// Features of one image (CV_8UC1, CV_8UC3 or CV_16UC1; colour is converted
// to grey, 16 bit scaled to 8). Throws on an empty image or invalid options.
FeatureSet ExtractFeatures(const cv::Mat& image,
                           const FeatureExtractionOptions& options);

// Reads an image for extraction (grey). Throws InputError naming the path
// when the file is missing, cannot be decoded or is a truncated JPEG (no EOI
// marker: OpenCV would decode it silently with a grey bottom).
cv::Mat ReadImageForExtraction(const std::string& path);

// Which grid cell a pixel falls in, row-major: cell = row_idx * cols + col_idx.
int GridCellOf(double x_px,
               double y_px,
               int width_px,
               int height_px,
               int grid_cols,
               int grid_rows);

// The selection rule above on its own: indices of the keypoints kept (sorted
// ascending). Exposed for tests.
std::vector<int> SelectKeypointsOnGrid(const std::vector<Keypoint>& keypoints,
                                       int width_px,
                                       int height_px,
                                       const FeatureExtractionOptions& options);

// uint8 descriptor rows from OpenCV's float SIFT rows: RootSIFT (L1
// normalise, square root) or L2 normalisation, then COLMAP's scaling
// min(255, round(512 v)).
cv::Mat ConvertSiftDescriptors(const cv::Mat& float_descriptors,
                               bool root_sift);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "matching/features.h"

#include "core/logging.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <numeric>
#include <stdexcept>
#include <string>

namespace aat {
namespace {

// Quarter-pixel offset of OpenCV 4.6's SIFT (see features.h).
constexpr float kOpenCvSiftOffsetPx = 0.25f;

cv::Mat ToGrey8(const cv::Mat& image) {
  THROW_CHECK_MSG(!image.empty(), "empty image");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image;
  }
  if (grey.depth() == CV_16U) {
    cv::Mat scaled;
    grey.convertTo(scaled, CV_8U, 1.0 / 257.0);
    grey = scaled;
  }
  THROW_CHECK_MSG(grey.type() == CV_8UC1, "unsupported image type");
  return grey;
}

// Sampled Gaussian of standard deviation `sigma_px`, truncated at
// ceil(3.5 sigma) and normalised to sum 1.
std::vector<double> GaussianKernel(double sigma_px) {
  const int radius = static_cast<int>(std::ceil(3.5 * sigma_px));
  std::vector<double> kernel(2 * radius + 1);
  double sum = 0.0;
  for (int t = -radius; t <= radius; ++t) {
    kernel[t + radius] = std::exp(-0.5 * t * t / (sigma_px * sigma_px));
    sum += kernel[t + radius];
  }
  for (double& v : kernel) v /= sum;
  return kernel;
}

// Newton iterations for the extremum of the DoG at fixed scale `sigma_px`
// around (x, y) of the full-resolution image. Returns false (position
// unchanged) when it does not converge within a pixel of the start.
//
// The DoG is needed only on the few pixels the 3 x 3 Newton stencil visits,
// so it is evaluated on a (2 kWindow + 1)^2 window around the start with the
// two separable Gaussians applied directly to the image (horizontal pass on
// the rows the vertical pass needs, for the window's columns only): about
// 20 times fewer operations than blurring the whole support patch.
bool RefineOnDog(const cv::Mat& image,
                 double sigma_px,
                 int num_octave_layers,
                 float* x,
                 float* y) {
  constexpr int kWindow = 5;
  constexpr int kSize = 2 * kWindow + 1;
  const double k = std::pow(2.0, 1.0 / num_octave_layers);
  const std::vector<double> g1 = GaussianKernel(sigma_px);
  const std::vector<double> g2 = GaussianKernel(k * sigma_px);
  const int r1 = static_cast<int>(g1.size()) / 2;
  const int r2 = static_cast<int>(g2.size()) / 2;  // r2 >= r1
  const int cx = static_cast<int>(std::lround(*x));
  const int cy = static_cast<int>(std::lround(*y));
  if (cx - kWindow - r2 < 0 || cy - kWindow - r2 < 0 ||
      cx + kWindow + r2 >= image.cols || cy + kWindow + r2 >= image.rows) {
    return false;
  }
  // Horizontal passes: rows cy - kWindow - r2 ... cy + kWindow + r2, the
  // window's columns.
  const int num_rows = kSize + 2 * r2;
  std::vector<double> h1(num_rows * kSize), h2(num_rows * kSize);
  for (int i = 0; i < num_rows; ++i) {
    const uint8_t* row = image.ptr<uint8_t>(cy - kWindow - r2 + i);
    for (int j = 0; j < kSize; ++j) {
      const int col = cx - kWindow + j;
      double s1 = 0.0, s2 = 0.0;
      for (int t = -r2; t <= r2; ++t) s2 += g2[t + r2] * row[col + t];
      for (int t = -r1; t <= r1; ++t) s1 += g1[t + r1] * row[col + t];
      h1[i * kSize + j] = s1;
      h2[i * kSize + j] = s2;
    }
  }
  // Vertical passes: DoG = G(k s) * I - G(s) * I on the window.
  double dog[kSize][kSize];
  for (int i = 0; i < kSize; ++i) {
    for (int j = 0; j < kSize; ++j) {
      double s1 = 0.0, s2 = 0.0;
      for (int t = -r2; t <= r2; ++t)
        s2 += g2[t + r2] * h2[(i + r2 + t) * kSize + j];
      for (int t = -r1; t <= r1; ++t)
        s1 += g1[t + r1] * h1[(i + r2 + t) * kSize + j];
      dog[i][j] = s2 - s1;
    }
  }
  int px = kWindow, py = kWindow;
  for (int iter = 0; iter < 5; ++iter) {
    if (px < 1 || py < 1 || px >= kSize - 1 || py >= kSize - 1) return false;
    auto d = [&](int dx, int dy) { return dog[py + dy][px + dx]; };
    const double gx = 0.5 * (d(1, 0) - d(-1, 0));
    const double gy = 0.5 * (d(0, 1) - d(0, -1));
    const double hxx = d(1, 0) + d(-1, 0) - 2.0 * d(0, 0);
    const double hyy = d(0, 1) + d(0, -1) - 2.0 * d(0, 0);
    const double hxy = 0.25 * (d(1, 1) - d(1, -1) - d(-1, 1) + d(-1, -1));
    const double det = hxx * hyy - hxy * hxy;
    if (std::abs(det) < 1e-12) return false;
    const double ox = -(hyy * gx - hxy * gy) / det;
    const double oy = -(-hxy * gx + hxx * gy) / det;
    if (std::abs(ox) <= 0.5 && std::abs(oy) <= 0.5) {
      const float nx = static_cast<float>(cx - kWindow + px + ox);
      const float ny = static_cast<float>(cy - kWindow + py + oy);
      if (std::hypot(nx - *x, ny - *y) > std::max(1.0, sigma_px)) return false;
      *x = nx;
      *y = ny;
      return true;
    }
    px += static_cast<int>(std::lround(ox));
    py += static_cast<int>(std::lround(oy));
  }
  return false;
}

// The size of a side of `size` px after `level` pyrDown steps (each
// rounds up: (n + 1) / 2), and the pixels of such an image.
int SizeAtLevel(int size, int level) {
  return (size + (1 << level) - 1) >> level;
}

int64_t PixelsAtLevel(int width_px, int height_px, int level) {
  return static_cast<int64_t>(SizeAtLevel(width_px, level)) *
         SizeAtLevel(height_px, level);
}

}  // namespace

bool FeatureExtractionOptions::Check() const {
  CHECK_OPTION_GE(max_num_features, 1);
  CHECK_OPTION_GE(grid_cols, 1);
  CHECK_OPTION_GE(grid_rows, 1);
  CHECK_OPTION_GE(detection_level, 0);
  CHECK_OPTION_LE(detection_level, kMaxDetectionLevel);
  CHECK_OPTION_GE(max_detection_size_px, 0);
  CHECK_OPTION_GT(max_detection_pixels, 0);
  CHECK_OPTION_GT(max_refinement_scale_px, 0.0);
  CHECK_OPTION_GE(num_octave_layers, 1);
  CHECK_OPTION_LE(num_octave_layers, 8);
  CHECK_OPTION_GT(contrast_threshold, 0.0);
  CHECK_OPTION_LT(contrast_threshold, 1.0);
  CHECK_OPTION_GT(edge_threshold, 1.0);
  CHECK_OPTION_GT(sigma, 0.0);
  CHECK_OPTION_GE(num_threads, 0);
  return true;
}

int GridCellOf(double x_px,
               double y_px,
               int width_px,
               int height_px,
               int grid_cols,
               int grid_rows) {
  // Cell boundaries at the pixel edges: pixel centres span [-0.5, W - 0.5).
  int col = static_cast<int>(std::floor((x_px + 0.5) * grid_cols / width_px));
  int row = static_cast<int>(std::floor((y_px + 0.5) * grid_rows / height_px));
  col = std::clamp(col, 0, grid_cols - 1);
  row = std::clamp(row, 0, grid_rows - 1);
  return row * grid_cols + col;
}

std::vector<int> SelectKeypointsOnGrid(
    const std::vector<Keypoint>& keypoints,
    int width_px,
    int height_px,
    const FeatureExtractionOptions& options) {
  const int num_cells = options.grid_cols * options.grid_rows;
  std::vector<std::vector<int>> cells(num_cells);
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    cells[GridCellOf(keypoints[i].x_px,
                     keypoints[i].y_px,
                     width_px,
                     height_px,
                     options.grid_cols,
                     options.grid_rows)]
        .push_back(i);
  }
  // Water-filling: repeatedly give every unsaturated cell an equal share of
  // the remaining budget; cells that cannot use their share are saturated.
  std::vector<int> quota(num_cells, 0);
  std::vector<bool> saturated(num_cells, false);
  int budget = options.max_num_features;
  while (budget > 0) {
    int open = 0;
    for (int c = 0; c < num_cells; ++c) open += saturated[c] ? 0 : 1;
    if (open == 0) break;
    const int share = std::max(1, budget / open);
    bool changed = false;
    for (int c = 0; c < num_cells && budget > 0; ++c) {
      if (saturated[c]) continue;
      const int available = static_cast<int>(cells[c].size()) - quota[c];
      const int take = std::min({share, available, budget});
      quota[c] += take;
      budget -= take;
      changed = changed || take > 0;
      if (quota[c] == static_cast<int>(cells[c].size())) saturated[c] = true;
    }
    if (!changed) break;
  }
  std::vector<int> selected;
  for (int c = 0; c < num_cells; ++c) {
    std::vector<int>& cell = cells[c];
    std::stable_sort(cell.begin(), cell.end(), [&](int a, int b) {
      return keypoints[a].response > keypoints[b].response;
    });
    selected.insert(selected.end(), cell.begin(), cell.begin() + quota[c]);
  }
  std::sort(selected.begin(), selected.end());
  return selected;
}

cv::Mat ConvertSiftDescriptors(const cv::Mat& float_descriptors,
                               bool root_sift) {
  THROW_CHECK_EQ(float_descriptors.type(), CV_32FC1);
  cv::Mat out(float_descriptors.rows, float_descriptors.cols, CV_8UC1);
  for (int r = 0; r < float_descriptors.rows; ++r) {
    const float* in = float_descriptors.ptr<float>(r);
    uint8_t* dst = out.ptr<uint8_t>(r);
    std::vector<double> v(in, in + float_descriptors.cols);
    if (root_sift) {
      double l1 = 0.0;
      for (double x : v) l1 += std::abs(x);
      for (double& x : v) x = l1 > 0.0 ? std::sqrt(std::abs(x) / l1) : 0.0;
    } else {
      double l2 = 0.0;
      for (double x : v) l2 += x * x;
      l2 = std::sqrt(l2);
      for (double& x : v) x = l2 > 0.0 ? x / l2 : 0.0;
    }
    for (int c = 0; c < float_descriptors.cols; ++c) {
      dst[c] = static_cast<uint8_t>(std::min(255.0, std::round(512.0 * v[c])));
    }
  }
  return out;
}

int DetectionLevelFor(int width_px,
                      int height_px,
                      const FeatureExtractionOptions& options) {
  int level = options.detection_level;
  const int size = std::max(width_px, height_px);
  while (options.max_detection_size_px > 0 && level < kMaxDetectionLevel &&
         SizeAtLevel(size, level) > options.max_detection_size_px) {
    ++level;
  }
  return level;
}

FeatureSet ExtractFeatures(const cv::Mat& image,
                           const FeatureExtractionOptions& options) {
  THROW_CHECK(options.Check());
  const cv::Mat grey = ToGrey8(image);
  const int detection_level = DetectionLevelFor(grey.cols, grey.rows, options);
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(0,
                                            options.num_octave_layers,
                                            options.contrast_threshold,
                                            options.edge_threshold,
                                            options.sigma);

  const int64_t detection_pixels =
      PixelsAtLevel(grey.cols, grey.rows, detection_level);
  if (detection_pixels > options.max_detection_pixels) {
    int level = detection_level;
    while (level < kMaxDetectionLevel &&
           PixelsAtLevel(grey.cols, grey.rows, level) >
               options.max_detection_pixels) {
      ++level;
    }
    char gigabytes[32];
    std::snprintf(
        gigabytes, sizeof(gigabytes), "%.1f", detection_pixels * 180e-9);
    throw std::runtime_error(
        "detection at level " + std::to_string(detection_level) + " of a " +
        std::to_string(grey.cols) + " x " + std::to_string(grey.rows) +
        " px image: " + std::to_string(detection_pixels / 1000000) +
        " MP, more than the " +
        std::to_string(options.max_detection_pixels / 1000000) +
        " MP SIFT can detect on in bounded memory (about " + gigabytes +
        " GB); use --detection-level " + std::to_string(level) +
        " or --max-detection-size");
  }
  cv::Mat detection_image = grey;
  for (int level = 0; level < detection_level; ++level) {
    cv::Mat down;
    cv::pyrDown(detection_image, down);
    detection_image = down;
  }
  // One pass over one pyramid: detection and descriptors of every keypoint
  // of the detection image, the selection afterwards. Describing only the
  // selected keypoints would need OpenCV to build the pyramid a second time
  // (SIFT::compute has no way to reuse it), which costs more than the
  // descriptors of the unselected keypoints; describing them on the
  // full-resolution image would cost 4^L times that.
  std::vector<cv::KeyPoint> cv_keypoints;
  cv::Mat all_descriptors;
  sift->detectAndCompute(
      detection_image, cv::noArray(), cv_keypoints, all_descriptors);
  THROW_CHECK_EQ(static_cast<size_t>(all_descriptors.rows),
                 cv_keypoints.size());

  // Candidate keypoints (indices into cv_keypoints).
  std::vector<int> candidates;
  candidates.reserve(cv_keypoints.size());
  for (int i = 0; i < static_cast<int>(cv_keypoints.size()); ++i) {
    // OpenCV emits the orientations of one location consecutively.
    if (options.single_orientation && !candidates.empty()) {
      const cv::KeyPoint& previous = cv_keypoints[candidates.back()];
      if (previous.pt == cv_keypoints[i].pt &&
          previous.size == cv_keypoints[i].size) {
        continue;
      }
    }
    candidates.push_back(i);
  }

  // To full resolution, in our pixel convention.
  const float level_scale = static_cast<float>(1 << detection_level);
  std::vector<Keypoint> keypoints(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    const cv::KeyPoint& kp = cv_keypoints[candidates[i]];
    Keypoint& out = keypoints[i];
    out.x_px = level_scale * (kp.pt.x - kOpenCvSiftOffsetPx);
    out.y_px = level_scale * (kp.pt.y - kOpenCvSiftOffsetPx);
    out.scale_px = 0.5f * kp.size * level_scale;
    // OpenCV's angle is in degrees, counter-clockwise in the image as
    // displayed (y down), i.e. -atan2(dy, dx) of the row/col gradient.
    out.orientation_rad = static_cast<float>(kp.angle * CV_PI / 180.0);
    out.response = std::abs(kp.response);
  }

  const std::vector<int> selected =
      SelectKeypointsOnGrid(keypoints, grey.cols, grey.rows, options);

  FeatureSet features;
  features.width_px = grey.cols;
  features.height_px = grey.rows;
  features.keypoints.reserve(selected.size());
  cv::Mat float_descriptors(
      static_cast<int>(selected.size()), all_descriptors.cols, CV_32FC1);
  for (size_t row = 0; row < selected.size(); ++row) {
    features.keypoints.push_back(keypoints[selected[row]]);
    all_descriptors.row(candidates[selected[row]])
        .copyTo(float_descriptors.row(static_cast<int>(row)));
  }
  if (detection_level > 0 && options.refine_at_full_resolution) {
    // Each keypoint blurs its own patch: independent, so OpenCV's pool.
    cv::parallel_for_(cv::Range(0, static_cast<int>(features.keypoints.size())),
                      [&](const cv::Range& range) {
                        for (int i = range.start; i < range.end; ++i) {
                          Keypoint& kp = features.keypoints[i];
                          if (kp.scale_px <= options.max_refinement_scale_px) {
                            RefineOnDog(grey,
                                        kp.scale_px,
                                        options.num_octave_layers,
                                        &kp.x_px,
                                        &kp.y_px);
                          }
                        }
                      });
  }
  features.descriptors =
      selected.empty()
          ? cv::Mat(0, 128, CV_8UC1)
          : ConvertSiftDescriptors(float_descriptors, options.root_sift);
  return features;
}

cv::Mat ReadImageForExtraction(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) ThrowInputError(path, 0, "", "cannot open image");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(file)),
                                         std::istreambuf_iterator<char>());
  if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
    // JPEG: must end with EOI (FF D9), possibly followed by padding.
    size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == 0x00) --end;
    if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9) {
      ThrowInputError(path, 0, "", "truncated JPEG (no end-of-image marker)");
    }
  }
  // The stored sensor grid, never an EXIF-rotated copy: keypoints and image
  // measurements refer to the grid the camera describes.
  cv::Mat image =
      cv::imdecode(bytes, cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION);
  if (image.empty()) ThrowInputError(path, 0, "", "cannot decode image");
  return image;
}

}  // namespace aat

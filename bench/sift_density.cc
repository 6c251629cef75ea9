// SPDX-License-Identifier: BSD-3-Clause
// SIFT keypoints per megapixel of images, optionally downscaled first (to
// compare real images with rendered ones at a similar ground sampling).
//
//   aat_sift_density [--scale S] [--max-side N] image...
// --scale: resize factor (INTER_AREA) applied before detection (default 1).
// Detection: cv::SIFT::create() with OpenCV's defaults (no keypoint limit,
// contrast threshold 0.04, edge threshold 10), on the grey image.
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  double scale = 1.0;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--scale" && i + 1 < argc) {
      scale = std::atof(argv[++i]);
    } else {
      paths.push_back(arg);
    }
  }
  if (paths.empty()) {
    std::fprintf(stderr, "usage: %s [--scale S] image...\n", argv[0]);
    return 2;
  }
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  double total_keypoints = 0.0, total_mp = 0.0;
  for (const std::string& path : paths) {
    cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      std::fprintf(stderr, "cannot read %s\n", path.c_str());
      return 1;
    }
    if (scale != 1.0) {
      cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
    }
    std::vector<cv::KeyPoint> keypoints;
    sift->detect(gray, keypoints);
    const double mp = 1e-6 * gray.cols * gray.rows;
    std::printf("%s: %d x %d px, %zu keypoints, %.0f per MP\n",
                path.c_str(),
                gray.cols,
                gray.rows,
                keypoints.size(),
                keypoints.size() / mp);
    total_keypoints += keypoints.size();
    total_mp += mp;
  }
  std::printf("mean: %.0f keypoints per MP over %zu images (scale %.4g)\n",
              total_keypoints / total_mp,
              paths.size(),
              scale);
  return 0;
}

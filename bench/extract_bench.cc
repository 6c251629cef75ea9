// SPDX-License-Identifier: BSD-3-Clause
// Extraction time per image of matching/features.h ExtractFeatures (issue 6:
// 12 MP aerial images), one image after the other so that the time is that
// of one image with OpenCV's own threads; reading the JPEG is timed apart.
//
//   aat_extract_bench [--level L] [--max-features N] [--no-refine]
//                     [--repeat R] IMAGE...
//
// Prints one line per image (read s, extract s, keypoints) and the mean.
#include "matching/features.h"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  aat::FeatureExtractionOptions options;
  int repeat = 1;
  std::vector<std::string> images;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--level" && i + 1 < argc) {
      options.detection_level = std::atoi(argv[++i]);
    } else if (arg == "--max-features" && i + 1 < argc) {
      options.max_num_features = std::atoi(argv[++i]);
    } else if (arg == "--no-refine") {
      options.refine_at_full_resolution = false;
    } else if (arg == "--repeat" && i + 1 < argc) {
      repeat = std::atoi(argv[++i]);
    } else {
      images.push_back(arg);
    }
  }
  if (images.empty() || !options.Check() || repeat < 1) {
    std::cerr << "usage: " << argv[0]
              << " [--level L] [--max-features N] [--repeat R] IMAGE...\n";
    return 2;
  }
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  try {
    double sum_extract = 0.0;
    int n = 0;
    std::cout << std::fixed << std::setprecision(3);
    for (const std::string& path : images) {
      const Clock::time_point t0 = Clock::now();
      const cv::Mat image = aat::ReadImageForExtraction(path);
      const Clock::time_point t1 = Clock::now();
      for (int r = 0; r < repeat; ++r) {
        const Clock::time_point t2 = Clock::now();
        const aat::FeatureSet features = aat::ExtractFeatures(image, options);
        const double extract_s = seconds(t2, Clock::now());
        sum_extract += extract_s;
        ++n;
        std::cout << path << ": " << image.cols << " x " << image.rows
                  << ", read " << seconds(t0, t1) << " s, extract " << extract_s
                  << " s, " << features.size() << " keypoints\n";
      }
    }
    std::cout << "level " << options.detection_level << ", max features "
              << options.max_num_features << ": mean extraction "
              << sum_extract / n << " s per image (" << n << " runs)"
              << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "aat_extract_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// Makes simulation/data/autzen_reduced.jpg from PDAL's Autzen orthophoto
// (1 ft = 0.3048 m pixels, 3248 x 4385 px): optional area-average
// downscale (default none: 0.3048 m texels), a centred crop to at most
// max_side texels, rounded down to a multiple of 64 (so that every pyramid
// level of the texture tiles exactly), JPEG quality 85 (the shipped file:
// 3200 x 3200 texels, about 1.3 MB).
//
//   aat_prepare_texture ../shared/data/autzen_ortho_lidar/autzen.jpg
//       simulation/data/autzen_reduced.jpg 1 85 3200      (one line)
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: %s autzen.jpg out.jpg [scale=1] [quality=85] "
                 "[max_side=3200]\n",
                 argv[0]);
    return 2;
  }
  const double scale = argc > 3 ? std::atof(argv[3]) : 1.0;
  const int quality = argc > 4 ? std::atoi(argv[4]) : 85;
  const int max_side = argc > 5 ? std::atoi(argv[5]) : 3200;
  const cv::Mat full = cv::imread(argv[1], cv::IMREAD_COLOR);
  if (full.empty()) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 1;
  }
  cv::Mat reduced;
  if (scale != 1.0) {
    cv::resize(full, reduced, cv::Size(), scale, scale, cv::INTER_AREA);
  } else {
    reduced = full;
  }
  const int width = std::min(reduced.cols, max_side) / 64 * 64;
  const int height = std::min(reduced.rows, max_side) / 64 * 64;
  const cv::Rect crop(
      (reduced.cols - width) / 2, (reduced.rows - height) / 2, width, height);
  const cv::Mat out = reduced(crop).clone();
  if (!cv::imwrite(argv[2], out, {cv::IMWRITE_JPEG_QUALITY, quality})) {
    std::fprintf(stderr, "cannot write %s\n", argv[2]);
    return 1;
  }
  std::printf("%s: %d x %d px (crop at %d, %d of %d x %d px)\n",
              argv[2],
              width,
              height,
              crop.x,
              crop.y,
              reduced.cols,
              reduced.rows);
  return 0;
}

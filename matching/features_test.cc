// SPDX-License-Identifier: BSD-3-Clause
#include "matching/features.h"

#include "core/logging.h"
#include "matching/synthetic_views.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>

namespace aat {
namespace {

TEST(FeatureExtractionOptions, Check) {
  FeatureExtractionOptions options;
  EXPECT_TRUE(options.Check());
  auto broken = [](auto modify) {
    FeatureExtractionOptions o;
    modify(&o);
    return o.Check();
  };
  EXPECT_FALSE(broken([](auto* o) { o->max_num_features = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->grid_cols = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->grid_rows = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->detection_level = 4; }));
  EXPECT_FALSE(broken([](auto* o) { o->detection_level = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_refinement_scale_px = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_octave_layers = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->contrast_threshold = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->edge_threshold = 1; }));
  EXPECT_FALSE(broken([](auto* o) { o->sigma = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->num_threads = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_detection_size_px = -1; }));
}

TEST(DetectionLevelFor, RaisesTheLevelToTheSize) {
  FeatureExtractionOptions options;
  EXPECT_EQ(DetectionLevelFor(4000, 3000, options), 0);  // off
  options.max_detection_size_px = 1024;
  // 4000 -> 2000 -> 1000 <= 1024: level 2; 1600 -> 800: level 1; 1024: 0.
  EXPECT_EQ(DetectionLevelFor(4000, 3000, options), 2);
  EXPECT_EQ(DetectionLevelFor(1200, 1600, options), 1);
  EXPECT_EQ(DetectionLevelFor(1024, 768, options), 0);
  // ceil: 2049 -> 1025 > 1024 -> 513.
  EXPECT_EQ(DetectionLevelFor(2049, 100, options), 2);
  // Never below detection_level, never above 3.
  options.detection_level = 1;
  EXPECT_EQ(DetectionLevelFor(800, 600, options), 1);
  EXPECT_EQ(DetectionLevelFor(100000, 100, options), 3);
}

TEST(SelectKeypointsOnGrid, WaterFilling) {
  // 3 x 3 cells of a 300 x 300 image; cell 0 holds 5 keypoints, every other
  // cell 100. Cap 90: the first round gives each cell 90 / 9 = 10, cell 0
  // can only use 5; the 5 left over are shared by the 8 open cells at
  // max(1, 5 / 8) = 1 each in cell order, i.e. cells 1..5. Expected:
  // cell 0: 5, cells 1-5: 11, cells 6-8: 10 (sum 90). Within a cell the
  // strongest responses win.
  std::vector<Keypoint> keypoints;
  for (int cell = 0; cell < 9; ++cell) {
    const int n = cell == 0 ? 5 : 100;
    for (int i = 0; i < n; ++i) {
      Keypoint kp;
      kp.x_px = 100.0f * (cell % 3) + 50.0f;
      kp.y_px = 100.0f * (cell / 3) + 50.0f;
      kp.response = static_cast<float>(i);
      keypoints.push_back(kp);
    }
  }
  FeatureExtractionOptions options;
  options.max_num_features = 90;
  const std::vector<int> selected =
      SelectKeypointsOnGrid(keypoints, 300, 300, options);
  ASSERT_EQ(selected.size(), 90u);
  std::vector<int> per_cell(9, 0);
  for (int index : selected) {
    ++per_cell[GridCellOf(
        keypoints[index].x_px, keypoints[index].y_px, 300, 300, 3, 3)];
  }
  EXPECT_EQ(per_cell, (std::vector<int>{5, 11, 11, 11, 11, 11, 10, 10, 10}));
  // Cell 1 keeps responses 89..99 (its 11 strongest).
  for (int index : selected) {
    if (GridCellOf(
            keypoints[index].x_px, keypoints[index].y_px, 300, 300, 3, 3) ==
        1) {
      EXPECT_GE(keypoints[index].response, 89.0f);
    }
  }
}

TEST(GridCellOf, Borders) {
  // 300 px wide: pixel centres -0.5..299.5 edges; 99 is in cell 0, 100 in 1.
  EXPECT_EQ(GridCellOf(99.0, 0.0, 300, 300, 3, 3), 0);
  EXPECT_EQ(GridCellOf(100.0, 0.0, 300, 300, 3, 3), 1);
  EXPECT_EQ(GridCellOf(299.0, 299.0, 300, 300, 3, 3), 8);
  EXPECT_EQ(GridCellOf(-0.5, -0.5, 300, 300, 3, 3), 0);
}

TEST(ConvertSiftDescriptors, RootSiftIsUnitNorm) {
  cv::Mat d(2, 128, CV_32F);
  cv::RNG rng(3);
  rng.fill(d, cv::RNG::UNIFORM, 0.0, 100.0);
  const cv::Mat root = ConvertSiftDescriptors(d, true);
  const cv::Mat l2 = ConvertSiftDescriptors(d, false);
  for (int r = 0; r < 2; ++r) {
    double n_root = 0.0, n_l2 = 0.0;
    for (int c = 0; c < 128; ++c) {
      n_root += std::pow(root.at<uint8_t>(r, c) / 512.0, 2);
      n_l2 += std::pow(l2.at<uint8_t>(r, c) / 512.0, 2);
    }
    // Unit L2 norm up to the uint8 rounding.
    EXPECT_NEAR(std::sqrt(n_root), 1.0, 0.01);
    EXPECT_NEAR(std::sqrt(n_l2), 1.0, 0.01);
    // RootSIFT: (512 v)^2 / 512 = 512 * L1-normalised value.
    double l1 = 0.0;
    for (int c = 0; c < 128; ++c) l1 += d.at<float>(r, c);
    const double expected = 512.0 * std::sqrt(d.at<float>(r, 0) / l1);
    EXPECT_NEAR(root.at<uint8_t>(r, 0), expected, 0.51);
  }
}

// Gaussian blobs at known sub-pixel centres: the extractor's positions
// (after removing OpenCV's quarter-pixel offset) are unbiased.
TEST(ExtractFeatures, BlobPositionsAreUnbiased) {
  cv::Mat image(400, 400, CV_32F, cv::Scalar(40));
  std::vector<cv::Point2d> centres;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      centres.emplace_back(40.0 + 64.0 * j + 0.1 * i,
                           40.0 + 64.0 * i + 0.15 * j);
    }
  }
  const double s = 3.0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      float v = 40.0f;
      for (const auto& p : centres) {
        const double d2 = (c - p.x) * (c - p.x) + (r - p.y) * (r - p.y);
        if (d2 < 400.0)
          v += static_cast<float>(180.0 * std::exp(-d2 / (2 * s * s)));
      }
      image.at<float>(r, c) = v;
    }
  }
  cv::Mat image8;
  image.convertTo(image8, CV_8U);
  for (int level : {0, 1}) {
    FeatureExtractionOptions options;
    options.detection_level = level;
    const FeatureSet features = ExtractFeatures(image8, options);
    double sum_x = 0.0, sum_y = 0.0, sum2 = 0.0;
    int n = 0;
    for (const auto& p : centres) {
      double best = 1e9;
      Eigen::Vector2d best_d;
      for (const Keypoint& kp : features.keypoints) {
        const Eigen::Vector2d d(kp.x_px - p.x, kp.y_px - p.y);
        if (d.norm() < best) best = d.norm(), best_d = d;
      }
      if (best > 1.5) continue;
      sum_x += best_d.x();
      sum_y += best_d.y();
      sum2 += best_d.squaredNorm();
      ++n;
    }
    ASSERT_GE(n, 30) << "level " << level;
    const double rms = std::sqrt(sum2 / n);
    LOG(INFO) << "blobs level " << level << ": n " << n << " mean dx "
              << sum_x / n << " dy " << sum_y / n << " rms " << rms;
    EXPECT_LT(std::abs(sum_x / n), 0.05) << "level " << level;
    EXPECT_LT(std::abs(sum_y / n), 0.05) << "level " << level;
    EXPECT_LT(rms, 0.1) << "level " << level;
  }
}

TEST(ExtractFeatures, EveryRegionKeepsItsShare) {
  // Strong texture everywhere except the right third, which gets a faint
  // copy: without the grid the cap would go to the strong two thirds.
  testing::SyntheticPlaneScene scene;
  const testing::SyntheticView view =
      scene.Render(testing::SyntheticPlaneScene::MakeCamera(),
                   testing::SyntheticPlaneScene::MakeEo({0, 0, 500}, 0, 0, 0),
                   0.5);
  cv::Mat image = view.image.clone();
  cv::Mat right = image(cv::Rect(800, 0, 400, 900));
  right.convertTo(right, CV_8U, 0.25, 96);
  FeatureExtractionOptions all;
  all.max_num_features = 1000000;
  const FeatureSet every = ExtractFeatures(image, all);
  std::vector<int> available(9, 0);
  for (const Keypoint& kp : every.keypoints) {
    ++available[GridCellOf(kp.x_px, kp.y_px, 1200, 900, 3, 3)];
  }
  FeatureExtractionOptions options;
  options.max_num_features = 900;
  const FeatureSet features = ExtractFeatures(image, options);
  ASSERT_EQ(features.keypoints.size(), 900u);
  ASSERT_EQ(features.descriptors.rows, 900);
  std::vector<int> per_cell(9, 0);
  for (const Keypoint& kp : features.keypoints) {
    ++per_cell[GridCellOf(kp.x_px, kp.y_px, 1200, 900, 3, 3)];
  }
  for (int c = 0; c < 9; ++c) {
    // Every cell keeps its share of 100 or all it has; the faint right
    // column (cells 2, 5, 8) has fewer and keeps all of them.
    EXPECT_GE(per_cell[c], std::min(100, available[c])) << "cell " << c;
    if (available[c] < 100) {
      EXPECT_EQ(per_cell[c], available[c]);
    }
  }
  EXPECT_LT(available[2], 100);
}

TEST(ReadImageForExtraction, CorruptAndTruncatedFilesNameThePath) {
  aat::testing::TempDir dir;
  cv::Mat image(64, 64, CV_8U, cv::Scalar(100));
  cv::randu(image, 0, 255);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", image, jpeg);
  const std::string good = dir / "good.jpg";
  std::ofstream(good, std::ios::binary)
      .write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  EXPECT_EQ(ReadImageForExtraction(good).rows, 64);
  const std::string truncated = dir / "truncated.jpg";
  std::ofstream(truncated, std::ios::binary)
      .write(reinterpret_cast<const char*>(jpeg.data()), jpeg.size() / 2);
  const std::string garbage = dir / "garbage.png";
  std::ofstream(garbage) << "not an image";
  for (const std::string& path :
       {truncated, garbage, std::string(dir / "missing.tif")}) {
    try {
      ReadImageForExtraction(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace aat

namespace aat {
namespace {

// A detection image beyond max_detection_pixels (SIFT's pyramid would not
// fit in memory: a 100 MP image at level 0 took 24 GB and was killed) is an
// error naming the level that fits; at that level the image is extracted.
TEST(ExtractFeatures, DetectionImageTooLargeIsAnErrorNamingTheLevel) {
  const cv::Mat image(1500, 2000, CV_8UC1, cv::Scalar(100));
  FeatureExtractionOptions options;
  options.max_detection_pixels = 1000000;
  try {
    ExtractFeatures(image, options);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "detection at level 0 of a 2000 x 1500 px image: 3 MP, more "
              "than the 1 MP SIFT can detect on in bounded memory (about 0.5 "
              "GB); use --detection-level 1 or --max-detection-size");
  }
  options.detection_level = 1;
  EXPECT_NO_THROW(ExtractFeatures(image, options));
}

}  // namespace
}  // namespace aat

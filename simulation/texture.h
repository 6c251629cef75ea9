// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Ground texture of the image renderer: a raster image georeferenced in the
// mapping frame `m` (DESIGN.md section 2: X east, Y north, metres), sampled
// with a filter whose size follows the ground footprint of the image pixel.
//
// Georeference: the centre of texel (col, row) (row 0 at the top, rows run
// southwards as in an orthophoto) lies at
//   X = top_left.x + col * texel_size,   Y = top_left.y - row * texel_size.
// Outside the raster the texture repeats (REPEAT), repeats mirrored (MIRROR:
// seamless, the default for orthophotos) or continues its border (CLAMP).
//
// Filtering (Williams 1983, "Pyramidal parametrics", SIGGRAPH): a mip-map
// pyramid (binomial kernel [1 3 3 1]/8 centred between texel pairs, then
// every second position; level k has texels of 2^k * texel_size, texel i of
// level k is centred at level-0 texel 2^k (i + 0.5) - 0.5, so texel
// boundaries of all levels nest, as in GPU mip-maps) and trilinear sampling:
// bilinear within the two levels bracketing log2(footprint / texel_size),
// linear between them.
// Where a ground pixel is smaller than a texel (footprint <= texel size) this
// is plain bilinear interpolation of the full-resolution raster.
//
// Optional procedural detail (TextureDetailOptions) adds band-limited value
// noise below the raster's resolution, so that a texture used at a finer
// ground sampling than its own still carries image-scale structure. Each
// octave fades out between footprints of 1/4 and 1/2 of its lattice spacing,
// so the detail neither aliases nor looks like pixel noise.
//
// MakeDefaultTexture loads the shipped orthophoto (simulation/data/: a
// reduced copy of PDAL's Autzen Stadium orthophoto, BSD licence, see
// simulation/data/README.md); MakeCheckerboardTexture makes the test
// pattern of the renderer tests.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace aat {

enum class TextureWrap { CLAMP, REPEAT, MIRROR };

// Procedural sub-texel detail: value noise (smoothly interpolated random
// lattice values in [-1, 1]) in `num_octaves` octaves with lattice spacings
// max_lattice_spacing_m / 2^k, modulating the brightness multiplicatively:
// value * (1 + sum_k amplitude * persistence^k * fade_k * noise_k).
struct TextureDetailOptions {
  // Relative brightness modulation of the first octave, [0, 1); 0 disables
  // the detail.
  double amplitude = 0.0;
  // Lattice spacing of the coarsest octave, m; > 0. Typically the raster's
  // texel size.
  double max_lattice_spacing_m = 0.3;
  // Number of octaves, [1, 16].
  int num_octaves = 3;
  // Amplitude ratio of successive octaves, (0, 1].
  double persistence = 0.8;
  uint64_t seed = 1;

  bool Check() const;
};

class Texture {
 public:
  // `image`: CV_8UC1 or CV_8UC3 (BGR), at least 2 x 2 texels.
  // top_left_in_mapping: centre of texel (0, 0), m; texel_size_m > 0.
  Texture(const cv::Mat& image,
          const Eigen::Vector2d& top_left_in_mapping,
          double texel_size_m,
          TextureWrap wrap = TextureWrap::MIRROR);

  void SetDetail(const TextureDetailOptions& detail);
  const TextureDetailOptions& detail() const { return detail_; }

  // Filtered texture value at mapping-frame (x, y), m, for a pixel whose
  // ground footprint (side length of the area the pixel integrates) is
  // footprint_m. Writes channels() values in grey levels [0, 255].
  void Sample(double x, double y, double footprint_m, float* out) const;

  int channels() const { return channels_; }
  double texel_size_m() const { return texel_size_; }
  const Eigen::Vector2d& top_left_in_mapping() const { return top_left_; }
  TextureWrap wrap() const { return wrap_; }
  // Raster size in texels (level 0).
  int width() const { return levels_[0].cols; }
  int height() const { return levels_[0].rows; }
  // Ground extent of one period of the raster, m.
  Eigen::Vector2d ExtentM() const {
    return texel_size_ * Eigen::Vector2d(width(), height());
  }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  // Pyramid level k (0: the raster itself).
  const cv::Mat& level(int k) const { return levels_[k]; }
  // Mean value per channel of the raster (grey levels).
  cv::Scalar MeanValue() const;

 private:
  void SampleLevel(int level, double u, double v, float* out) const;
  double DetailFactor(double x, double y, double footprint_m) const;

  std::vector<cv::Mat> levels_;
  Eigen::Vector2d top_left_;
  double texel_size_ = 1.0;
  double inv_texel_size_ = 1.0;
  TextureWrap wrap_ = TextureWrap::MIRROR;
  int channels_ = 1;
  TextureDetailOptions detail_;
};

// Path of the shipped orthophoto (simulation/data/autzen_reduced.jpg in the
// source tree, fixed at build time).
std::string DefaultTexturePath();

// The default, real-looking ground texture.
struct DefaultTextureOptions {
  // Raster to load; empty: DefaultTexturePath(). Any image OpenCV reads.
  std::string path;
  // Where the centre of the raster lies in the mapping frame, m.
  Eigen::Vector2d center_in_mapping = Eigen::Vector2d::Zero();
  // Ground size of one texel, m; > 0. The shipped copy keeps the
  // original's 1 ft = 0.3048 m texels (3200 x 3200 texels, 975 m square); a
  // larger value stretches the orthophoto over a larger area, a smaller one
  // shrinks it.
  double texel_size_m = 0.3048;
  // Load as one grey channel instead of BGR (less memory, a little faster).
  bool grayscale = false;
  TextureWrap wrap = TextureWrap::MIRROR;
  // Procedural detail; the default adds five octaves from 4 texels down to
  // 1/4 texel (the orthophoto is softer than its texel size), which keeps
  // the SIFT keypoint density of renders at 0.1-0.3 m ground sampling close
  // to that of real aerial images (bench/sift_density.cc, report in
  // simulation/data/README.md). max_lattice_spacing_m <= 0 means: 4 *
  // texel_size_m.
  TextureDetailOptions detail = DefaultDetail();

  static TextureDetailOptions DefaultDetail() {
    TextureDetailOptions d;
    d.amplitude = 0.17;
    d.max_lattice_spacing_m = 0.0;
    d.num_octaves = 5;
    d.persistence = 0.8;
    return d;
  }
  bool Check() const;
};

// Loads the default texture; throws with the path when it cannot be read.
Texture MakeDefaultTexture(const DefaultTextureOptions& options = {});

// Checkerboard test pattern: squares of square_size_m, each
// texels_per_square texels wide, squares_x by squares_y squares per period
// (even numbers keep REPEAT seamless), grey levels `dark` and `bright`, one
// channel. The square corners lie exactly on texel boundaries at
//   (corner_in_mapping.x + a * square_size_m, corner_in_mapping.y + b *
//   square_size_m) for all integers a, b (with REPEAT),
// and the square whose south-west... rather: the square east and south of
// corner_in_mapping (a, b = 0) is dark.
Texture MakeCheckerboardTexture(double square_size_m,
                                int texels_per_square,
                                int squares_x,
                                int squares_y,
                                const Eigen::Vector2d& corner_in_mapping,
                                int dark = 40,
                                int bright = 215,
                                TextureWrap wrap = TextureWrap::REPEAT);

}  // namespace aat

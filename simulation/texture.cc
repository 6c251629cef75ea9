// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/texture.h"

#include "core/logging.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#ifndef AAT_SIMULATION_DATA_DIR
#define AAT_SIMULATION_DATA_DIR "simulation/data"
#endif

namespace aat {
namespace {

// Index i folded into [0, n) by the wrap mode.
inline int WrapIndex(int i, int n, TextureWrap wrap) {
  if (i >= 0 && i < n) return i;
  switch (wrap) {
    case TextureWrap::REPEAT: {
      const int m = i % n;
      return m < 0 ? m + n : m;
    }
    case TextureWrap::MIRROR: {
      const int period = 2 * n;
      int m = i % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case TextureWrap::CLAMP:
    default:
      return i < 0 ? 0 : n - 1;
  }
}

// Next pyramid level: binomial filter [1 3 3 1]/8 centred between two
// texels, then every second position, so that texel i of the result covers
// texels 2i and 2i+1 (centre 2i + 0.5) and texel boundaries of all levels
// nest. The border follows the wrap mode.
cv::Mat PyrDown(const cv::Mat& src, TextureWrap wrap) {
  const int cn = src.channels();
  const int out_cols = (src.cols + 1) / 2, out_rows = (src.rows + 1) / 2;
  static const float kWeights[4] = {1.f / 8, 3.f / 8, 3.f / 8, 1.f / 8};
  // Horizontal pass: src.rows x out_cols.
  cv::Mat horizontal(src.rows, out_cols, CV_32FC(cn));
  for (int r = 0; r < src.rows; ++r) {
    const uint8_t* in = src.ptr<uint8_t>(r);
    float* out = horizontal.ptr<float>(r);
    for (int c = 0; c < out_cols; ++c) {
      for (int k = 0; k < cn; ++k) out[c * cn + k] = 0.f;
      for (int m = 0; m < 4; ++m) {
        const int cc = WrapIndex(2 * c - 1 + m, src.cols, wrap);
        for (int k = 0; k < cn; ++k)
          out[c * cn + k] += kWeights[m] * in[cc * cn + k];
      }
    }
  }
  cv::Mat result(out_rows, out_cols, src.type());
  std::vector<float> acc(static_cast<size_t>(out_cols) * cn);
  for (int r = 0; r < out_rows; ++r) {
    std::fill(acc.begin(), acc.end(), 0.f);
    for (int m = 0; m < 4; ++m) {
      const float* in =
          horizontal.ptr<float>(WrapIndex(2 * r - 1 + m, src.rows, wrap));
      for (size_t q = 0; q < acc.size(); ++q) acc[q] += kWeights[m] * in[q];
    }
    uint8_t* out = result.ptr<uint8_t>(r);
    for (size_t q = 0; q < acc.size(); ++q) {
      out[q] = static_cast<uint8_t>(std::clamp(std::lround(acc[q]), 0L, 255L));
    }
  }
  return result;
}

// 32-bit integer hash (Wellons' "lowbias32") of a lattice point.
inline uint32_t HashLattice(int64_t ix, int64_t iy, uint32_t salt) {
  uint32_t h = static_cast<uint32_t>(ix) * 0x9E3779B1u ^
               static_cast<uint32_t>(iy) * 0x85EBCA77u ^ salt;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

inline double LatticeValue(int64_t ix, int64_t iy, uint32_t salt) {
  return HashLattice(ix, iy, salt) * (2.0 / 4294967295.0) - 1.0;
}

// Value noise in [-1, 1] at lattice coordinates (x, y), quintic fade.
double ValueNoise(double x, double y, uint32_t salt) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * tx * (tx * (tx * 6.0 - 15.0) + 10.0);
  const double sy = ty * ty * ty * (ty * (ty * 6.0 - 15.0) + 10.0);
  const double v00 = LatticeValue(ix, iy, salt);
  const double v10 = LatticeValue(ix + 1, iy, salt);
  const double v01 = LatticeValue(ix, iy + 1, salt);
  const double v11 = LatticeValue(ix + 1, iy + 1, salt);
  const double a = v00 + sx * (v10 - v00);
  const double b = v01 + sx * (v11 - v01);
  return a + sy * (b - a);
}

// cos and sin of k * 1.1 rad, k = 0..15.
struct OctaveRotations {
  double cos[16], sin[16];
  OctaveRotations() {
    for (int k = 0; k < 16; ++k) {
      cos[k] = std::cos(1.1 * k);
      sin[k] = std::sin(1.1 * k);
    }
  }
};
const OctaveRotations kOctaveRotations;
const double* const kOctaveCos = kOctaveRotations.cos;
const double* const kOctaveSin = kOctaveRotations.sin;

}  // namespace

bool TextureDetailOptions::Check() const {
  CHECK_OPTION_GE(amplitude, 0.0);
  CHECK_OPTION_LT(amplitude, 1.0);
  CHECK_OPTION_GT(max_lattice_spacing_m, 0.0);
  CHECK_OPTION_GE(num_octaves, 1);
  CHECK_OPTION_LE(num_octaves, 16);
  CHECK_OPTION_GT(persistence, 0.0);
  CHECK_OPTION_LE(persistence, 1.0);
  return true;
}

bool DefaultTextureOptions::Check() const {
  CHECK_OPTION_GT(texel_size_m, 0.0);
  TextureDetailOptions d = detail;
  if (d.max_lattice_spacing_m <= 0.0)
    d.max_lattice_spacing_m = 4.0 * texel_size_m;
  return d.Check();
}

Texture::Texture(const cv::Mat& image,
                 const Eigen::Vector2d& top_left_in_mapping,
                 double texel_size_m,
                 TextureWrap wrap)
    : top_left_(top_left_in_mapping),
      texel_size_(texel_size_m),
      inv_texel_size_(1.0 / texel_size_m),
      wrap_(wrap) {
  THROW_CHECK(image.type() == CV_8UC1 || image.type() == CV_8UC3);
  THROW_CHECK_GE(image.cols, 2);
  THROW_CHECK_GE(image.rows, 2);
  THROW_CHECK_GT(texel_size_m, 0.0);
  channels_ = image.channels();
  levels_.push_back(image.clone());
  while (levels_.back().cols > 2 && levels_.back().rows > 2) {
    levels_.push_back(PyrDown(levels_.back(), wrap_));
  }
}

void Texture::SetDetail(const TextureDetailOptions& detail) {
  THROW_CHECK(detail.Check());
  detail_ = detail;
}

cv::Scalar Texture::MeanValue() const { return cv::mean(levels_[0]); }

void Texture::SampleLevel(int level, double u, double v, float* out) const {
  const cv::Mat& img = levels_[level];
  // Level-k texel i is centred at level-0 texel 2^k (i + 0.5) - 0.5.
  const double scale = 1.0 / static_cast<double>(1 << level);
  const double lu = (u + 0.5) * scale - 0.5, lv = (v + 0.5) * scale - 0.5;
  const double fu = std::floor(lu), fv = std::floor(lv);
  const float wu = static_cast<float>(lu - fu),
              wv = static_cast<float>(lv - fv);
  int c0 = static_cast<int>(fu), r0 = static_cast<int>(fv);
  int c1 = c0 + 1, r1 = r0 + 1;
  if (c0 < 0 || c1 >= img.cols) {
    c0 = WrapIndex(c0, img.cols, wrap_);
    c1 = WrapIndex(c1, img.cols, wrap_);
  }
  if (r0 < 0 || r1 >= img.rows) {
    r0 = WrapIndex(r0, img.rows, wrap_);
    r1 = WrapIndex(r1, img.rows, wrap_);
  }
  const uint8_t* row0 = img.ptr<uint8_t>(r0);
  const uint8_t* row1 = img.ptr<uint8_t>(r1);
  const int cn = channels_;
  for (int k = 0; k < cn; ++k) {
    const float a =
        row0[c0 * cn + k] + wu * (row0[c1 * cn + k] - row0[c0 * cn + k]);
    const float b =
        row1[c0 * cn + k] + wu * (row1[c1 * cn + k] - row1[c0 * cn + k]);
    out[k] = a + wv * (b - a);
  }
}

double Texture::DetailFactor(double x, double y, double footprint_m) const {
  double sum = 0.0;
  double amplitude = detail_.amplitude;
  double spacing = detail_.max_lattice_spacing_m;
  for (int k = 0; k < detail_.num_octaves; ++k) {
    // Full weight while the footprint is below 1/4 of the lattice spacing,
    // none from 1/2 on: finer, the octave would look like pixel noise and
    // then alias.
    const double ratio = footprint_m / spacing;
    if (ratio >= 0.5) break;  // finer octaves fade out even more
    const double fade = ratio <= 0.25 ? 1.0 : 2.0 - 4.0 * ratio;
    // Each octave's lattice is rotated by its own angle (k * 1.1 rad) so
    // that the lattice directions do not show.
    const double cs = kOctaveCos[k], sn = kOctaveSin[k];
    sum += amplitude * fade *
           ValueNoise((cs * x - sn * y) / spacing,
                      (sn * x + cs * y) / spacing,
                      static_cast<uint32_t>(detail_.seed * 977u + k * 7919u));
    amplitude *= detail_.persistence;
    spacing *= 0.5;
  }
  return 1.0 + sum;
}

void Texture::Sample(double x, double y, double footprint_m, float* out) const {
  const double u = (x - top_left_.x()) * inv_texel_size_;
  const double v = (top_left_.y() - y) * inv_texel_size_;
  const double lod = footprint_m > texel_size_
                         ? std::log2(footprint_m * inv_texel_size_)
                         : 0.0;
  const int max_level = num_levels() - 1;
  if (lod <= 0.0) {
    SampleLevel(0, u, v, out);
  } else if (lod >= max_level) {
    SampleLevel(max_level, u, v, out);
  } else {
    const int k = static_cast<int>(lod);
    const float w = static_cast<float>(lod - k);
    float a[4], b[4];
    SampleLevel(k, u, v, a);
    SampleLevel(k + 1, u, v, b);
    for (int c = 0; c < channels_; ++c) out[c] = a[c] + w * (b[c] - a[c]);
  }
  if (detail_.amplitude > 0.0) {
    const float factor = static_cast<float>(DetailFactor(x, y, footprint_m));
    for (int c = 0; c < channels_; ++c) out[c] *= factor;
  }
}

std::string DefaultTexturePath() {
  return std::string(AAT_SIMULATION_DATA_DIR) + "/autzen_reduced.jpg";
}

Texture MakeDefaultTexture(const DefaultTextureOptions& options) {
  THROW_CHECK(options.Check());
  const std::string path =
      options.path.empty() ? DefaultTexturePath() : options.path;
  const cv::Mat image = cv::imread(
      path, options.grayscale ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (image.empty()) {
    throw std::runtime_error("Cannot read texture image: " + path);
  }
  const double g = options.texel_size_m;
  const Eigen::Vector2d top_left(
      options.center_in_mapping.x() - 0.5 * (image.cols - 1) * g,
      options.center_in_mapping.y() + 0.5 * (image.rows - 1) * g);
  Texture texture(image, top_left, g, options.wrap);
  TextureDetailOptions detail = options.detail;
  if (detail.max_lattice_spacing_m <= 0.0) {
    detail.max_lattice_spacing_m = 4.0 * g;
  }
  texture.SetDetail(detail);
  return texture;
}

Texture MakeCheckerboardTexture(double square_size_m,
                                int texels_per_square,
                                int squares_x,
                                int squares_y,
                                const Eigen::Vector2d& corner_in_mapping,
                                int dark,
                                int bright,
                                TextureWrap wrap) {
  THROW_CHECK_GT(square_size_m, 0.0);
  THROW_CHECK_GE(texels_per_square, 1);
  THROW_CHECK_GE(squares_x, 1);
  THROW_CHECK_GE(squares_y, 1);
  const int n = texels_per_square;
  cv::Mat image(squares_y * n, squares_x * n, CV_8UC1);
  for (int r = 0; r < image.rows; ++r) {
    uint8_t* row = image.ptr<uint8_t>(r);
    for (int c = 0; c < image.cols; ++c) {
      row[c] = static_cast<uint8_t>(((r / n + c / n) % 2 == 0) ? dark : bright);
    }
  }
  const double g = square_size_m / n;
  // Texel centres half a texel inside the corner, so square edges fall on
  // texel boundaries.
  const Eigen::Vector2d top_left =
      corner_in_mapping + Eigen::Vector2d(0.5 * g, -0.5 * g);
  return Texture(image, top_left, g, wrap);
}

}  // namespace aat

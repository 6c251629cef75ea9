// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/renderer.h"

#include "core/logging.h"
#include "core/parallel.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

namespace aat {
namespace {

// splitmix64 (Steele, Lea & Flood 2014): a fast, well-mixed hash that makes
// the noise a function of (seed, pixel, channel) alone.
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Standard normal deviate from a 64-bit key (Box-Muller).
inline double GaussianFromKey(uint64_t key) {
  const uint64_t h1 = SplitMix64(key);
  const uint64_t h2 = SplitMix64(h1 ^ 0xD6E8FEB86659FD93ull);
  const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// Exactly computed ray at a coarse-grid pixel.
struct Node {
  double u = 0.0, v = 0.0;  // ideal image coordinates reduced to the PP, mm
  double t = std::numeric_limits<double>::quiet_NaN();  // ray length, m
  double x = 0.0, y = 0.0;  // ground position, mapping frame, m
};

class Renderer {
 public:
  Renderer(const Camera& camera,
           const ExteriorOrientation& eo,
           const Terrain& terrain,
           const Texture& texture,
           const RenderOptions& options)
      : camera_(camera),
        eo_(eo),
        terrain_(terrain),
        texture_(texture),
        options_(options),
        params_(camera.Params()),
        step_(options.coarse_grid_step_px) {
    num_threads_ = options.num_threads > 0
                       ? options.num_threads
                       : std::max(1u, std::thread::hardware_concurrency());
    in_channels_ = texture.channels();
    out_channels_ = (options.grayscale || in_channels_ == 1) ? 1 : 3;
    node_cols_ = (camera.width_px - 1 + step_ - 1) / step_ + 1;
    node_rows_ = (camera.height_px - 1 + step_ - 1) / step_ + 1;
    node_cols_ = std::max(node_cols_, 2);
    node_rows_ = std::max(node_rows_, 2);
  }

  cv::Mat Render(RenderSummary* summary) {
    ComputeNodes();
    const int width = camera_.width_px, height = camera_.height_px;
    cv::Mat image(height, width, out_channels_ == 1 ? CV_8UC1 : CV_8UC3);
    std::atomic<int64_t> fallbacks(0), misses(0);
    ParallelFor(height, num_threads_, [&](int row) {
      int64_t row_fallbacks = 0, row_misses = 0;
      RenderRow(row, image.ptr<uint8_t>(row), &row_fallbacks, &row_misses);
      fallbacks += row_fallbacks;
      misses += row_misses;
    });
    if (summary != nullptr) {
      summary->num_samples = static_cast<int64_t>(width) * height *
                             options_.supersampling * options_.supersampling;
      summary->num_fallback_samples = fallbacks;
      summary->num_missed_samples = misses;
      summary->num_threads = num_threads_;
    }
    return image;
  }

 private:
  const Node& NodeAt(int i, int j) const { return nodes_[j * node_cols_ + i]; }

  void ComputeNodes() {
    nodes_.assign(static_cast<size_t>(node_cols_) * node_rows_, Node());
    ParallelFor(node_rows_, num_threads_, [&](int j) {
      for (int i = 0; i < node_cols_; ++i) {
        Node& node = nodes_[j * node_cols_ + i];
        const Eigen::Vector2d xy =
            camera_.ImageFromPixel(Eigen::Vector2d(i * step_, j * step_));
        const Eigen::Vector3d ray = camera_.RayFromImage(xy);
        node.u = -camera_.camera_constant_mm * ray.x() / ray.z();
        node.v = -camera_.camera_constant_mm * ray.y() / ray.z();
        const Eigen::Vector3d direction = eo_.mapping_from_camera * ray;
        const std::optional<double> t =
            terrain_.IntersectRay(eo_.center_in_mapping, direction);
        if (t) {
          node.t = *t;
          node.x = eo_.center_in_mapping.x() + *t * direction.x();
          node.y = eo_.center_in_mapping.y() + *t * direction.y();
        }
      }
    });
  }

  // Samples the texture at sub-pixel position (pc, pr); false on a miss.
  bool SampleAt(double pc, double pr, float* value, int64_t* fallbacks) const {
    const double gc = pc / step_, gr = pr / step_;
    const int i =
        std::clamp(static_cast<int>(std::floor(gc)), 0, node_cols_ - 2);
    const int j =
        std::clamp(static_cast<int>(std::floor(gr)), 0, node_rows_ - 2);
    const double fx = gc - i, fy = gr - j;
    const Node& n00 = NodeAt(i, j);
    const Node& n10 = NodeAt(i + 1, j);
    const Node& n01 = NodeAt(i, j + 1);
    const Node& n11 = NodeAt(i + 1, j + 1);
    const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy),
                 w01 = (1 - fx) * fy, w11 = fx * fy;
    const Eigen::Vector2d xy = camera_.ImageFromPixel(Eigen::Vector2d(pc, pr));
    const double c = camera_.camera_constant_mm;
    Eigen::Vector3d ray_in_camera;
    Eigen::Vector3d direction;
    double t = 0.0;
    const bool nodes_ok = std::isfinite(n00.t) && std::isfinite(n10.t) &&
                          std::isfinite(n01.t) && std::isfinite(n11.t);
    bool ok = false;
    if (nodes_ok) {
      // Undistort by fixed-point iteration from the interpolated start
      // (the same iteration as Camera::RayFromImage, a much closer start).
      const double du = xy.x() - camera_.principal_point_mm.x();
      const double dv = xy.y() - camera_.principal_point_mm.y();
      double u = w00 * n00.u + w10 * n10.u + w01 * n01.u + w11 * n11.u;
      double v = w00 * n00.v + w10 * n10.v + w01 * n01.v + w11 * n11.v;
      // The start is within ~1e-4 px; each iteration gains the factor
      // |d(dx)/du| ~ 3 k1 r^2 << 1, so 1e-8 mm takes 1-3 iterations.
      for (int iter = 0; iter < 10; ++iter) {
        double dx, dy;
        Distortion(params_.data(), u, v, &dx, &dy);
        const double nu = du - dx, nv = dv - dy;
        const double change = std::abs(nu - u) + std::abs(nv - v);
        u = nu;
        v = nv;
        if (change < 1e-8) break;
      }
      ray_in_camera = Eigen::Vector3d(u, v, -c).normalized();
      direction = eo_.mapping_from_camera * ray_in_camera;
      t = w00 * n00.t + w10 * n10.t + w01 * n01.t + w11 * n11.t;
      ok = terrain_.RefineRayIntersection(eo_.center_in_mapping, direction, &t);
    } else {
      ray_in_camera = camera_.RayFromImage(xy);
      direction = eo_.mapping_from_camera * ray_in_camera;
    }
    if (!ok) {
      ++*fallbacks;
      const std::optional<double> exact =
          terrain_.IntersectRay(eo_.center_in_mapping, direction);
      if (!exact) return false;
      t = *exact;
    }
    const double gx = eo_.center_in_mapping.x() + t * direction.x();
    const double gy = eo_.center_in_mapping.y() + t * direction.y();
    // Ground footprint of one pixel: derivative of the interpolated ground
    // position of the cell (smooth enough to pick a pyramid level).
    double footprint = 0.0;
    if (nodes_ok) {
      const double dxc =
          ((n10.x - n00.x) * (1 - fy) + (n11.x - n01.x) * fy) / step_;
      const double dyc =
          ((n10.y - n00.y) * (1 - fy) + (n11.y - n01.y) * fy) / step_;
      const double dxr =
          ((n01.x - n00.x) * (1 - fx) + (n11.x - n10.x) * fx) / step_;
      const double dyr =
          ((n01.y - n00.y) * (1 - fx) + (n11.y - n10.y) * fx) / step_;
      footprint =
          std::sqrt(std::max(dxc * dxc + dyc * dyc, dxr * dxr + dyr * dyr));
    } else {
      // Near a miss: the footprint from the slant range and the angle.
      footprint = t * camera_.pixel_pitch_mm / c;
    }
    footprint *= lod_scale_ / options_.supersampling;
    texture_.Sample(gx, gy, footprint, value);
    return true;
  }

  void RenderRow(int row,
                 uint8_t* out,
                 int64_t* fallbacks,
                 int64_t* misses) const {
    const int s = options_.supersampling;
    const double inv_samples = 1.0 / (s * s);
    for (int col = 0; col < camera_.width_px; ++col) {
      float sum[3] = {0.f, 0.f, 0.f};
      for (int a = 0; a < s; ++a) {
        for (int b = 0; b < s; ++b) {
          const double pr = row + (a + 0.5) / s - 0.5;
          const double pc = col + (b + 0.5) / s - 0.5;
          float value[4];
          if (SampleAt(pc, pr, value, fallbacks)) {
            for (int k = 0; k < in_channels_; ++k) sum[k] += value[k];
          } else {
            for (int k = 0; k < in_channels_; ++k)
              sum[k] += options_.background;
            ++*misses;
          }
        }
      }
      double pixel[3];
      if (out_channels_ == 1 && in_channels_ == 3) {
        // BT.601 luma of BGR.
        pixel[0] =
            (0.114 * sum[0] + 0.587 * sum[1] + 0.299 * sum[2]) * inv_samples;
      } else {
        for (int k = 0; k < out_channels_; ++k) pixel[k] = sum[k] * inv_samples;
      }
      for (int k = 0; k < out_channels_; ++k) {
        double value = pixel[k];
        if (options_.noise_sigma > 0.0) {
          const uint64_t key =
              SplitMix64(options_.seed) ^
              ((static_cast<uint64_t>(row) * camera_.width_px + col) * 4 + k);
          value += options_.noise_sigma * GaussianFromKey(key);
        }
        out[col * out_channels_ + k] =
            static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  }

  const Camera& camera_;
  const ExteriorOrientation& eo_;
  const Terrain& terrain_;
  const Texture& texture_;
  const RenderOptions& options_;
  const Eigen::Matrix<double, kNumCameraParams, 1> params_;
  const int step_;
  const double lod_scale_ = std::exp2(options_.lod_bias);
  int num_threads_ = 1;
  int in_channels_ = 1;
  int out_channels_ = 1;
  int node_cols_ = 2;
  int node_rows_ = 2;
  std::vector<Node> nodes_;
};

}  // namespace

bool RenderOptions::Check() const {
  CHECK_OPTION_GE(noise_sigma, 0.0);
  CHECK_OPTION_GE(jpeg_quality, 0);
  CHECK_OPTION_LE(jpeg_quality, 100);
  CHECK_OPTION_GE(supersampling, 1);
  CHECK_OPTION_LE(supersampling, 8);
  CHECK_OPTION_GE(lod_bias, -2.0);
  CHECK_OPTION_LE(lod_bias, 2.0);
  CHECK_OPTION_GE(coarse_grid_step_px, 1);
  CHECK_OPTION_LE(coarse_grid_step_px, 64);
  CHECK_OPTION_GE(num_threads, 0);
  CHECK_OPTION_GE(background, 0);
  CHECK_OPTION_LE(background, 255);
  return true;
}

std::vector<uint8_t> EncodeJpeg(const cv::Mat& image, int quality) {
  THROW_CHECK_GE(quality, 1);
  THROW_CHECK_LE(quality, 100);
  std::vector<uint8_t> bytes;
  THROW_CHECK(
      cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}));
  return bytes;
}

cv::Mat RenderImage(const Camera& camera,
                    const ExteriorOrientation& eo,
                    const Terrain& terrain,
                    const Texture& texture,
                    const RenderOptions& options,
                    RenderSummary* summary) {
  THROW_CHECK(options.Check());
  THROW_CHECK_GT(camera.width_px, 0);
  THROW_CHECK_GT(camera.height_px, 0);
  THROW_CHECK_GT(camera.pixel_pitch_mm, 0.0);
  THROW_CHECK_GT(camera.camera_constant_mm, 0.0);
  const auto start = std::chrono::steady_clock::now();
  Renderer renderer(camera, eo, terrain, texture, options);
  cv::Mat image = renderer.Render(summary);
  if (options.jpeg_quality > 0) {
    const std::vector<uint8_t> bytes = EncodeJpeg(image, options.jpeg_quality);
    image = cv::imdecode(
        bytes, image.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  }
  if (summary != nullptr) {
    summary->width_px = camera.width_px;
    summary->height_px = camera.height_px;
    summary->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
  }
  return image;
}

std::optional<Eigen::Vector3d> GroundPointOfPixel(
    const Camera& camera,
    const ExteriorOrientation& eo,
    const Terrain& terrain,
    const Eigen::Vector2d& col_row) {
  const Eigen::Vector3d ray =
      camera.RayFromImage(camera.ImageFromPixel(col_row));
  return terrain.IntersectRayPoint(eo.center_in_mapping,
                                   eo.mapping_from_camera * ray);
}

}  // namespace aat

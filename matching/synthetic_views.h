// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Test fixture of the matching tests: a flat textured ground plane Z = 0
// (mapping frame) seen by two known cameras, so that the true correspondence
// of every pixel is known exactly. The texture is band-limited value noise
// (octaves of random lattices, bicubically interpolated); images are
// rendered by casting each pixel's ray (full camera model, distortion
// included) onto the plane and sampling the texture bilinearly, plus
// Gaussian noise.

#include "core/camera.h"
#include "core/rotation.h"
#include "core/scene.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <optional>

namespace aat::testing {

struct SyntheticView {
  Camera camera;
  ExteriorOrientation eo;
  cv::Mat image;  // CV_8UC1
};

class SyntheticPlaneScene {
 public:
  // Texture of `texels` x `texels` at `texel_m` with its top-left texel
  // centre at (x0, y0) (rows run southwards).
  explicit SyntheticPlaneScene(uint64_t seed = 7,
                               int texels = 2800,
                               double texel_m = 0.3,
                               double x0_m = -320.0,
                               double y0_m = 420.0)
      : texel_m_(texel_m), x0_m_(x0_m), y0_m_(y0_m) {
    cv::RNG rng(seed);
    texture_ = cv::Mat::zeros(texels, texels, CV_32F);
    double amplitude = 1.0;
    // Octaves from 64-texel lattices down to 2-texel lattices.
    for (int spacing = 64; spacing >= 2; spacing /= 2) {
      const int n = texels / spacing + 2;
      cv::Mat lattice(n, n, CV_32F);
      rng.fill(lattice, cv::RNG::UNIFORM, -1.0, 1.0);
      cv::Mat up;
      cv::resize(lattice,
                 up,
                 cv::Size(n * spacing, n * spacing),
                 0,
                 0,
                 cv::INTER_CUBIC);
      texture_ += amplitude * up(cv::Rect(0, 0, texels, texels));
      amplitude *= 0.75;
    }
    double lo, hi;
    cv::minMaxLoc(texture_, &lo, &hi);
    texture_ = (texture_ - lo) * (200.0 / (hi - lo)) + 28.0;
  }

  static Camera MakeCamera(CameraId id = 1) {
    Camera camera;
    camera.camera_id = id;
    camera.name = "synthetic";
    camera.width_px = 1200;
    camera.height_px = 900;
    camera.pixel_pitch_mm = 0.01;
    camera.camera_constant_mm = 12.0;  // f = 1200 px
    camera.principal_point_mm = Eigen::Vector2d(0.05, -0.03);
    camera.k1 = -0.02;
    camera.p1 = 1e-4;
    return camera;
  }

  static ExteriorOrientation MakeEo(const Eigen::Vector3d& center,
                                    double omega_deg,
                                    double phi_deg,
                                    double kappa_deg) {
    const double d = 3.14159265358979323846 / 180.0;
    ExteriorOrientation eo;
    eo.center_in_mapping = center;
    eo.mapping_from_camera =
        RotationFromOpk(omega_deg * d, phi_deg * d, kappa_deg * d);
    return eo;
  }

  // The ground point (Z = 0) of a pixel; nullopt when the ray misses.
  static std::optional<Eigen::Vector3d> GroundOfPixel(
      const Camera& camera,
      const ExteriorOrientation& eo,
      const Eigen::Vector2d& col_row) {
    const Eigen::Vector3d d =
        eo.mapping_from_camera *
        camera.RayFromImage(camera.ImageFromPixel(col_row));
    if (d.z() >= 0.0) return std::nullopt;
    const double lambda = -eo.center_in_mapping.z() / d.z();
    return eo.center_in_mapping + lambda * d;
  }

  // True pixel in view b of pixel `col_row` of view a.
  static std::optional<Eigen::Vector2d> TransferPixel(
      const SyntheticView& a,
      const SyntheticView& b,
      const Eigen::Vector2d& col_row) {
    const auto ground = GroundOfPixel(a.camera, a.eo, col_row);
    if (!ground) return std::nullopt;
    Eigen::Vector2d xy_mm;
    if (!b.camera.Project(b.eo.CameraFromMapping(*ground), &xy_mm)) {
      return std::nullopt;
    }
    return b.camera.PixelFromImage(xy_mm);
  }

  SyntheticView Render(const Camera& camera,
                       const ExteriorOrientation& eo,
                       double noise_sigma = 1.0,
                       uint64_t noise_seed = 1) const {
    cv::Mat map_x(camera.height_px, camera.width_px, CV_32F);
    cv::Mat map_y(camera.height_px, camera.width_px, CV_32F);
    for (int row = 0; row < camera.height_px; ++row) {
      for (int col = 0; col < camera.width_px; ++col) {
        const auto ground =
            GroundOfPixel(camera, eo, Eigen::Vector2d(col, row));
        float tx = -1e6f, ty = -1e6f;
        if (ground) {
          tx = static_cast<float>((ground->x() - x0_m_) / texel_m_);
          ty = static_cast<float>((y0_m_ - ground->y()) / texel_m_);
        }
        map_x.at<float>(row, col) = tx;
        map_y.at<float>(row, col) = ty;
      }
    }
    cv::Mat rendered;
    cv::remap(texture_,
              rendered,
              map_x,
              map_y,
              cv::INTER_LINEAR,
              cv::BORDER_CONSTANT,
              cv::Scalar(0));
    cv::Mat noise(rendered.size(), CV_32F);
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
    rendered += noise;
    SyntheticView view;
    view.camera = camera;
    view.eo = eo;
    rendered.convertTo(view.image, CV_8U);
    return view;
  }

 private:
  cv::Mat texture_;
  double texel_m_, x0_m_, y0_m_;
};

}  // namespace aat::testing

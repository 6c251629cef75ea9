// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Image renderer of the rendered simulator presets: a frame camera with the
// full photogrammetric model (core/camera.h, distortion included) looking at a
// DEM (simulation/terrain.h) draped with a georeferenced ground texture
// (simulation/texture.h).
//
// For every pixel (col, row) (centre of the top-left pixel at (0, 0)), and
// for each of its s x s sub-pixel samples when supersampling:
//   1. image coordinates x' = Camera::ImageFromPixel(col, row), mm;
//   2. the ray in the camera frame through x' with the distortion removed
//      (Camera::RayFromImage), rotated into the mapping frame by the EO's
//      mapping_from_camera R, from the projection centre X0;
//   3. its first intersection X with the terrain;
//   4. the texture at X, filtered for the pixel's ground footprint (the
//      larger of |dX/dcol| and |dX/drow|, times 2^lod_bias, divided by s).
// A ground point X therefore appears exactly where Camera::Project(
// eo.CameraFromMapping(X)) puts it: this is the "true camera model" the
// tests check rendered corners against.
//
// Speed: steps 2-3 are computed exactly (Camera::RayFromImage,
// Terrain::IntersectRay) only on a coarse grid of pixels every
// coarse_grid_step_px; every pixel then starts from the bilinear
// interpolation of its cell's nodes (undistorted image coordinates, ray
// length, ground position) and refines it exactly: fixed-point iterations of
// the distortion model to 1e-9 mm and Newton iterations of the intersection
// (Terrain::RefineRayIntersection) to 0.01 mm, falling back to the full march
// where Newton fails. Rows are rendered in parallel on num_threads threads.
// Output is deterministic (noise from a hash of the seed and the pixel) and
// independent of the thread count.

#include "core/camera.h"
#include "core/scene.h"
#include "simulation/terrain.h"
#include "simulation/texture.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace aat {

struct RenderOptions {
  // Standard deviation of additive Gaussian noise, grey levels; >= 0.
  double noise_sigma = 0.0;
  // JPEG quality in [1, 100] of an in-memory encode/decode round trip that
  // gives the returned image JPEG artefacts; 0: none. (To write a JPEG file,
  // leave this 0 and encode once with EncodeJpeg or cv::imwrite.)
  int jpeg_quality = 0;
  // s: s x s samples per pixel, averaged (box filter over the pixel);
  // [1, 8]. 1 relies on the texture pyramid alone.
  int supersampling = 1;
  // Added to log2 of the footprint when choosing the pyramid level, in
  // [-2, 2]. 0 is the classic trilinear choice: the sampled signal is
  // band-limited enough for unbiased sub-pixel positions (checkerboard
  // corners within 0.02 px even when edges run along pixel rows); negative
  // values sharpen but alias (at -0.5 axis-parallel edges are off by up to
  // 0.2 px), positive values blur.
  double lod_bias = 0.0;
  // Spacing of the exactly computed coarse grid, px; [1, 64].
  int coarse_grid_step_px = 8;
  // Output one grey channel even for a colour texture (BT.601 luma).
  bool grayscale = false;
  // Worker threads; 0: std::thread::hardware_concurrency().
  int num_threads = 0;
  // Seed of the noise.
  uint64_t seed = 1;
  // Grey value of pixels whose ray misses the terrain (upward rays).
  int background = 0;

  bool Check() const;
};

// What the renderer did (for the benchmark and the logs).
struct RenderSummary {
  int width_px = 0;
  int height_px = 0;
  int64_t num_samples = 0;           // rays cast (pixels x s^2)
  int64_t num_fallback_samples = 0;  // rays that needed the full march
  int64_t num_missed_samples = 0;    // rays that did not hit the terrain
  int num_threads = 0;
  double seconds = 0.0;  // wall-clock time of RenderImage
  double MegapixelsPerSecond() const {
    return seconds > 0.0 ? 1e-6 * width_px * height_px / seconds : 0.0;
  }
};

// Renders the image of `camera` (width_px x height_px) at exterior
// orientation `eo`. Returns CV_8UC1 for a grey texture or options.grayscale,
// else CV_8UC3 (BGR). Throws on invalid options or camera.
cv::Mat RenderImage(const Camera& camera,
                    const ExteriorOrientation& eo,
                    const Terrain& terrain,
                    const Texture& texture,
                    const RenderOptions& options = RenderOptions(),
                    RenderSummary* summary = nullptr);

// JPEG bytes of `image` at `quality` [1, 100] (what RenderOptions::
// jpeg_quality round-trips through).
std::vector<uint8_t> EncodeJpeg(const cv::Mat& image, int quality);

// Ground point (mapping frame, m) seen by pixel (col, row) of the camera:
// the exact ray-terrain intersection the renderer uses; nullopt when the ray
// misses the terrain.
std::optional<Eigen::Vector3d> GroundPointOfPixel(
    const Camera& camera,
    const ExteriorOrientation& eo,
    const Terrain& terrain,
    const Eigen::Vector2d& col_row);

}  // namespace aat

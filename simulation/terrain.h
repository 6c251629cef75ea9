// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Terrain model of the image renderer: a digital elevation model (DEM) on a
// regular grid in the mapping frame `m` (DESIGN.md section 2: X east, Y north,
// Z up, metres) with bilinear interpolation, and the intersection of a ray
// with it.
//
// Grid convention: node (i, j), i = 0..cols-1 (column, eastwards), j =
// 0..rows-1 (row, NORTHWARDS) lies at
//   X = origin.x + i * spacing,   Y = origin.y + j * spacing.
// Between nodes the height is the bilinear interpolant of the four
// surrounding nodes; outside the grid the border heights are continued
// (coordinates clamped to the grid), so every downward ray has an
// intersection. A tilted plane is reproduced exactly by the bilinear
// interpolant, which gives closed-form test cases.
//
// Ray-terrain intersection (IntersectRay): march along the ray from the
// height of the highest node down to the lowest with steps of a fraction of
// the grid spacing (horizontally), then refine the bracketed first sign
// change of f(t) = Z(t) - H(X(t), Y(t)) with the Illinois variant of regula
// falsi (Dowell & Jarratt 1971, BIT 11) to sub-millimetre accuracy.
// RefineRayIntersection is the fast path of the renderer: Newton's method on
// f(t) from a nearby start (a neighbouring pixel's solution).

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace aat {

// Controls of Terrain::IntersectRay.
struct RayIntersectionOptions {
  // March step as a fraction of the grid spacing, measured horizontally;
  // (0, 1]. Smaller steps only matter for grazing rays over rough terrain.
  double step_fraction = 0.25;
  // Vertical distance |Z(t) - H| below which the intersection is accepted,
  // m; > 0. 1e-5 m = 0.01 mm.
  double tolerance_m = 1e-5;
  // Maximal number of march steps before giving up; > 0.
  int max_steps = 1000000;

  bool Check() const;
};

class Terrain {
 public:
  // A flat terrain at height 0 covering a single cell.
  Terrain();
  // `heights_m` has rows * cols entries, row-major, row 0 at origin.y (the
  // southern edge), see the grid convention above. cols, rows >= 2,
  // spacing_m > 0.
  Terrain(const Eigen::Vector2d& origin_in_mapping,
          double spacing_m,
          int cols,
          int rows,
          std::vector<double> heights_m);

  // Bilinear height (m) at mapping-frame (x, y), m.
  double HeightAt(double x, double y) const;
  // Height and its gradient (dH/dX, dH/dY) (dimensionless) at (x, y); the
  // gradient is that of the bilinear patch (0 across a clamped border).
  double HeightAndGradientAt(double x,
                             double y,
                             Eigen::Vector2d* gradient) const;

  // First intersection of the ray X(t) = origin + t * direction, t > 0
  // (direction need not be unit; t is then in units of |direction|), with the
  // terrain. Returns t, or nullopt when the ray does not reach the terrain
  // (e.g. it points upwards from above all nodes).
  std::optional<double> IntersectRay(
      const Eigen::Vector3d& origin_in_mapping,
      const Eigen::Vector3d& direction_in_mapping,
      const RayIntersectionOptions& options = RayIntersectionOptions()) const;
  // The same, returning the ground point X(t) in the mapping frame, m.
  std::optional<Eigen::Vector3d> IntersectRayPoint(
      const Eigen::Vector3d& origin_in_mapping,
      const Eigen::Vector3d& direction_in_mapping,
      const RayIntersectionOptions& options = RayIntersectionOptions()) const;

  // Newton iterations on f(t) from *t (in/out), at most `max_iterations`.
  // Returns true when converged to |f| <= tolerance_m; false (leaving *t
  // unspecified) when the iteration diverges or the ray runs nearly parallel
  // to the terrain: the caller then falls back to IntersectRay. With a start
  // from a neighbouring pixel this converges in 1-3 iterations.
  bool RefineRayIntersection(const Eigen::Vector3d& origin_in_mapping,
                             const Eigen::Vector3d& direction_in_mapping,
                             double* t,
                             double tolerance_m = 1e-5,
                             int max_iterations = 8) const;

  const Eigen::Vector2d& origin_in_mapping() const { return origin_; }
  double spacing_m() const { return spacing_; }
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  // Height of node (i, j), m.
  double NodeHeight(int i, int j) const { return heights_[j * cols_ + i]; }
  double min_height_m() const { return min_height_; }
  double max_height_m() const { return max_height_; }
  double MeanHeight() const;

 private:
  Eigen::Vector2d origin_;
  double spacing_ = 1.0;
  int cols_ = 2;
  int rows_ = 2;
  std::vector<double> heights_;
  double min_height_ = 0.0;
  double max_height_ = 0.0;
};

// Generated smooth relief: a sum of `num_hills` random Gaussian hills and
// hollows plus two long-wave sinusoids, scaled to a peak-to-peak height of
// relief_m around mean_height_m. Deterministic for a given seed.
struct TerrainOptions {
  // South-west corner of the grid (node (0, 0)), mapping frame, m.
  Eigen::Vector2d min_corner_in_mapping = Eigen::Vector2d(-500.0, -500.0);
  // East-west and north-south extent, m; > spacing_m.
  Eigen::Vector2d size_m = Eigen::Vector2d(1000.0, 1000.0);
  // Grid spacing, m; > 0. 5-10 m suit the rendered presets.
  double spacing_m = 5.0;
  // Mean terrain height, m.
  double mean_height_m = 0.0;
  // Peak-to-peak relief, m; >= 0 (0: flat). "A few per cent of the flying
  // height" for the rendered presets.
  double relief_m = 20.0;
  // Number of Gaussian hills/hollows; >= 0.
  int num_hills = 24;
  // Range of the hills' standard deviations as a fraction of the smaller
  // extent; 0 < min <= max.
  double min_hill_sigma_fraction = 0.05;
  double max_hill_sigma_fraction = 0.25;
  uint64_t seed = 1;

  bool Check() const;
};

Terrain MakeTerrain(const TerrainOptions& options);

// A tilted plane H(x, y) = height_at_origin_m + slope.x (x - origin.x) +
// slope.y (y - origin.y) on a grid of the given extent (exact under bilinear
// interpolation, also outside the grid only up to the border clamp).
Terrain MakePlaneTerrain(const Eigen::Vector2d& min_corner_in_mapping,
                         const Eigen::Vector2d& size_m,
                         double spacing_m,
                         double height_at_origin_m,
                         const Eigen::Vector2d& slope);

// Loads a DEM from a single-channel image readable by OpenCV (16-bit PNG,
// 32-bit float TIFF, ...): height = height_offset_m + height_scale * value.
// The image's top-left pixel is the NORTH-west node at top_left_in_mapping;
// rows run southwards (the usual raster layout); spacing_m is the pixel size.
// Throws with the path in the message when the file cannot be read.
Terrain LoadTerrain(const std::string& path,
                    const Eigen::Vector2d& top_left_in_mapping,
                    double spacing_m,
                    double height_scale = 1.0,
                    double height_offset_m = 0.0);

}  // namespace aat

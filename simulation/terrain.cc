// SPDX-License-Identifier: BSD-3-Clause
#include "simulation/terrain.h"

#include "core/logging.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

namespace aat {

bool RayIntersectionOptions::Check() const {
  CHECK_OPTION_GT(step_fraction, 0.0);
  CHECK_OPTION_LE(step_fraction, 1.0);
  CHECK_OPTION_GT(tolerance_m, 0.0);
  CHECK_OPTION_GT(max_steps, 0);
  return true;
}

bool TerrainOptions::Check() const {
  CHECK_OPTION_GT(spacing_m, 0.0);
  CHECK_OPTION_GT(size_m.x(), spacing_m);
  CHECK_OPTION_GT(size_m.y(), spacing_m);
  CHECK_OPTION_GE(relief_m, 0.0);
  CHECK_OPTION_GE(num_hills, 0);
  CHECK_OPTION_GT(min_hill_sigma_fraction, 0.0);
  CHECK_OPTION_LE(min_hill_sigma_fraction, max_hill_sigma_fraction);
  return true;
}

Terrain::Terrain() : origin_(-1.0, -1.0), spacing_(2.0), heights_(4, 0.0) {}

Terrain::Terrain(const Eigen::Vector2d& origin_in_mapping,
                 double spacing_m,
                 int cols,
                 int rows,
                 std::vector<double> heights_m)
    : origin_(origin_in_mapping),
      spacing_(spacing_m),
      cols_(cols),
      rows_(rows),
      heights_(std::move(heights_m)) {
  THROW_CHECK_GE(cols, 2);
  THROW_CHECK_GE(rows, 2);
  THROW_CHECK_GT(spacing_m, 0.0);
  THROW_CHECK_EQ(heights_.size(), static_cast<size_t>(cols) * rows);
  const auto [lo, hi] = std::minmax_element(heights_.begin(), heights_.end());
  min_height_ = *lo;
  max_height_ = *hi;
  THROW_CHECK(std::isfinite(min_height_) && std::isfinite(max_height_));
}

double Terrain::MeanHeight() const {
  double sum = 0.0;
  for (double h : heights_) sum += h;
  return sum / static_cast<double>(heights_.size());
}

double Terrain::HeightAndGradientAt(double x,
                                    double y,
                                    Eigen::Vector2d* gradient) const {
  double gx = (x - origin_.x()) / spacing_;
  double gy = (y - origin_.y()) / spacing_;
  // Clamp to the grid: the border heights continue outside, with zero
  // gradient across the border.
  double scale_x = 1.0 / spacing_, scale_y = 1.0 / spacing_;
  if (gx < 0.0) {
    gx = 0.0;
    scale_x = 0.0;
  } else if (gx > cols_ - 1) {
    gx = cols_ - 1;
    scale_x = 0.0;
  }
  if (gy < 0.0) {
    gy = 0.0;
    scale_y = 0.0;
  } else if (gy > rows_ - 1) {
    gy = rows_ - 1;
    scale_y = 0.0;
  }
  int i = std::min(static_cast<int>(gx), cols_ - 2);
  int j = std::min(static_cast<int>(gy), rows_ - 2);
  const double fx = gx - i, fy = gy - j;
  const double* row0 = &heights_[static_cast<size_t>(j) * cols_ + i];
  const double* row1 = row0 + cols_;
  const double h00 = row0[0], h10 = row0[1], h01 = row1[0], h11 = row1[1];
  const double a = h00 + fx * (h10 - h00);
  const double b = h01 + fx * (h11 - h01);
  if (gradient != nullptr) {
    gradient->x() = scale_x * ((1.0 - fy) * (h10 - h00) + fy * (h11 - h01));
    gradient->y() = scale_y * (b - a);
  }
  return a + fy * (b - a);
}

double Terrain::HeightAt(double x, double y) const {
  return HeightAndGradientAt(x, y, nullptr);
}

bool Terrain::RefineRayIntersection(const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction,
                                    double* t,
                                    double tolerance_m,
                                    int max_iterations) const {
  double tt = *t;
  Eigen::Vector2d gradient;
  for (int iter = 0; iter < max_iterations; ++iter) {
    const Eigen::Vector3d p = origin + tt * direction;
    const double f = p.z() - HeightAndGradientAt(p.x(), p.y(), &gradient);
    if (std::abs(f) <= tolerance_m) {
      *t = tt;
      return tt > 0.0;
    }
    // f'(t) = dZ/dt - grad H . dXY/dt; must be clearly negative (ray going
    // down through the terrain) for a well-conditioned first intersection.
    const double derivative = direction.z() - gradient.x() * direction.x() -
                              gradient.y() * direction.y();
    if (!(derivative < -1e-3 * direction.norm())) return false;
    tt -= f / derivative;
  }
  return false;
}

std::optional<double> Terrain::IntersectRay(
    const Eigen::Vector3d& origin,
    const Eigen::Vector3d& direction,
    const RayIntersectionOptions& options) const {
  const double dz = direction.z();
  const double horizontal = direction.head<2>().norm();
  auto f = [&](double t) {
    const Eigen::Vector3d p = origin + t * direction;
    return p.z() - HeightAt(p.x(), p.y());
  };
  // Ray parameter range in which the ray is between the lowest and the
  // highest node height; outside it there is no sign change.
  double t_begin = 0.0;
  double t_end = std::numeric_limits<double>::infinity();
  if (dz < 0.0) {
    t_begin = std::max(0.0, (origin.z() - max_height_) / -dz);
    t_end = (origin.z() - min_height_) / -dz;
    if (t_end < 0.0) return std::nullopt;  // starts below all terrain
  } else if (origin.z() > max_height_) {
    return std::nullopt;  // above all terrain, going up or level
  } else if (horizontal == 0.0) {
    return std::nullopt;
  }
  double step = horizontal > 0.0 ? options.step_fraction * spacing_ / horizontal
                                 : std::numeric_limits<double>::infinity();
  // A level or rising ray from inside the height range: march at most
  // across the grid's diagonal plus the distance to it.
  if (!std::isfinite(t_end)) {
    const double extent =
        spacing_ * (cols_ + rows_) + (origin.head<2>() - origin_).norm();
    t_end = t_begin + extent / horizontal;
  }
  step = std::min(step, t_end - t_begin);
  if (!(step > 0.0)) step = 1e-9 + t_end - t_begin;
  double ta = t_begin;
  double fa = f(ta);
  if (fa <= 0.0) {
    // Starts on or below the surface (only possible for t_begin = 0).
    return fa > -options.tolerance_m ? std::optional<double>(ta) : std::nullopt;
  }
  for (int s = 0; s < options.max_steps; ++s) {
    const double tb = std::min(ta + step, t_end);
    const double fb = f(tb);
    if (fb <= 0.0) {
      // Illinois regula falsi on [ta, tb], fa > 0 >= fb.
      double lo = ta, flo = fa, hi = tb, fhi = fb;
      int side = 0;
      double t = hi, ft = fhi;
      for (int iter = 0; iter < 200; ++iter) {
        if (std::abs(ft) <= options.tolerance_m) break;
        t = (flo - fhi) != 0.0 ? (lo * fhi - hi * flo) / (fhi - flo)
                               : 0.5 * (lo + hi);
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        ft = f(t);
        if (ft > 0.0) {
          lo = t;
          flo = ft;
          if (side == -1) fhi *= 0.5;
          side = -1;
        } else {
          hi = t;
          fhi = ft;
          if (side == 1) flo *= 0.5;
          side = 1;
        }
        if (hi - lo <= 1e-12 * std::max(1.0, hi)) break;
      }
      return t;
    }
    if (tb >= t_end) break;
    ta = tb;
    fa = fb;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector3d> Terrain::IntersectRayPoint(
    const Eigen::Vector3d& origin,
    const Eigen::Vector3d& direction,
    const RayIntersectionOptions& options) const {
  const std::optional<double> t = IntersectRay(origin, direction, options);
  if (!t) return std::nullopt;
  return Eigen::Vector3d(origin + *t * direction);
}

Terrain MakeTerrain(const TerrainOptions& options) {
  THROW_CHECK(options.Check());
  const int cols =
      static_cast<int>(std::ceil(options.size_m.x() / options.spacing_m)) + 1;
  const int rows =
      static_cast<int>(std::ceil(options.size_m.y() / options.spacing_m)) + 1;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double extent = std::min(options.size_m.x(), options.size_m.y());
  struct Hill {
    Eigen::Vector2d center;
    double inv_two_sigma2;
    double amplitude;
  };
  std::vector<Hill> hills;
  for (int k = 0; k < options.num_hills; ++k) {
    Hill hill;
    hill.center = Eigen::Vector2d(uniform(rng) * options.size_m.x(),
                                  uniform(rng) * options.size_m.y());
    const double sigma =
        extent * (options.min_hill_sigma_fraction +
                  uniform(rng) * (options.max_hill_sigma_fraction -
                                  options.min_hill_sigma_fraction));
    hill.inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);
    hill.amplitude = 2.0 * uniform(rng) - 1.0;
    hills.push_back(hill);
  }
  // Two long waves (wavelength 0.7-1.5 extents) in random directions.
  Eigen::Vector2d wave_vector[2];
  double wave_phase[2];
  for (int k = 0; k < 2; ++k) {
    const double angle = 2.0 * M_PI * uniform(rng);
    const double wavelength = extent * (0.7 + 0.8 * uniform(rng));
    wave_vector[k] = 2.0 * M_PI / wavelength *
                     Eigen::Vector2d(std::cos(angle), std::sin(angle));
    wave_phase[k] = 2.0 * M_PI * uniform(rng);
  }
  std::vector<double> heights(static_cast<size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      const Eigen::Vector2d p(i * options.spacing_m, j * options.spacing_m);
      double h = 0.0;
      for (const Hill& hill : hills) {
        h += hill.amplitude *
             std::exp(-(p - hill.center).squaredNorm() * hill.inv_two_sigma2);
      }
      for (int k = 0; k < 2; ++k) {
        h += 0.5 * std::sin(wave_vector[k].dot(p) + wave_phase[k]);
      }
      heights[static_cast<size_t>(j) * cols + i] = h;
    }
  }
  const auto [lo, hi] = std::minmax_element(heights.begin(), heights.end());
  const double range = *hi - *lo;
  double mean = 0.0;
  for (double h : heights) mean += h;
  mean /= static_cast<double>(heights.size());
  const double scale = range > 0.0 ? options.relief_m / range : 0.0;
  for (double& h : heights) h = options.mean_height_m + scale * (h - mean);
  return Terrain(options.min_corner_in_mapping,
                 options.spacing_m,
                 cols,
                 rows,
                 std::move(heights));
}

Terrain MakePlaneTerrain(const Eigen::Vector2d& min_corner_in_mapping,
                         const Eigen::Vector2d& size_m,
                         double spacing_m,
                         double height_at_origin_m,
                         const Eigen::Vector2d& slope) {
  THROW_CHECK_GT(spacing_m, 0.0);
  const int cols = static_cast<int>(std::ceil(size_m.x() / spacing_m)) + 1;
  const int rows = static_cast<int>(std::ceil(size_m.y() / spacing_m)) + 1;
  std::vector<double> heights(static_cast<size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      const Eigen::Vector2d p =
          min_corner_in_mapping + spacing_m * Eigen::Vector2d(i, j);
      heights[static_cast<size_t>(j) * cols + i] =
          height_at_origin_m + slope.dot(p);
    }
  }
  return Terrain(
      min_corner_in_mapping, spacing_m, cols, rows, std::move(heights));
}

Terrain LoadTerrain(const std::string& path,
                    const Eigen::Vector2d& top_left_in_mapping,
                    double spacing_m,
                    double height_scale,
                    double height_offset_m) {
  const cv::Mat raster = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (raster.empty()) {
    throw std::runtime_error("Cannot read DEM raster: " + path);
  }
  if (raster.channels() != 1) {
    throw std::runtime_error("DEM raster must have one channel: " + path);
  }
  cv::Mat values;
  raster.convertTo(values, CV_64F, height_scale, height_offset_m);
  const int cols = values.cols, rows = values.rows;
  std::vector<double> heights(static_cast<size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j) {
    // Grid row j (northwards from the south edge) is raster row rows-1-j.
    const double* src = values.ptr<double>(rows - 1 - j);
    std::copy(src, src + cols, heights.begin() + static_cast<size_t>(j) * cols);
  }
  const Eigen::Vector2d origin(
      top_left_in_mapping.x(),
      top_left_in_mapping.y() - (rows - 1) * spacing_m);
  return Terrain(origin, spacing_m, cols, rows, std::move(heights));
}

}  // namespace aat

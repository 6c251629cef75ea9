// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Which triangulated tie points an image can see at all: the points on a grid
// of the mapping frame's XY with their height range, and the XY box of an
// image's format between the lowest and the highest point. The track
// completions (track_completion.h, area_matching.h) search each image with
// only the points inside its footprint, so their cost grows with the number
// of images times the points each sees, not with images times tracks.

#include "core/camera.h"
#include "matching/point_grid.h"
#include "matching/tracks.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <limits>
#include <vector>

namespace aat {

// The mean of track lengths (0 for none).
inline double MeanTrackLength(const std::vector<size_t>& lengths) {
  if (lengths.empty()) return 0.0;
  double sum = 0.0;
  for (size_t l : lengths) sum += static_cast<double>(l);
  return sum / static_cast<double>(lengths.size());
}

class TrackPoints {
 public:
  explicit TrackPoints(const std::vector<TriangulatedTrack>& points)
      : xy_(XyOf(points)),
        box_(Box(xy_)),
        // About 64 cells along the longer side.
        grid_(xy_, box_.sizes().maxCoeff() / 64.0) {
    for (const TriangulatedTrack& p : points) {
      z_min_ = std::min(z_min_, p.position_in_mapping.z());
      z_max_ = std::max(z_max_, p.position_in_mapping.z());
    }
  }

  // The points inside `b`, ascending.
  std::vector<int> Inside(const Eigen::AlignedBox2d& b) const {
    std::vector<int> out;
    grid_.ForEachInBox(b.min(), b.max(), [&](int t) {
      if (b.contains(xy_[t])) out.push_back(t);
    });
    std::sort(out.begin(), out.end());
    return out;
  }

  // The XY box of what the image's format sees between the lowest and the
  // highest point: its corner rays cut with both heights. An image whose
  // corner rays do not all reach down to the points (oblique, or below them)
  // gets the box of every point.
  Eigen::AlignedBox2d FootprintOf(const TriangulationInput& input) const {
    const Camera& camera = *input.camera;
    const Eigen::Vector3d& c = input.eo.center_in_mapping;
    Eigen::AlignedBox2d box;
    const double w = camera.width_px - 1.0, h = camera.height_px - 1.0;
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0),
                                          Eigen::Vector2d(w, 0),
                                          Eigen::Vector2d(0, h),
                                          Eigen::Vector2d(w, h)}) {
      const Eigen::Vector3d d = RayInMapping(input, corner);
      for (double z : {z_min_, z_max_}) {
        const double lambda = (z - c.z()) / d.z();
        if (!(d.z() < 0.0) || !(lambda > 0.0)) return box_;
        box.extend((c + lambda * d).head<2>());
      }
    }
    return box;
  }

  // The points an image can see: Inside(FootprintOf(input)).
  std::vector<int> SeenBy(const TriangulationInput& input) const {
    return Inside(FootprintOf(input));
  }

 private:
  static std::vector<Eigen::Vector2d> XyOf(
      const std::vector<TriangulatedTrack>& points) {
    std::vector<Eigen::Vector2d> xy;
    xy.reserve(points.size());
    for (const TriangulatedTrack& p : points) {
      xy.push_back(p.position_in_mapping.head<2>());
    }
    return xy;
  }
  static Eigen::AlignedBox2d Box(const std::vector<Eigen::Vector2d>& xy) {
    Eigen::AlignedBox2d b;
    for (const Eigen::Vector2d& p : xy) b.extend(p);
    return b;
  }

  const std::vector<Eigen::Vector2d> xy_;
  const Eigen::AlignedBox2d box_;
  const PointGrid grid_;
  double z_min_ = std::numeric_limits<double>::infinity();
  double z_max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <vector>

namespace aat {

// 2D points bucketed on a square grid of cell size `cell` (at most 512 x 512
// cells over their bounding box; compressed rows: the indices of cell c are
// indices_[starts_[c] .. starts_[c + 1])). The guided search finds the
// keypoints near an epipolar segment with it, the track completion those
// near a projection and the track points inside a footprint.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector2d>& points, double cell) {
    if (points.empty()) return;
    lo_ = hi_ = points[0];
    for (const Eigen::Vector2d& p : points) {
      lo_ = lo_.cwiseMin(p);
      hi_ = hi_.cwiseMax(p);
    }
    // At most 512 x 512 cells (the grid only has to be finer than a query).
    cell_ = std::max(cell, (hi_ - lo_).maxCoeff() / 512.0);
    if (!(cell_ > 0.0)) cell_ = 1.0;
    cols_ = static_cast<int>((hi_.x() - lo_.x()) / cell_) + 1;
    rows_ = static_cast<int>((hi_.y() - lo_.y()) / cell_) + 1;
    std::vector<int> cell_of(points.size());
    starts_.assign(static_cast<size_t>(cols_) * rows_ + 1, 0);
    for (size_t i = 0; i < points.size(); ++i) {
      cell_of[i] = Col(points[i].x()) + cols_ * Row(points[i].y());
      ++starts_[cell_of[i] + 1];
    }
    for (size_t c = 1; c < starts_.size(); ++c) starts_[c] += starts_[c - 1];
    indices_.resize(points.size());
    std::vector<int> fill(starts_.begin(), starts_.end() - 1);
    for (size_t i = 0; i < points.size(); ++i) {
      indices_[fill[cell_of[i]]++] = static_cast<int>(i);
    }
  }

  // Calls fn(index) for every point in the cells that overlap [lo, hi]
  // (a superset of the points inside it).
  template <typename Fn>
  void ForEachInBox(const Eigen::Vector2d& lo,
                    const Eigen::Vector2d& hi,
                    Fn&& fn) const {
    if (indices_.empty() || hi.x() < lo_.x() || hi.y() < lo_.y() ||
        lo.x() > hi_.x() || lo.y() > hi_.y()) {
      return;
    }
    const int c0 = Col(lo.x()), c1 = Col(hi.x());
    const int r0 = Row(lo.y()), r1 = Row(hi.y());
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) {
        const int cell = c + cols_ * r;
        for (int k = starts_[cell]; k < starts_[cell + 1]; ++k) fn(indices_[k]);
      }
    }
  }

 private:
  int Col(double x) const {
    return std::clamp(static_cast<int>((x - lo_.x()) / cell_), 0, cols_ - 1);
  }
  int Row(double y) const {
    return std::clamp(static_cast<int>((y - lo_.y()) / cell_), 0, rows_ - 1);
  }

  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero(), hi_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0;
  int cols_ = 0, rows_ = 0;
  std::vector<int> starts_;
  std::vector<int> indices_;
};

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "matching/track_completion.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/logging.h"

namespace aat {
namespace {

using Descriptor = Eigen::Matrix<float, 128, 1>;

Descriptor RowAsFloat(const cv::Mat& descriptors, int row) {
  Descriptor d;
  const uint8_t* p = descriptors.ptr<uint8_t>(row);
  for (int c = 0; c < 128; ++c) d[c] = static_cast<float>(p[c]);
  return d;
}

double MeanLength(const std::vector<size_t>& lengths) {
  if (lengths.empty()) return 0.0;
  double sum = 0.0;
  for (size_t l : lengths) sum += static_cast<double>(l);
  return sum / static_cast<double>(lengths.size());
}

// Keypoints of one image on a grid of square cells.
class KeypointGrid {
 public:
  KeypointGrid(const std::vector<Keypoint>& keypoints, double cell_px)
      : cell_(cell_px) {
    for (uint32_t i = 0; i < keypoints.size(); ++i) {
      cells_[Key(keypoints[i].x_px, keypoints[i].y_px)].push_back(i);
    }
  }
  // Keypoints within `radius` (<= the cell size) of (x, y).
  template <typename F>
  void ForEachNear(const std::vector<Keypoint>& keypoints, double x, double y,
                   double radius, F&& f) const {
    const int64_t cx = static_cast<int64_t>(std::floor(x / cell_));
    const int64_t cy = static_cast<int64_t>(std::floor(y / cell_));
    const double r2 = radius * radius;
    for (int64_t dy = -1; dy <= 1; ++dy) {
      for (int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = cells_.find(Pack(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (uint32_t i : it->second) {
          const double ex = keypoints[i].x_px - x, ey = keypoints[i].y_px - y;
          if (ex * ex + ey * ey <= r2) f(i);
        }
      }
    }
  }

 private:
  static int64_t Pack(int64_t cx, int64_t cy) {
    return (cx << 32) ^ (cy & 0xffffffff);
  }
  int64_t Key(double x, double y) const {
    return Pack(static_cast<int64_t>(std::floor(x / cell_)),
                static_cast<int64_t>(std::floor(y / cell_)));
  }
  double cell_;
  std::unordered_map<int64_t, std::vector<uint32_t>> cells_;
};

// The track points on a grid of the mapping frame's XY, with their height
// range: which points an image can see at all.
class PointGrid {
 public:
  explicit PointGrid(const std::vector<TriangulatedTrack>& points)
      : points_(points) {
    for (const TriangulatedTrack& p : points) {
      box_.extend(p.position_in_mapping.head<2>());
      z_min_ = std::min(z_min_, p.position_in_mapping.z());
      z_max_ = std::max(z_max_, p.position_in_mapping.z());
    }
    // About 64 cells along the longer side.
    cell_ = std::max(box_.sizes().maxCoeff() / 64.0, 1e-6);
    for (int t = 0; t < static_cast<int>(points.size()); ++t) {
      cells_[Key(points[t].position_in_mapping.head<2>())].push_back(t);
    }
  }
  double z_min() const { return z_min_; }
  double z_max() const { return z_max_; }
  const Eigen::AlignedBox2d& box() const { return box_; }
  // The points inside `box` (the whole box: every point).
  std::vector<int> Near(const Eigen::AlignedBox2d& box) const {
    std::vector<int> out;
    const Eigen::AlignedBox2d b = box.intersection(box_);
    if (b.isEmpty()) return out;
    const int64_t x0 = Cell(b.min().x()), x1 = Cell(b.max().x());
    const int64_t y0 = Cell(b.min().y()), y1 = Cell(b.max().y());
    for (int64_t cx = x0; cx <= x1; ++cx) {
      for (int64_t cy = y0; cy <= y1; ++cy) {
        const auto it = cells_.find(Pack(cx, cy));
        if (it == cells_.end()) continue;
        for (int t : it->second) {
          if (b.contains(points_[t].position_in_mapping.head<2>()))
            out.push_back(t);
        }
      }
    }
    return out;
  }

 private:
  static int64_t Pack(int64_t cx, int64_t cy) {
    return (cx << 32) ^ (cy & 0xffffffff);
  }
  int64_t Cell(double v) const {
    return static_cast<int64_t>(std::floor(v / cell_));
  }
  int64_t Key(const Eigen::Vector2d& xy) const {
    return Pack(Cell(xy.x()), Cell(xy.y()));
  }
  const std::vector<TriangulatedTrack>& points_;
  Eigen::AlignedBox2d box_;
  double z_min_ = std::numeric_limits<double>::infinity();
  double z_max_ = -std::numeric_limits<double>::infinity();
  double cell_ = 1.0;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

// The XY box of what the image's format sees between the lowest and the
// highest point: its corner rays cut with both heights. An image whose
// corner rays do not all reach down to the points (oblique, or below them)
// gets the box of every point.
Eigen::AlignedBox2d FootprintBox(const TriangulationInput& input,
                                 const PointGrid& grid) {
  const Camera& camera = *input.camera;
  const Eigen::Vector3d& c = input.eo.center_in_mapping;
  Eigen::AlignedBox2d box;
  const double w = camera.width_px - 1.0, h = camera.height_px - 1.0;
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(0, h),
        Eigen::Vector2d(w, h)}) {
    const Eigen::Vector3d d =
        input.eo.mapping_from_camera *
        camera.RayFromImage(camera.ImageFromPixel(corner));
    for (double z : {grid.z_min(), grid.z_max()}) {
      const double lambda = (z - c.z()) / d.z();
      if (!(d.z() < 0.0) || !(lambda > 0.0)) return grid.box();
      box.extend((c + lambda * d).head<2>());
    }
  }
  return box;
}

}  // namespace

bool TrackCompletionOptions::Check() const {
  CHECK_OPTION_GT(min_search_radius_px, 0.0);
  CHECK_OPTION_GE(max_search_radius_px, min_search_radius_px);
  CHECK_OPTION_GE(residual_factor, 0.0);
  CHECK_OPTION_GT(max_descriptor_angle_rad, 0.0);
  CHECK_OPTION_LE(max_descriptor_angle_rad, 3.14159265358979);
  CHECK_OPTION_GT(max_ratio, 0.0);
  CHECK_OPTION_LE(max_ratio, 1.0);
  CHECK_OPTION_GE(min_triangulated_share, 0.0);
  CHECK_OPTION_LE(min_triangulated_share, 1.0);
  return true;
}

std::string TrackCompletionReport::BriefReport() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << "completion: " << num_added << " observations added to "
      << num_extended_tracks << " of " << num_tracks << " tracks ("
      << num_searches << " projections searched), " << num_merged
      << " tracks merged; mean track length " << mean_length_before << " -> "
      << mean_length_after;
  return out.str();
}

std::vector<FeatureTrack> CompleteTracks(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const DescriptorSource& descriptors, const TrackCompletionOptions& options,
    TrackCompletionReport* report) {
  THROW_CHECK(options.Check());
  TrackCompletionReport local;
  if (report == nullptr) report = &local;
  *report = TrackCompletionReport();
  const int n = static_cast<int>(points.size());
  report->num_tracks = n;
  std::vector<FeatureTrack> tracks;
  std::vector<size_t> lengths_before;
  tracks.reserve(points.size());
  for (const TriangulatedTrack& p : points) {
    tracks.push_back(p.track);
    lengths_before.push_back(p.track.elements.size());
  }
  report->mean_length_before = MeanLength(lengths_before);
  report->mean_length_after = report->mean_length_before;
  if (!options.enabled || n == 0) return tracks;

  // Which tracks each image observes, with which keypoint.
  std::map<ImageId, std::unordered_map<int, uint32_t>> observed;
  for (int t = 0; t < n; ++t) {
    for (const TrackElement& e : tracks[t].elements) {
      observed[e.image_id][t] = e.point2d_index;
    }
  }
  // The track descriptors: the unit mean of the observations' (unit-norm)
  // descriptors, accumulated image by image.
  std::vector<Descriptor> mean(points.size(), Descriptor::Zero());
  for (const auto& [image_id, obs] : observed) {
    const cv::Mat d = descriptors(image_id);
    if (d.empty()) continue;
    THROW_CHECK_EQ(d.cols, 128);
    for (const auto& [t, k] : obs) {
      if (static_cast<int>(k) >= d.rows) continue;
      mean[t] += RowAsFloat(d, static_cast<int>(k)).normalized();
    }
  }
  for (Descriptor& m : mean) {
    if (m.squaredNorm() > 0.0f) m.normalize();
  }
  const PointGrid grid_of_points(points);

  const double max_l2_best =
      2.0 * std::sin(0.5 * options.max_descriptor_angle_rad);
  struct Claim {
    int track = -1;
    float distance = 0.0f;
  };
  std::vector<std::vector<TrackElement>> added(points.size());
  std::vector<std::pair<int, int>> merges;
  for (const auto& [image_id, input] : images) {
    if (input.keypoints == nullptr || input.keypoints->empty() ||
        input.camera == nullptr) {
      continue;
    }
    const std::vector<int> candidates =
        grid_of_points.Near(FootprintBox(input, grid_of_points));
    const std::vector<Keypoint>& keypoints = *input.keypoints;
    const cv::Mat d = descriptors(image_id);
    if (d.rows != static_cast<int>(keypoints.size())) continue;
    const std::unordered_map<int, uint32_t> none;
    const auto own_it = observed.find(image_id);
    const std::unordered_map<int, uint32_t>& own =
        own_it == observed.end() ? none : own_it->second;
    std::unordered_map<uint32_t, int> owner;
    for (const auto& [t, k] : own) owner[k] = t;
    const KeypointGrid grid(keypoints, options.max_search_radius_px);
    std::unordered_map<uint32_t, Claim> claims;
    const Camera& camera = *input.camera;
    for (int t : candidates) {
      if (own.count(t) > 0) continue;
      Eigen::Vector2d xy_mm;
      if (!camera.Project(
              input.eo.CameraFromMapping(points[t].position_in_mapping),
              &xy_mm) ||
          !camera.IsInsideFormat(xy_mm)) {
        continue;
      }
      ++report->num_searches;
      const Eigen::Vector2d pixel = camera.PixelFromImage(xy_mm);
      const double radius = std::clamp(
          options.residual_factor * points[t].RmsErrorPx(),
          options.min_search_radius_px, options.max_search_radius_px);
      float best = std::numeric_limits<float>::infinity();
      float second = best;
      int best_k = -1;
      grid.ForEachNear(
          keypoints, pixel.x(), pixel.y(), radius, [&](uint32_t k) {
            const float dist =
                (RowAsFloat(d, static_cast<int>(k)).normalized() - mean[t])
                    .norm();
            if (dist < best) {
              second = best;
              best = dist;
              best_k = static_cast<int>(k);
            } else if (dist < second) {
              second = dist;
            }
          });
      if (best_k < 0 || best > max_l2_best) continue;
      if (std::isfinite(second) && best > options.max_ratio * second) {
        continue;
      }
      const uint32_t k = static_cast<uint32_t>(best_k);
      const auto o = owner.find(k);
      if (o != owner.end()) {
        if (options.merge_tracks) merges.emplace_back(t, o->second);
        continue;
      }
      auto [it, inserted] = claims.try_emplace(k, Claim{t, best});
      if (!inserted && best < it->second.distance) it->second = {t, best};
    }
    for (const auto& [k, claim] : claims) {
      added[claim.track].push_back({image_id, k});
      ++report->num_added;
    }
  }

  // Extend, then merge where the merged track sees each image once.
  std::vector<std::set<ImageId>> seen(points.size());
  for (int t = 0; t < n; ++t) {
    for (const TrackElement& e : added[t]) tracks[t].elements.push_back(e);
    for (const TrackElement& e : tracks[t].elements) seen[t].insert(e.image_id);
  }
  std::vector<int> parent(points.size());
  for (int t = 0; t < n; ++t) parent[t] = t;
  const auto find = [&parent](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [a, b] : merges) {
    const int ra = find(a), rb = find(b);
    if (ra == rb) continue;
    bool disjoint = true;
    for (ImageId id : seen[rb]) {
      if (seen[ra].count(id) > 0) {
        disjoint = false;
        break;
      }
    }
    if (!disjoint) continue;
    parent[rb] = ra;
    seen[ra].insert(seen[rb].begin(), seen[rb].end());
    ++report->num_merged;
  }
  std::map<int, FeatureTrack> merged;
  for (int t = 0; t < n; ++t) {
    std::vector<TrackElement>& into = merged[find(t)].elements;
    into.insert(into.end(), tracks[t].elements.begin(),
                tracks[t].elements.end());
  }
  std::vector<FeatureTrack> out;
  std::vector<size_t> lengths_after;
  out.reserve(merged.size());
  for (auto& [root, track] : merged) {
    std::sort(track.elements.begin(), track.elements.end());
    if (track.elements.size() > lengths_before[root])
      ++report->num_extended_tracks;
    lengths_after.push_back(track.elements.size());
    out.push_back(std::move(track));
  }
  report->mean_length_after = MeanLength(lengths_after);
  return out;
}

}  // namespace aat

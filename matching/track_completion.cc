// SPDX-License-Identifier: BSD-3-Clause
#include "matching/track_completion.h"

#include "core/logging.h"
#include "matching/point_grid.h"
#include "matching/track_footprint.h"
#include "matching/union_find.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>

namespace aat {
namespace {

using Descriptor = Eigen::Matrix<float, 128, 1>;

Descriptor RowAsFloat(const cv::Mat& descriptors, int row) {
  Descriptor d;
  const uint8_t* p = descriptors.ptr<uint8_t>(row);
  for (int c = 0; c < 128; ++c) d[c] = static_cast<float>(p[c]);
  return d;
}

// Per image, the tracks it observes and with which keypoint.
using Observed = std::map<ImageId, std::unordered_map<int, uint32_t>>;

// The track descriptors: the unit mean of the observations' (unit-norm)
// descriptors, accumulated image by image; zero for a track without any.
std::vector<Descriptor> TrackDescriptors(const Observed& observed,
                                         size_t num_tracks,
                                         const DescriptorSource& descriptors) {
  std::vector<Descriptor> mean(num_tracks, Descriptor::Zero());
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
  return mean;
}

// What the searches found: new observations per track, and pairs of tracks
// (searched, owner) whose best keypoint another track already holds.
struct Completion {
  std::vector<std::vector<TrackElement>> added;
  std::vector<std::pair<int, int>> merges;
};

// The searches in one image: every candidate track it does not observe,
// projected, against the keypoints within its search radius by descriptor
// distance to the track's descriptor `mean` (the best within
// max_descriptor_angle_rad and Lowe's ratio); a keypoint claimed by several
// tracks goes to the nearest.
void SearchImage(ImageId image_id,
                 const TriangulationInput& input,
                 const cv::Mat& d,
                 const std::vector<TriangulatedTrack>& points,
                 const std::vector<int>& candidates,
                 const std::unordered_map<int, uint32_t>& own,
                 const std::vector<Descriptor>& mean,
                 const TrackCompletionOptions& options,
                 Completion* completion,
                 TrackCompletionReport* report) {
  struct Claim {
    int track = -1;
    float distance = 0.0f;
  };
  const double max_l2_best =
      2.0 * std::sin(0.5 * options.max_descriptor_angle_rad);
  const std::vector<Keypoint>& keypoints = *input.keypoints;
  std::unordered_map<uint32_t, int> owner;
  for (const auto& [t, k] : own) owner[k] = t;
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(keypoints.size());
  for (const Keypoint& kp : keypoints) pixels.push_back(kp.Pixel());
  const PointGrid grid(pixels, options.max_search_radius_px);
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
    const double radius =
        std::clamp(options.residual_factor * points[t].RmsErrorPx(),
                   options.min_search_radius_px,
                   options.max_search_radius_px);
    float best = std::numeric_limits<float>::infinity();
    float second = best;
    int best_k = -1;
    const Eigen::Vector2d reach = Eigen::Vector2d::Constant(radius);
    grid.ForEachInBox(pixel - reach, pixel + reach, [&](int k) {
      if ((pixels[k] - pixel).squaredNorm() > radius * radius) return;
      const float dist = (RowAsFloat(d, k).normalized() - mean[t]).norm();
      if (dist < best) {
        second = best;
        best = dist;
        best_k = k;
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
      if (options.merge_tracks) completion->merges.emplace_back(t, o->second);
      continue;
    }
    auto [it, inserted] = claims.try_emplace(k, Claim{t, best});
    if (!inserted && best < it->second.distance) it->second = {t, best};
  }
  for (const auto& [k, claim] : claims) {
    completion->added[claim.track].push_back({image_id, k});
    ++report->num_added;
  }
}

// The tracks extended by the completion's observations, then merged in the
// order of completion.merges where the merged track sees each image once;
// in the order of their first track, elements sorted.
std::vector<FeatureTrack> ExtendAndMerge(
    std::vector<FeatureTrack> tracks,
    const Completion& completion,
    const std::vector<size_t>& lengths_before,
    TrackCompletionReport* report) {
  const int n = static_cast<int>(tracks.size());
  std::vector<std::set<ImageId>> seen(tracks.size());
  for (int t = 0; t < n; ++t) {
    for (const TrackElement& e : completion.added[t])
      tracks[t].elements.push_back(e);
    for (const TrackElement& e : tracks[t].elements) seen[t].insert(e.image_id);
  }
  UnionFind sets(n);
  for (const auto& [a, b] : completion.merges) {
    const int ra = sets.Find(a), rb = sets.Find(b);
    if (ra == rb) continue;
    bool disjoint = true;
    for (ImageId id : seen[rb]) {
      if (seen[ra].count(id) > 0) {
        disjoint = false;
        break;
      }
    }
    if (!disjoint) continue;
    sets.parent()[rb] = ra;
    seen[ra].insert(seen[rb].begin(), seen[rb].end());
    ++report->num_merged;
  }
  std::map<int, FeatureTrack> merged;
  for (int t = 0; t < n; ++t) {
    std::vector<TrackElement>& into = merged[sets.Find(t)].elements;
    into.insert(
        into.end(), tracks[t].elements.begin(), tracks[t].elements.end());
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
  report->mean_length_after = MeanTrackLength(lengths_after);
  return out;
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
  return area.Check();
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
    const DescriptorSource& descriptors,
    const TrackCompletionOptions& options,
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
  report->mean_length_before = MeanTrackLength(lengths_before);
  report->mean_length_after = report->mean_length_before;
  if (!options.enabled || n == 0) return tracks;

  Observed observed;
  for (int t = 0; t < n; ++t) {
    for (const TrackElement& e : tracks[t].elements) {
      observed[e.image_id][t] = e.point2d_index;
    }
  }
  const std::vector<Descriptor> mean =
      TrackDescriptors(observed, points.size(), descriptors);
  const TrackPoints track_points(points);
  Completion completion;
  completion.added.resize(points.size());
  for (const auto& [image_id, input] : images) {
    if (input.keypoints == nullptr || input.keypoints->empty() ||
        input.camera == nullptr) {
      continue;
    }
    const std::vector<int> candidates = track_points.SeenBy(input);
    const cv::Mat d = descriptors(image_id);
    if (d.rows != static_cast<int>(input.keypoints->size())) continue;
    const std::unordered_map<int, uint32_t> none;
    const auto own_it = observed.find(image_id);
    SearchImage(image_id,
                input,
                d,
                points,
                candidates,
                own_it == observed.end() ? none : own_it->second,
                mean,
                options,
                &completion,
                report);
  }
  return ExtendAndMerge(std::move(tracks), completion, lengths_before, report);
}

}  // namespace aat

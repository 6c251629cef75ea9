// SPDX-License-Identifier: BSD-3-Clause
#include "matching/tracks.h"

#include "core/logging.h"
#include "core/units.h"
#include "matching/union_find.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace aat {

bool TrackBuildingOptions::Check() const {
  CHECK_OPTION_GE(min_track_length, 2);
  return true;
}

bool TriangulationOptions::Check() const {
  CHECK_OPTION_GT(max_reprojection_error_px, 0.0);
  CHECK_OPTION_GE(min_intersection_angle_deg, 0.0);
  CHECK_OPTION_LT(min_intersection_angle_deg, 90.0);
  return true;
}

std::string TrackBuildingReport::BriefReport() const {
  std::ostringstream out;
  out << "tracks: " << num_tracks << " from " << num_matches
      << " matches; refused links " << num_refused_links
      << ", conflicting tracks dropped " << num_conflicting_tracks << ", short "
      << num_short_tracks;
  return out.str();
}

std::string TriangulationReport::BriefReport() const {
  std::ostringstream out;
  out << "triangulated " << num_triangulated << " of " << num_tracks
      << " tracks; observations removed " << num_removed_observations
      << "; rejected: reprojection " << num_rejected_reprojection << ", angle "
      << num_rejected_angle << ", behind/degenerate " << num_rejected_behind;
  if (num_missing_image > 0) {
    out << "; observations of unknown images " << num_missing_image;
  }
  return out.str();
}

double TriangulatedTrack::RmsErrorPx() const {
  if (reprojection_errors_px.empty()) return 0.0;
  double sum = 0.0;
  for (double e : reprojection_errors_px) sum += e * e;
  return std::sqrt(sum / reprojection_errors_px.size());
}

std::vector<FeatureTrack> BuildTracks(const std::vector<PairMatches>& pairs,
                                      const TrackBuildingOptions& options,
                                      TrackBuildingReport* report) {
  THROW_CHECK(options.Check());
  TrackBuildingReport local;
  if (report == nullptr) report = &local;
  *report = TrackBuildingReport();

  // Fixed order of the links (see header).
  std::vector<const PairMatches*> ordered;
  for (const PairMatches& p : pairs) ordered.push_back(&p);
  std::stable_sort(ordered.begin(),
                   ordered.end(),
                   [](const PairMatches* a, const PairMatches* b) {
                     const auto ka = std::minmax(a->image_id1, a->image_id2);
                     const auto kb = std::minmax(b->image_id1, b->image_id2);
                     return ka < kb;
                   });

  std::map<TrackElement, int> node_of;
  std::vector<TrackElement> element_of;
  UnionFind sets;
  // SPLIT: the images of each root's set, sorted.
  std::vector<std::vector<ImageId>> images_of;
  auto node = [&](ImageId image_id, uint32_t index) {
    const TrackElement element{image_id, index};
    auto it = node_of.find(element);
    if (it != node_of.end()) return it->second;
    const int id = sets.Add();
    node_of.emplace(element, id);
    element_of.push_back(element);
    images_of.push_back({image_id});
    return id;
  };

  for (const PairMatches* p : ordered) {
    for (const FeatureMatch& m : p->matches) {
      ++report->num_matches;
      const int a = sets.Find(node(p->image_id1, m.index1));
      const int b = sets.Find(node(p->image_id2, m.index2));
      if (a == b) continue;
      if (options.conflict_policy == TrackConflictPolicy::SPLIT) {
        std::vector<ImageId>& ia = images_of[a];
        std::vector<ImageId>& ib = images_of[b];
        std::vector<ImageId> merged;
        merged.reserve(ia.size() + ib.size());
        std::merge(ia.begin(),
                   ia.end(),
                   ib.begin(),
                   ib.end(),
                   std::back_inserter(merged));
        if (std::adjacent_find(merged.begin(), merged.end()) != merged.end()) {
          ++report->num_refused_links;
          continue;
        }
        sets.parent()[b] = a;
        ia.swap(merged);
        std::vector<ImageId>().swap(ib);
      } else {
        sets.parent()[b] = a;
      }
    }
  }

  std::unordered_map<int, FeatureTrack> components;
  for (int i = 0; i < static_cast<int>(sets.size()); ++i) {
    components[sets.Find(i)].elements.push_back(element_of[i]);
  }
  std::vector<FeatureTrack> tracks;
  for (auto& [root, track] : components) {
    std::sort(track.elements.begin(), track.elements.end());
    if (static_cast<int>(track.elements.size()) < options.min_track_length) {
      ++report->num_short_tracks;
      continue;
    }
    bool conflict = false;
    for (size_t i = 1; i < track.elements.size(); ++i) {
      conflict = conflict ||
                 track.elements[i].image_id == track.elements[i - 1].image_id;
    }
    if (conflict) {
      ++report->num_conflicting_tracks;
      continue;
    }
    tracks.push_back(std::move(track));
  }
  std::sort(tracks.begin(),
            tracks.end(),
            [](const FeatureTrack& a, const FeatureTrack& b) {
              return a.elements.front() < b.elements.front();
            });
  report->num_tracks = static_cast<int>(tracks.size());
  return tracks;
}

bool IntersectRays(const std::vector<Eigen::Vector3d>& centers,
                   const std::vector<Eigen::Vector3d>& directions,
                   Eigen::Vector3d* point) {
  THROW_CHECK_EQ(centers.size(), directions.size());
  if (centers.size() < 2) return false;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < centers.size(); ++i) {
    const Eigen::Matrix3d p =
        Eigen::Matrix3d::Identity() - directions[i] * directions[i].transpose();
    a += p;
    b += p * centers[i];
  }
  // Near-parallel rays make A rank 2: refuse instead of returning a point
  // somewhere along the rays.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  if (eig.eigenvalues()(0) < 1e-10 * eig.eigenvalues()(2)) return false;
  *point = a.ldlt().solve(b);
  return point->allFinite();
}

Eigen::Vector3d RayInMapping(const TriangulationInput& input,
                             const Eigen::Vector2d& pixel) {
  return (input.eo.mapping_from_camera *
          input.camera->RayFromImage(input.camera->ImageFromPixel(pixel)))
      .normalized();
}

std::optional<Eigen::Vector2d> PixelInImage(const TriangulationInput& input,
                                            const Eigen::Vector3d& x) {
  Eigen::Vector2d xy_mm;
  if (!input.camera->Project(input.eo.CameraFromMapping(x), &xy_mm)) {
    return std::nullopt;
  }
  return input.camera->PixelFromImage(xy_mm);
}

std::vector<TriangulatedTrack> TriangulateTracks(
    const std::vector<FeatureTrack>& tracks,
    const std::map<ImageId, TriangulationInput>& images,
    const TriangulationOptions& options,
    TriangulationReport* report) {
  THROW_CHECK(options.Check());
  TriangulationReport local;
  if (report == nullptr) report = &local;
  *report = TriangulationReport();
  report->num_tracks = static_cast<int>(tracks.size());
  const double min_angle_rad = options.min_intersection_angle_deg * kPi / 180.0;

  std::vector<TriangulatedTrack> out;
  for (const FeatureTrack& track : tracks) {
    // Rays of the observations.
    std::vector<TrackElement> elements;
    std::vector<const TriangulationInput*> inputs;
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> centers, directions;
    for (const TrackElement& e : track.elements) {
      const auto it = images.find(e.image_id);
      if (it == images.end() || it->second.keypoints == nullptr ||
          e.point2d_index >= it->second.keypoints->size()) {
        ++report->num_missing_image;
        continue;
      }
      const TriangulationInput& in = it->second;
      const Eigen::Vector2d pixel = (*in.keypoints)[e.point2d_index].Pixel();
      elements.push_back(e);
      inputs.push_back(&in);
      pixels.push_back(pixel);
      centers.push_back(in.eo.center_in_mapping);
      directions.push_back(RayInMapping(in, pixel));
    }
    TriangulatedTrack result;
    bool ok = false;
    bool lost_to_reprojection = false;
    while (elements.size() >= 2) {
      Eigen::Vector3d x;
      if (!IntersectRays(centers, directions, &x)) break;
      // Reprojection errors; a point behind a camera is fatal.
      std::vector<double> errors(elements.size());
      bool behind = false;
      for (size_t i = 0; i < elements.size(); ++i) {
        const auto pixel = PixelInImage(*inputs[i], x);
        if (!pixel) {
          behind = true;
          break;
        }
        errors[i] = (*pixel - pixels[i]).norm();
      }
      if (behind) break;
      const size_t worst =
          std::max_element(errors.begin(), errors.end()) - errors.begin();
      if (errors[worst] > options.max_reprojection_error_px) {
        ++report->num_removed_observations;
        lost_to_reprojection = true;
        elements.erase(elements.begin() + worst);
        inputs.erase(inputs.begin() + worst);
        pixels.erase(pixels.begin() + worst);
        centers.erase(centers.begin() + worst);
        directions.erase(directions.begin() + worst);
        continue;
      }
      result.position_in_mapping = x;
      result.reprojection_errors_px = errors;
      ok = true;
      break;
    }
    if (!ok) {
      if (elements.size() < 2 && lost_to_reprojection) {
        ++report->num_rejected_reprojection;
      } else {
        ++report->num_rejected_behind;
      }
      continue;
    }
    double max_angle = 0.0;
    for (size_t i = 0; i < directions.size(); ++i) {
      for (size_t j = i + 1; j < directions.size(); ++j) {
        const double c =
            std::clamp(directions[i].dot(directions[j]), -1.0, 1.0);
        max_angle = std::max(max_angle, std::acos(c));
      }
    }
    if (max_angle < min_angle_rad) {
      ++report->num_rejected_angle;
      continue;
    }
    result.max_intersection_angle_deg = max_angle * 180.0 / kPi;
    result.track.elements = elements;
    out.push_back(std::move(result));
  }
  report->num_triangulated = static_cast<int>(out.size());
  return out;
}

}  // namespace aat

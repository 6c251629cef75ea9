// SPDX-License-Identifier: BSD-3-Clause
#include "matching/tiepoint_quality.h"

#include "matching/features.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <locale>
#include <sstream>

namespace aat {
namespace {

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

double Share(int64_t part, int64_t whole) {
  return whole > 0 ? static_cast<double>(part) / whole : 0.0;
}

}  // namespace

void FilterFunnel::Add(const PairMatchStats& stats) {
  ++num_pairs;
  if (stats.num_inliers > 0) ++num_pairs_verified;
  num_queries += stats.num_features1;
  num_no_candidate += stats.num_no_candidate;
  num_ratio_rejected += stats.num_ratio_rejected;
  num_mutual_rejected += stats.num_mutual_rejected;
  num_putative += stats.num_putative;
  num_verified += stats.num_inliers;
}

int ImageTiePointStats::NumCoveredRegions() const {
  return static_cast<int>(std::count_if(points_per_region.begin(),
                                        points_per_region.end(),
                                        [](int n) { return n > 0; }));
}

TiePointQuality ComputeTiePointQuality(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const std::map<ImageId, std::string>& names,
    const FilterFunnel& funnel,
    int grid_cols,
    int grid_rows) {
  TiePointQuality q;
  q.grid_cols = grid_cols;
  q.grid_rows = grid_rows;
  q.funnel = funnel;
  q.num_points = static_cast<int>(points.size());
  for (const auto& [image_id, input] : images) {
    ImageTiePointStats& s = q.images[image_id];
    const auto name = names.find(image_id);
    s.name = name == names.end() ? std::to_string(image_id) : name->second;
    s.points_per_region.assign(grid_cols * grid_rows, 0);
  }
  std::map<int, double> sum_sq;
  std::map<int, int> num_obs;
  std::vector<double> angles;
  for (const TriangulatedTrack& p : points) {
    const int rays = static_cast<int>(p.track.elements.size());
    ++q.rays_histogram[rays];
    for (size_t i = 0; i < p.track.elements.size(); ++i) {
      const TrackElement& e = p.track.elements[i];
      sum_sq[rays] += p.reprojection_errors_px[i] * p.reprojection_errors_px[i];
      ++num_obs[rays];
      const auto it = images.find(e.image_id);
      if (it == images.end()) continue;
      ImageTiePointStats& s = q.images[e.image_id];
      ++s.num_points;
      const Keypoint& kp = (*it->second.keypoints)[e.point2d_index];
      s.points_per_region[GridCellOf(kp.x_px,
                                     kp.y_px,
                                     it->second.camera->width_px,
                                     it->second.camera->height_px,
                                     grid_cols,
                                     grid_rows)]++;
    }
    angles.push_back(p.max_intersection_angle_deg);
  }
  for (const auto& [rays, s] : sum_sq) {
    q.rms_by_rays_px[rays] = std::sqrt(s / num_obs[rays]);
  }
  q.angles = IntersectionAngleHistogram(angles);
  return q;
}

std::string TiePointQuality::ToJson() const {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  o << std::setprecision(6);
  o << "{\n  \"num_points\": " << num_points << ",\n";
  o << "  \"grid\": [" << grid_cols << ", " << grid_rows << "],\n";
  o << "  \"images\": [";
  bool first = true;
  for (const auto& [id, s] : images) {
    o << (first ? "\n" : ",\n") << "    {\"image_id\": " << id
      << ", \"name\": " << JsonString(s.name)
      << ", \"num_points\": " << s.num_points
      << ", \"covered_regions\": " << s.NumCoveredRegions()
      << ", \"points_per_region\": [";
    for (size_t r = 0; r < s.points_per_region.size(); ++r) {
      o << (r ? ", " : "") << s.points_per_region[r];
    }
    o << "]}";
    first = false;
  }
  o << "\n  ],\n  \"rays_per_point\": {";
  first = true;
  for (const auto& [rays, n] : rays_histogram) {
    o << (first ? "" : ", ") << "\"" << rays << "\": " << n;
    first = false;
  }
  o << "},\n  \"rms_px_by_rays\": {";
  first = true;
  for (const auto& [rays, rms] : rms_by_rays_px) {
    o << (first ? "" : ", ") << "\"" << rays << "\": " << rms;
    first = false;
  }
  o << "},\n  \"intersection_angle_deg\": {\"median\": " << angles.median_deg
    << ", \"bin_upper_edges\": [";
  for (size_t i = 0; i < angles.upper_edges_deg.size(); ++i) {
    o << (i ? ", " : "") << angles.upper_edges_deg[i];
  }
  o << "], \"counts\": [";
  for (size_t i = 0; i < angles.counts.size(); ++i) {
    o << (i ? ", " : "") << angles.counts[i];
  }
  o << "]},\n";
  const FilterFunnel& f = funnel;
  // Each share is relative to what reached the filter.
  const int64_t after_band = f.num_queries - f.num_no_candidate;
  const int64_t after_ratio = after_band - f.num_ratio_rejected;
  const int64_t tri_in = f.triangulation.num_tracks;
  o << "  \"filters\": {\n"
    << "    \"pairs\": " << f.num_pairs
    << ", \"pairs_verified\": " << f.num_pairs_verified << ",\n"
    << "    \"queries\": " << f.num_queries << ",\n"
    << "    \"prior_band\": {\"rejected\": " << f.num_no_candidate
    << ", \"share\": " << Share(f.num_no_candidate, f.num_queries) << "},\n"
    << "    \"ratio_test\": {\"rejected\": " << f.num_ratio_rejected
    << ", \"share\": " << Share(f.num_ratio_rejected, after_band) << "},\n"
    << "    \"mutual_check\": {\"rejected\": " << f.num_mutual_rejected
    << ", \"share\": " << Share(f.num_mutual_rejected, after_ratio) << "},\n"
    << "    \"geometric_verification\": {\"rejected\": "
    << (f.num_putative - f.num_verified)
    << ", \"share\": " << Share(f.num_putative - f.num_verified, f.num_putative)
    << "},\n"
    << "    \"track_conflicts\": {\"refused_links\": "
    << f.tracks.num_refused_links
    << ", \"dropped_tracks\": " << f.tracks.num_conflicting_tracks
    << ", \"share_links\": "
    << Share(f.tracks.num_refused_links, f.tracks.num_matches) << "},\n"
    << "    \"reprojection\": {\"removed_observations\": "
    << f.triangulation.num_removed_observations
    << ", \"rejected_tracks\": " << f.triangulation.num_rejected_reprojection
    << ", \"share\": "
    << Share(f.triangulation.num_rejected_reprojection, tri_in) << "},\n"
    << "    \"intersection_angle\": {\"rejected_tracks\": "
    << f.triangulation.num_rejected_angle
    << ", \"share\": " << Share(f.triangulation.num_rejected_angle, tri_in)
    << "},\n"
    << "    \"behind_or_degenerate\": {\"rejected_tracks\": "
    << f.triangulation.num_rejected_behind
    << ", \"share\": " << Share(f.triangulation.num_rejected_behind, tri_in)
    << "}\n"
    << "  }\n}\n";
  return o.str();
}

std::string TiePointQuality::BriefReport() const {
  std::ostringstream o;
  int min_regions = grid_cols * grid_rows;
  std::string worst;
  for (const auto& [id, s] : images) {
    if (s.NumCoveredRegions() < min_regions) {
      min_regions = s.NumCoveredRegions();
      worst = s.name;
    }
  }
  o << "tie points: " << num_points << "; rays per point:";
  for (const auto& [rays, n] : rays_histogram) o << " " << rays << ":" << n;
  o << "; median intersection angle " << std::fixed << std::setprecision(1)
    << angles.median_deg << " deg; fewest covered regions " << min_regions
    << "/" << grid_cols * grid_rows;
  if (!worst.empty()) o << " (" << worst << ")";
  return o.str();
}

}  // namespace aat

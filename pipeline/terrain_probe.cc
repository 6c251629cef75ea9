// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/terrain_probe.h"

#include "matching/tracks.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace aat {

std::string TerrainProbe::BriefReport() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  if (!success) {
    out << "no terrain height from the images: " << num_verified << " of "
        << num_pairs << " probe pairs verified, " << num_points
        << " points (the project names no ground points, take-off height or "
           "--terrain-height: 0 m is assumed)";
    return out.str();
  }
  out << "height " << height_m << " m from the images (median of " << num_points
      << " points of " << num_verified << " of " << num_pairs
      << " probe pairs, unguided matching scaled by the GNSS baselines)";
  return out.str();
}

TerrainProbe ProbeTerrainHeight(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& eos,
    const Database& database,
    const MatchingOptions& options,
    int max_pairs) {
  TerrainProbe probe;
  // Images with a prior EO, in project order.
  std::vector<const Image*> images;
  for (const Image& image : project.images) {
    if (eos.count(image.image_id) > 0) images.push_back(&image);
  }
  if (images.size() < 2 || max_pairs <= 0) return probe;
  // Up to max_pairs images spread over the block, each with the next one in
  // project order (the next exposure: the same line, so a GNSS latency
  // shifts both alike and leaves the baseline; nearest neighbours from
  // different lines would carry it into the scale). A pair across a turn
  // fails verification and is left out.
  std::set<std::pair<ImageId, ImageId>> pairs;
  const int n = static_cast<int>(images.size());
  const int count = std::min(max_pairs, n - 1);
  for (int k = 0; k < count; ++k) {
    const int i = static_cast<int>(static_cast<int64_t>(k) * (n - 1) / count);
    const Image* a = images[i];
    const Image* b = images[i + 1];
    const double d = (eos.at(b->image_id).center_in_mapping -
                      eos.at(a->image_id).center_in_mapping)
                         .norm();
    // A repeated exposure has no baseline.
    if (d > 0.01) pairs.insert(std::minmax(a->image_id, b->image_id));
  }
  MatchingOptions unguided = options;
  unguided.use_prior_guidance = false;
  std::vector<double> heights;
  for (const auto& [id1, id2] : pairs) {
    const auto f1 = database.ReadFeatures(id1);
    const auto f2 = database.ReadFeatures(id2);
    if (!f1 || !f2) continue;
    const Image& image1 = project.images.at(id1 - 1);
    const Image& image2 = project.images.at(id2 - 1);
    ++probe.num_pairs;
    const MatchableImage m1 =
        PrepareForMatching(id1, project.CameraOf(image1), *f1, unguided);
    const MatchableImage m2 =
        PrepareForMatching(id2, project.CameraOf(image2), *f2, unguided);
    const PairMatchResult result = MatchImagePair(m1, m2, nullptr, unguided);
    if (!result.success) continue;
    ++probe.num_verified;
    // cam2_from_cam1 (CV frames): P2 = R P1 + t.
    const Eigen::Vector4d& q = result.geometry.qvec;
    const Eigen::Matrix3d r = Eigen::Quaterniond(q[0], q[1], q[2], q[3])
                                  .normalized()
                                  .toRotationMatrix();
    const ExteriorOrientation& eo1 = eos.at(id1);
    const double baseline =
        (eos.at(id2).center_in_mapping - eo1.center_in_mapping).norm();
    const Eigen::Vector3d t = result.geometry.tvec.normalized() * baseline;
    const Eigen::Vector3d c2 = -r.transpose() * t;  // centre 2 in frame 1
    // CV camera frame (x right, y down, z forward) to aat's (DESIGN.md
    // section 2: x right, y up, z backwards).
    const Eigen::Matrix3d aat_from_cv = Eigen::Vector3d(1, -1, -1).asDiagonal();
    for (const FeatureMatch& m : result.geometry.inlier_matches) {
      const Eigen::Vector2d& n1 = m1.normalized[m.index1];
      const Eigen::Vector2d& n2 = m2.normalized[m.index2];
      const Eigen::Vector3d d1 =
          Eigen::Vector3d(n1.x(), n1.y(), 1.0).normalized();
      const Eigen::Vector3d d2 =
          (r.transpose() * Eigen::Vector3d(n2.x(), n2.y(), 1.0)).normalized();
      Eigen::Vector3d p;
      if (!IntersectRays({Eigen::Vector3d::Zero(), c2}, {d1, d2}, &p)) continue;
      if (!(p.z() > 0.0) || !((r * p + t).z() > 0.0)) continue;
      const Eigen::Vector3d x =
          eo1.center_in_mapping + eo1.mapping_from_camera * (aat_from_cv * p);
      heights.push_back(x.z());
    }
  }
  probe.num_points = static_cast<int>(heights.size());
  // A median of a few dozen points at least.
  if (heights.size() < 20) return probe;
  std::nth_element(
      heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  probe.height_m = heights[heights.size() / 2];
  probe.success = true;
  return probe;
}

}  // namespace aat

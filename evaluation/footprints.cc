// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/footprints.h"

#include "core/statistics.h"

#include <algorithm>
#include <utility>
#include <vector>

namespace aat {

std::array<Eigen::Vector3d, 4> FootprintOnPlane(const ExteriorOrientation& eo,
                                                const Camera& camera,
                                                double ground_z) {
  const double w = 0.5 * camera.WidthMm(), h = 0.5 * camera.HeightMm();
  const Eigen::Vector2d corners[4] = {Eigen::Vector2d(-w, h),
                                      Eigen::Vector2d(w, h),
                                      Eigen::Vector2d(w, -h),
                                      Eigen::Vector2d(-w, -h)};
  std::array<Eigen::Vector3d, 4> ground;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d ray =
        eo.mapping_from_camera * camera.RayFromImage(corners[i]);
    // A ray at or above the horizon meets the plane nowhere: taken as
    // barely below it, so that the footprint stays finite and in view.
    const double s =
        (ground_z - eo.center_in_mapping.z()) / std::min(ray.z(), -1e-3);
    ground[i] = eo.center_in_mapping + s * ray;
  }
  return ground;
}

double FootprintGroundHeight(const Project& project,
                             const BundleAdjustmentResult* result) {
  std::vector<double> heights;
  if (result != nullptr) {
    for (const AdjustedPoint& p : result->points) {
      if (p.kind == AdjustedPointKind::TIE)
        heights.push_back(p.position_in_mapping.z());
    }
  }
  return heights.empty() ? MeanTerrainHeight(project)
                         : Median(std::move(heights));
}

namespace {

// True if an edge normal of `a` separates the two quadrilaterals.
bool SeparatedByAnEdgeOf(const std::array<Eigen::Vector3d, 4>& a,
                         const std::array<Eigen::Vector3d, 4>& b) {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d edge = (a[(i + 1) % 4] - a[i]).head<2>();
    const Eigen::Vector2d normal(-edge.y(), edge.x());
    double a_min = 1e300, a_max = -1e300, b_min = 1e300, b_max = -1e300;
    for (int k = 0; k < 4; ++k) {
      const double pa = normal.dot(a[k].head<2>());
      const double pb = normal.dot(b[k].head<2>());
      a_min = std::min(a_min, pa);
      a_max = std::max(a_max, pa);
      b_min = std::min(b_min, pb);
      b_max = std::max(b_max, pb);
    }
    if (a_max <= b_min || b_max <= a_min) return true;
  }
  return false;
}

}  // namespace

bool FootprintsOverlap(const std::array<Eigen::Vector3d, 4>& a,
                       const std::array<Eigen::Vector3d, 4>& b) {
  return !SeparatedByAnEdgeOf(a, b) && !SeparatedByAnEdgeOf(b, a);
}

}  // namespace aat

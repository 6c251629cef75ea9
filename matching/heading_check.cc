// SPDX-License-Identifier: BSD-3-Clause
#include "matching/heading_check.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/units.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace aat {

namespace {

// Photogrammetric camera axes (x' right, y' up, z' back) from CV ones
// (x right, y down, z forward) and back: diag(1, -1, -1).
const Eigen::Matrix3d kFlip = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();

// The sample minimising the sum of absolute circular distances to all
// samples (a circular median; robust where the errors cluster at +-pi).
double CircularMedian(const std::vector<double>& angles) {
  double best = 0.0, best_cost = std::numeric_limits<double>::infinity();
  for (double candidate : angles) {
    double cost = 0.0;
    for (double a : angles) cost += std::abs(WrapAngle(a - candidate));
    if (cost < best_cost) {
      best_cost = cost;
      best = candidate;
    }
  }
  return best;
}

}  // namespace

bool HeadingCheckOptions::Check() const {
  CHECK_OPTION_GT(max_heading_error_deg, 0.0);
  CHECK_OPTION_LT(max_heading_error_deg, 180.0);
  CHECK_OPTION_GT(correction_step_deg, 0.0);
  CHECK_OPTION_LE(correction_step_deg, 180.0);
  CHECK_OPTION_GE(min_num_inliers, 5);
  CHECK_OPTION_GT(min_baseline_m, 0.0);
  CHECK_OPTION_GT(max_base_elevation_deg, 0.0);
  CHECK_OPTION_LT(max_base_elevation_deg, 90.0);
  CHECK_OPTION_GE(min_num_pairs, 1);
  CHECK_OPTION_GE(min_inliers_single_pair, min_num_inliers);
  CHECK_OPTION_GT(min_agreeing_share, 0.5);
  CHECK_OPTION_LE(min_agreeing_share, 1.0);
  return true;
}

int HeadingCheckReport::NumCorrected() const {
  int n = 0;
  for (const HeadingCheck& c : images) n += c.correction_rad != 0.0;
  return n;
}

std::string HeadingCheckReport::BriefReport(const Project& project) const {
  std::ostringstream s;
  s << "heading check: " << num_images_checked << " images, " << NumCorrected()
    << " with a gross heading error";
  bool first = true;
  for (const HeadingCheck& c : images) {
    if (c.correction_rad == 0.0) continue;
    s << (first ? " (" : ", ") << project.images.at(c.image_id - 1).name << " "
      << std::lround(RadToDeg(c.correction_rad)) << " deg, " << c.num_agreeing
      << "/" << c.num_pairs << " pairs";
    first = false;
  }
  if (!first) s << ")";
  return s.str();
}

ExteriorOrientation RotateAboutVertical(const ExteriorOrientation& eo,
                                        double angle_rad) {
  ExteriorOrientation out = eo;
  out.mapping_from_camera =
      Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ())
          .toRotationMatrix() *
      eo.mapping_from_camera;
  return out;
}

HeadingCheckReport CheckPriorHeadings(
    const std::map<ImageId, ExteriorOrientation>& prior_eos,
    const std::vector<VerifiedPair>& pairs,
    const HeadingCheckOptions& options) {
  THROW_CHECK(options.Check());
  const double max_elevation = DegToRad(options.max_base_elevation_deg);
  std::map<ImageId, std::vector<double>> errors;
  std::map<ImageId, int> max_inliers;
  // One image's error: its prior rotation applied to the base direction of
  // the relative orientation (camera frame, CV axes) versus the base of the
  // prior centres, both on the horizontal plane.
  auto add = [&](ImageId id,
                 const ExteriorOrientation& eo,
                 const Eigen::Vector3d& base_in_cv,
                 const Eigen::Vector3d& base_in_mapping,
                 int num_inliers) {
    const Eigen::Vector3d b = base_in_cv.normalized();
    if (std::abs(b.z()) > std::sin(max_elevation)) return;
    const Eigen::Vector3d seen = eo.mapping_from_camera * kFlip * b;
    const Eigen::Vector2d u = seen.head<2>(), v = base_in_mapping.head<2>();
    if (u.norm() < 1e-3) return;  // camera not near nadir
    errors[id].push_back(std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v)));
    max_inliers[id] = std::max(max_inliers[id], num_inliers);
  };
  for (const VerifiedPair& pair : pairs) {
    if (pair.num_inliers < options.min_num_inliers || pair.tvec.norm() == 0.0) {
      continue;
    }
    const auto e1 = prior_eos.find(pair.image_id1);
    const auto e2 = prior_eos.find(pair.image_id2);
    if (e1 == prior_eos.end() || e2 == prior_eos.end()) continue;
    const Eigen::Vector3d base =
        e2->second.center_in_mapping - e1->second.center_in_mapping;
    if (base.head<2>().norm() < options.min_baseline_m) continue;
    // P2 = R P1 + t: camera 2's centre in camera 1's frame is -R^T t,
    // camera 1's centre in camera 2's frame is t.
    const Eigen::Quaterniond q(
        pair.qvec[0], pair.qvec[1], pair.qvec[2], pair.qvec[3]);
    const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
    add(pair.image_id1,
        e1->second,
        -(r.transpose() * pair.tvec),
        base,
        pair.num_inliers);
    add(pair.image_id2, e2->second, pair.tvec, -base, pair.num_inliers);
  }
  HeadingCheckReport report;
  const double limit = DegToRad(options.max_heading_error_deg);
  const double step = DegToRad(options.correction_step_deg);
  for (const auto& [id, list] : errors) {
    HeadingCheck check;
    check.image_id = id;
    check.num_pairs = static_cast<int>(list.size());
    check.max_num_inliers = max_inliers[id];
    check.median_error_rad = CircularMedian(list);
    for (double e : list) {
      check.num_agreeing +=
          std::abs(WrapAngle(e - check.median_error_rad)) <= limit;
    }
    const bool enough_pairs =
        check.num_pairs >= options.min_num_pairs ||
        check.max_num_inliers >= options.min_inliers_single_pair;
    if (enough_pairs &&
        check.num_agreeing >= options.min_agreeing_share * check.num_pairs &&
        std::abs(check.median_error_rad) > limit) {
      check.correction_rad =
          WrapAngle(step * std::round(check.median_error_rad / step));
    }
    report.images.push_back(check);
  }
  report.num_images_checked = static_cast<int>(report.images.size());
  return report;
}

}  // namespace aat

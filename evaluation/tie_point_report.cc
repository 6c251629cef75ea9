// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/tie_point_report.h"

#include "core/units.h"
#include "evaluation/footprints.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>

namespace aat {

namespace {

// The largest angle between two rays to `point` from `centers`, deg.
double LargestIntersectionAngleDeg(
    const Eigen::Vector3d& point, const std::vector<Eigen::Vector3d>& centers) {
  double largest = 0.0;
  for (size_t i = 0; i < centers.size(); ++i) {
    const Eigen::Vector3d a = (centers[i] - point).normalized();
    for (size_t j = i + 1; j < centers.size(); ++j) {
      const Eigen::Vector3d b = (centers[j] - point).normalized();
      largest = std::max(largest, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
  }
  return RadToDeg(largest);
}

// The pairs of strips (a < b) with an image footprint of one overlapping an
// image footprint of the other on the ground plane `ground_z`.
std::set<std::pair<StripId, StripId>> OverlappingStrips(
    const Project& project,
    const OrientedBlock& block,
    const std::map<StripId, std::vector<ImageId>>& strips,
    double ground_z) {
  struct StripFootprints {
    std::vector<std::array<Eigen::Vector3d, 4>> images;
    Eigen::Vector2d min = Eigen::Vector2d::Constant(1e300), max = -min;
  };
  std::map<StripId, StripFootprints> footprints;
  for (const auto& [strip, ids] : strips) {
    StripFootprints& f = footprints[strip];
    for (ImageId id : ids) {
      f.images.push_back(FootprintOnPlane(
          block.eos.at(id),
          block.cameras.at(project.images.at(id - 1).camera_id),
          ground_z));
      for (const Eigen::Vector3d& corner : f.images.back()) {
        f.min = f.min.cwiseMin(corner.head<2>());
        f.max = f.max.cwiseMax(corner.head<2>());
      }
    }
  }
  std::set<std::pair<StripId, StripId>> out;
  for (auto a = footprints.begin(); a != footprints.end(); ++a) {
    for (auto b = std::next(a); b != footprints.end(); ++b) {
      if ((a->second.max.array() <= b->second.min.array()).any() ||
          (b->second.max.array() <= a->second.min.array()).any()) {
        continue;
      }
      bool overlap = false;
      for (const auto& fa : a->second.images) {
        for (const auto& fb : b->second.images) {
          if ((overlap = FootprintsOverlap(fa, fb))) break;
        }
        if (overlap) break;
      }
      if (overlap) out.insert({a->first, b->first});
    }
  }
  return out;
}

// A comma-separated list of named items for a warning, and its length.
class NamedItems {
 public:
  void Add(const std::string& item) {
    text_ += (count_++ > 0 ? ", " : "") + item;
  }
  // "<count> <what>: <items>", when there are any.
  void AddWarning(const std::string& what,
                  std::vector<std::string>* warnings) const {
    if (count_ > 0)
      warnings->push_back(std::to_string(count_) + " " + what + ": " + text_);
  }

 private:
  std::string text_;
  int count_ = 0;
};

}  // namespace

TiePointReport ComputeTiePointReport(const Project& project,
                                     const OrientedBlock& block,
                                     const BundleAdjustmentSummary& summary,
                                     const BundleAdjustmentResult& result,
                                     const TiePointReportOptions& options) {
  TiePointReport report;
  report.grid = options.grid;
  report.residual_grid = options.residual_grid;
  report.residuals_by_region.resize(options.residual_grid *
                                    options.residual_grid);
  const int num_regions = options.grid * options.grid;

  std::map<PointId, Eigen::Vector3d> points;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind == AdjustedPointKind::TIE)
      points[p.point_id] = p.position_in_mapping;
  }
  // The images of the report, in the project's order, and their index.
  std::map<ImageId, size_t> index;
  for (const Image& image : project.images) {
    if (block.eos.count(image.image_id) == 0) continue;
    ImageTiePoints stats;
    stats.image_id = image.image_id;
    stats.name = image.name;
    stats.strip_id = image.strip_id;
    stats.points_per_region.assign(num_regions, 0);
    index[image.image_id] = report.images.size();
    report.images.push_back(stats);
  }
  // Rays of every point, and each image's residuals.
  std::map<PointId, std::vector<ImageId>> rays;
  std::vector<double> sum_squares(report.images.size(), 0.0);
  const std::set<std::pair<std::string, std::string>> rejected =
      summary.RejectedImageObservations();
  for (const ImageMeasurement& m : project.tie_measurements) {
    const auto p = points.find(m.point_id);
    const auto i = index.find(m.image_id);
    if (p == points.end() || i == index.end()) continue;
    const Image& image = project.images.at(m.image_id - 1);
    if (rejected.count({image.name, TiePointLabel(m.point_id)})) continue;
    const Camera& camera = block.cameras.at(image.camera_id);
    Eigen::Vector2d xy;
    if (!camera.Project(block.eos.at(m.image_id).CameraFromMapping(p->second),
                        &xy)) {
      continue;
    }
    ImageTiePoints& stats = report.images[i->second];
    ++stats.num_points;
    ++stats.points_per_region[camera.RegionOf(m.xy_mm, options.grid)];
    const Eigen::Vector2d v_um = (m.xy_mm - xy) * 1e3;
    sum_squares[i->second] += v_um.squaredNorm();
    RegionResidual& region = report.residuals_by_region[camera.RegionOf(
        m.xy_mm, options.residual_grid)];
    ++region.count;
    region.mean_um += v_um;
    rays[m.point_id].push_back(m.image_id);
  }
  for (RegionResidual& region : report.residuals_by_region) {
    if (region.count > 0) region.mean_um /= region.count;
  }
  for (size_t i = 0; i < report.images.size(); ++i) {
    ImageTiePoints& stats = report.images[i];
    stats.num_covered_regions =
        static_cast<int>(std::count_if(stats.points_per_region.begin(),
                                       stats.points_per_region.end(),
                                       [](int n) { return n > 0; }));
    if (stats.num_points > 0) {
      stats.residual_rms_um =
          std::sqrt(sum_squares[i] / (2.0 * stats.num_points));
    }
    stats.weak = stats.num_points < options.min_image_points ||
                 stats.num_covered_regions < options.min_covered_regions;
  }

  // Rays, intersection angles, shared points.
  std::map<std::pair<ImageId, ImageId>, int> shared;
  std::map<std::pair<StripId, StripId>, int> strips_shared;
  std::vector<double> angles;
  for (auto& [point_id, images] : rays) {
    std::sort(images.begin(), images.end());
    images.erase(std::unique(images.begin(), images.end()), images.end());
    if (images.size() < 2) continue;
    ++report.num_points;
    ++report.rays_histogram[static_cast<int>(images.size())];
    std::vector<Eigen::Vector3d> centers;
    for (ImageId id : images)
      centers.push_back(block.eos.at(id).center_in_mapping);
    const double angle =
        LargestIntersectionAngleDeg(points.at(point_id), centers);
    angles.push_back(angle);
    std::set<std::pair<StripId, StripId>> point_strips;
    for (size_t a = 0; a < images.size(); ++a) {
      for (size_t b = a + 1; b < images.size(); ++b) {
        ++shared[{images[a], images[b]}];
        StripId sa = report.images[index.at(images[a])].strip_id;
        StripId sb = report.images[index.at(images[b])].strip_id;
        if (sa != sb) point_strips.insert(std::minmax(sa, sb));
      }
    }
    for (const auto& strips : point_strips) ++strips_shared[strips];
  }
  report.angles = IntersectionAngleHistogram(angles);

  // Neighbours in a strip (consecutive in the project's order) are always
  // listed, with no shared point too; other pairs when they share points.
  std::map<StripId, std::vector<ImageId>> strips;
  for (const ImageTiePoints& stats : report.images) {
    if (stats.strip_id != kInvalidStripId)
      strips[stats.strip_id].push_back(stats.image_id);
  }
  std::set<std::pair<ImageId, ImageId>> neighbours;
  for (const auto& [strip, ids] : strips) {
    for (size_t i = 0; i + 1 < ids.size(); ++i) {
      neighbours.insert(std::minmax(ids[i], ids[i + 1]));
      shared.try_emplace(std::minmax(ids[i], ids[i + 1]), 0);
    }
  }
  NamedItems weak_pairs;
  for (const auto& [pair, count] : shared) {
    TiePointLink link;
    link.image_a = pair.first;
    link.image_b = pair.second;
    link.num_points = count;
    link.same_strip =
        report.images[index.at(pair.first)].strip_id ==
            report.images[index.at(pair.second)].strip_id &&
        report.images[index.at(pair.first)].strip_id != kInvalidStripId;
    link.weak = neighbours.count(pair) > 0 && count < options.min_link_points;
    if (link.weak) {
      weak_pairs.Add(report.images[index.at(pair.first)].name + "-" +
                     report.images[index.at(pair.second)].name + " (" +
                     std::to_string(count) + ")");
    }
    report.links.push_back(link);
  }
  // Strips are neighbours when their footprints overlap (listed with no
  // shared point too).
  const std::set<std::pair<StripId, StripId>> neighbouring_strips =
      OverlappingStrips(
          project, block, strips, FootprintGroundHeight(project, &result));
  for (const auto& pair : neighbouring_strips)
    strips_shared.try_emplace(pair, 0);
  NamedItems weak_strips;
  for (const auto& [pair, count] : strips_shared) {
    StripLink link;
    link.strip_a = pair.first;
    link.strip_b = pair.second;
    link.num_points = count;
    link.weak =
        neighbouring_strips.count(pair) > 0 && count < options.min_link_points;
    if (link.weak) {
      weak_strips.Add("strips " + std::to_string(pair.first) + "-" +
                      std::to_string(pair.second) + " (" +
                      std::to_string(count) + ")");
    }
    report.strip_links.push_back(link);
  }

  NamedItems weak_images;
  for (const ImageTiePoints& stats : report.images) {
    if (!stats.weak) continue;
    weak_images.Add(stats.name + " (" + std::to_string(stats.num_points) +
                    " points, " + std::to_string(stats.num_covered_regions) +
                    " of " + std::to_string(num_regions) + " regions)");
  }
  const std::string fewer =
      " fewer than " + std::to_string(options.min_link_points) + " tie points";
  weak_images.AddWarning(
      "images with fewer than " + std::to_string(options.min_image_points) +
          " tie points or " + std::to_string(options.min_covered_regions) +
          " covered regions",
      &report.warnings);
  weak_pairs.AddWarning("neighbours in a strip share" + fewer,
                        &report.warnings);
  weak_strips.AddWarning("overlapping strips share" + fewer, &report.warnings);
  return report;
}

}  // namespace aat

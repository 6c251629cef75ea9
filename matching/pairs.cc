// SPDX-License-Identifier: BSD-3-Clause
#include "matching/pairs.h"

#include "core/logging.h"
#include "core/sensor_orientation.h"

#include <gdal_priv.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace aat {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double PolygonArea(const std::vector<Eigen::Vector2d>& p) {
  double area = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % p.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(area);
}

// Bounding boxes for the quick rejection.
struct Box {
  double min_x, min_y, max_x, max_y;
  bool Overlaps(const Box& o) const {
    return min_x <= o.max_x && o.min_x <= max_x && min_y <= o.max_y &&
           o.min_y <= max_y;
  }
};

Box BoxOf(const std::vector<Eigen::Vector2d>& p) {
  Box box{std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};
  for (const Eigen::Vector2d& v : p) {
    box.min_x = std::min(box.min_x, v.x());
    box.min_y = std::min(box.min_y, v.y());
    box.max_x = std::max(box.max_x, v.x());
    box.max_y = std::max(box.max_y, v.y());
  }
  return box;
}

}  // namespace

DemTerrainHeight::DemTerrainHeight(const std::string& path,
                                   std::shared_ptr<const MappingFrame> frame)
    : frame_(std::move(frame)) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> dataset(
      static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!dataset) ThrowInputError(path, 0, "", "cannot open DEM with GDAL");
  if (dataset->GetRasterCount() < 1) {
    ThrowInputError(path, 0, "", "DEM has no raster band");
  }
  if (dataset->GetGeoTransform(geo_transform_) != CE_None) {
    ThrowInputError(path, 0, "", "DEM has no georeference (geotransform)");
  }
  width_ = dataset->GetRasterXSize();
  height_ = dataset->GetRasterYSize();
  GDALRasterBand* band = dataset->GetRasterBand(1);
  values_.resize(static_cast<size_t>(width_) * height_);
  if (band->RasterIO(GF_Read,
                     0,
                     0,
                     width_,
                     height_,
                     values_.data(),
                     width_,
                     height_,
                     GDT_Float32,
                     0,
                     0) != CE_None) {
    ThrowInputError(path, 0, "", "cannot read DEM raster");
  }
  int has_nodata = 0;
  nodata_ = band->GetNoDataValue(&has_nodata);
  has_nodata_ = has_nodata != 0;
  double sum = 0.0;
  int64_t count = 0;
  for (float v : values_) {
    if (std::isfinite(v) && !(has_nodata_ && v == nodata_)) {
      sum += v;
      ++count;
    }
  }
  if (count == 0) ThrowInputError(path, 0, "", "DEM has no valid height");
  // Mean height in the mapping frame at the raster centre.
  const double cx = geo_transform_[0] + 0.5 * width_ * geo_transform_[1] +
                    0.5 * height_ * geo_transform_[2];
  const double cy = geo_transform_[3] + 0.5 * width_ * geo_transform_[4] +
                    0.5 * height_ * geo_transform_[5];
  const Eigen::Vector3d centre_in_crs(cx, cy, sum / count);
  mean_height_m_ =
      frame_ ? frame_->MappingFromCrs(centre_in_crs).z() : centre_in_crs.z();
}

double DemTerrainHeight::HeightAt(double x_m, double y_m) const {
  // Mapping -> CRS at the mean height (the horizontal position barely
  // depends on the height), then the DEM's ellipsoidal height back into the
  // mapping frame's Z.
  const Eigen::Vector3d in_mapping(x_m, y_m, mean_height_m_);
  const Eigen::Vector3d in_crs =
      frame_ ? frame_->CrsFromMapping(in_mapping) : in_mapping;
  // Inverse geotransform (no rotation terms assumed zero-safe).
  const double* g = geo_transform_;
  const double det = g[1] * g[5] - g[2] * g[4];
  if (det == 0.0) return kNaN;
  const double dx = in_crs.x() - g[0], dy = in_crs.y() - g[3];
  // Pixel-corner coordinates -> centre-based.
  const double col = (g[5] * dx - g[2] * dy) / det - 0.5;
  const double row = (-g[4] * dx + g[1] * dy) / det - 0.5;
  if (col < 0.0 || row < 0.0 || col > width_ - 1 || row > height_ - 1) {
    return kNaN;
  }
  const int c0 =
      std::min(static_cast<int>(col), width_ - 2 < 0 ? 0 : width_ - 2);
  const int r0 =
      std::min(static_cast<int>(row), height_ - 2 < 0 ? 0 : height_ - 2);
  const int c1 = std::min(c0 + 1, width_ - 1),
            r1 = std::min(r0 + 1, height_ - 1);
  const double fc = col - c0, fr = row - r0;
  auto at = [&](int r, int c) -> double {
    const float v = values_[static_cast<size_t>(r) * width_ + c];
    if (!std::isfinite(v) || (has_nodata_ && v == nodata_)) return kNaN;
    return v;
  };
  const double h = (1 - fr) * ((1 - fc) * at(r0, c0) + fc * at(r0, c1)) +
                   fr * ((1 - fc) * at(r1, c0) + fc * at(r1, c1));
  if (!std::isfinite(h)) return kNaN;
  if (!frame_) return h;
  return frame_->MappingFromCrs(Eigen::Vector3d(in_crs.x(), in_crs.y(), h)).z();
}

bool PairSelectionOptions::Check() const {
  CHECK_OPTION_GT(min_overlap_share, 0.0);
  CHECK_OPTION_LE(min_overlap_share, 1.0);
  CHECK_OPTION_GE(footprint_samples_per_edge, 2);
  return true;
}

ImageFootprint ComputeFootprint(const Camera& camera,
                                const ExteriorOrientation& eo,
                                const TerrainHeight& terrain,
                                int samples_per_edge) {
  THROW_CHECK_GE(samples_per_edge, 2);
  ImageFootprint footprint;
  // Border pixels: the outer pixel edges (-0.5 .. W - 0.5).
  std::vector<Eigen::Vector2d> border;
  const double w = camera.width_px - 0.5, h = camera.height_px - 0.5;
  for (int i = 0; i < samples_per_edge - 1; ++i) {
    const double t = static_cast<double>(i) / (samples_per_edge - 1);
    border.emplace_back(-0.5 + t * (w + 0.5), -0.5);
    border.emplace_back(w, -0.5 + t * (h + 0.5));
    border.emplace_back(w - t * (w + 0.5), h);
    border.emplace_back(-0.5, h - t * (h + 0.5));
  }
  std::vector<cv::Point2f> ground;
  // The polygon is formed relative to the projection centre to keep float
  // precision (cv::convexHull works on float).
  const Eigen::Vector2d origin = eo.center_in_mapping.head<2>();
  for (const Eigen::Vector2d& pixel : border) {
    const Eigen::Vector3d d = eo.mapping_from_camera *
                              camera.RayFromImage(camera.ImageFromPixel(pixel));
    if (d.z() >= -1e-6) return footprint;  // not towards the ground
    double z = terrain.MeanHeight();
    Eigen::Vector3d x;
    bool ok = false;
    for (int iter = 0; iter < 50; ++iter) {
      const double lambda = (z - eo.center_in_mapping.z()) / d.z();
      if (lambda <= 0.0) return footprint;
      x = eo.center_in_mapping + lambda * d;
      const double next = terrain.HeightAt(x.x(), x.y());
      if (!std::isfinite(next)) break;
      if (std::abs(next - z) < 0.01) {
        ok = true;
        break;
      }
      z = next;
    }
    if (!ok) {
      // Off the DEM or not converged: fall back to the mean height.
      const double lambda =
          (terrain.MeanHeight() - eo.center_in_mapping.z()) / d.z();
      if (lambda <= 0.0) return footprint;
      x = eo.center_in_mapping + lambda * d;
    }
    ground.emplace_back(static_cast<float>(x.x() - origin.x()),
                        static_cast<float>(x.y() - origin.y()));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(ground, hull, /*clockwise=*/false);
  for (const cv::Point2f& p : hull) {
    footprint.polygon_in_mapping.emplace_back(origin.x() + p.x,
                                              origin.y() + p.y);
  }
  footprint.area_m2 = PolygonArea(footprint.polygon_in_mapping);
  footprint.valid =
      footprint.polygon_in_mapping.size() >= 3 && footprint.area_m2 > 0.0;
  return footprint;
}

double ConvexOverlapArea(const std::vector<Eigen::Vector2d>& a,
                         const std::vector<Eigen::Vector2d>& b) {
  if (a.size() < 3 || b.size() < 3) return 0.0;
  // Relative to a's first vertex for float precision.
  const Eigen::Vector2d origin = a.front();
  std::vector<cv::Point2f> pa, pb, out;
  for (const auto& v : a)
    pa.emplace_back(v.x() - origin.x(), v.y() - origin.y());
  for (const auto& v : b)
    pb.emplace_back(v.x() - origin.x(), v.y() - origin.y());
  const float area = cv::intersectConvexConvex(pa, pb, out, true);
  return area > 0.0f ? static_cast<double>(area) : 0.0;
}

std::string PairSelectionReport::BriefReport() const {
  std::ostringstream out;
  out << "pairs: " << num_pairs << " of " << num_exhaustive_pairs
      << " possible (n(n-1)/2, n = " << num_images << ")";
  if (num_exhaustive_pairs > 0) {
    out << " = " << (100.0 * num_pairs / num_exhaustive_pairs) << " %";
  }
  out << "; within strips " << num_pairs_within_strip << ", across strips "
      << num_pairs_across_strips;
  if (num_images_without_prior > 0) {
    out << "; " << num_images_without_prior
        << " images without prior paired exhaustively";
  }
  return out.str();
}

std::vector<ImagePair> SelectPairs(
    const std::vector<ImageFootprint>& footprints,
    const PairSelectionOptions& options,
    PairSelectionReport* report) {
  THROW_CHECK(options.Check());
  PairSelectionReport local;
  if (report == nullptr) report = &local;
  *report = PairSelectionReport();
  const int64_t n = static_cast<int64_t>(footprints.size());
  report->num_images = static_cast<int>(n);
  report->num_exhaustive_pairs = n * (n - 1) / 2;
  std::vector<Box> boxes(n);
  for (int64_t i = 0; i < n; ++i) {
    if (footprints[i].valid) {
      boxes[i] = BoxOf(footprints[i].polygon_in_mapping);
    } else {
      ++report->num_images_without_prior;
    }
  }
  if (report->num_images_without_prior > 0) {
    std::ostringstream w;
    w << report->num_images_without_prior
      << " images have no usable GNSS/IMU footprint; "
      << (options.exhaustive_without_priors
              ? "they are paired with every other image (exhaustive)"
              : "they get no pairs");
    report->warnings.push_back(w.str());
  }
  std::vector<ImagePair> pairs;
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = i + 1; j < n; ++j) {
      const ImageFootprint& a = footprints[i];
      const ImageFootprint& b = footprints[j];
      ImagePair pair;
      pair.image_id1 = std::min(a.image_id, b.image_id);
      pair.image_id2 = std::max(a.image_id, b.image_id);
      pair.same_strip =
          a.strip_id != kInvalidStripId && a.strip_id == b.strip_id;
      if (!a.valid || !b.valid) {
        if (!options.exhaustive_without_priors) continue;
      } else {
        if (!boxes[i].Overlaps(boxes[j])) continue;
        const double overlap =
            ConvexOverlapArea(a.polygon_in_mapping, b.polygon_in_mapping);
        const double share = overlap / std::min(a.area_m2, b.area_m2);
        if (share < options.min_overlap_share) continue;
        pair.overlap_share = share;
      }
      pairs.push_back(pair);
      if (pair.same_strip) {
        ++report->num_pairs_within_strip;
      } else {
        ++report->num_pairs_across_strips;
      }
    }
  }
  std::sort(
      pairs.begin(), pairs.end(), [](const ImagePair& x, const ImagePair& y) {
        return std::make_pair(x.image_id1, x.image_id2) <
               std::make_pair(y.image_id1, y.image_id2);
      });
  report->num_pairs = static_cast<int64_t>(pairs.size());
  return pairs;
}

std::map<ImageId, ExteriorOrientation> PriorExteriorOrientations(
    const Project& project) {
  const auto velocities = EstimateVelocities(project);
  std::map<ImageId, ExteriorOrientation> eos;
  for (const Image& image : project.images) {
    if (!image.gnss_imu.has_position || !image.gnss_imu.has_attitude) continue;
    const auto v = velocities.find(image.image_id);
    eos[image.image_id] = DirectGeoreference(
        project,
        project.calibration,
        image,
        v == velocities.end() ? Eigen::Vector3d::Zero() : v->second);
  }
  return eos;
}

std::vector<ImagePair> SelectPairsForProject(
    const Project& project,
    const TerrainHeight& terrain,
    const PairSelectionOptions& options,
    PairSelectionReport* report) {
  THROW_CHECK(options.Check());
  const auto eos = PriorExteriorOrientations(project);
  std::vector<ImageFootprint> footprints;
  for (const Image& image : project.images) {
    ImageFootprint footprint;
    const auto eo = eos.find(image.image_id);
    if (eo != eos.end()) {
      footprint = ComputeFootprint(project.CameraOf(image),
                                   eo->second,
                                   terrain,
                                   options.footprint_samples_per_edge);
    }
    footprint.image_id = image.image_id;
    footprint.strip_id = image.strip_id;
    footprints.push_back(std::move(footprint));
  }
  return SelectPairs(footprints, options, report);
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Image pairs from GNSS/IMU footprints (DESIGN.md section 5), modelled on
// COLMAP's SpatialPairingOptions / spatial matcher (colmap/src/colmap/
// controllers/pairing.h) but with footprint overlap instead of a k-nearest
// neighbour radius: for aerial blocks the question is whether two images see
// common ground, which the footprints answer directly for oblique strips,
// crossing strips and different flying heights alike.
//
// Footprint of an image: the rays of `footprint_samples_per_edge` pixels
// along each image border (prior EO from direct georeferencing, lens model
// of core/camera.h) intersected with the terrain, in the mapping frame `m`
// (DESIGN.md section 2); the footprint is the convex hull of these ground
// points (X, Y). The terrain is a constant height or a DEM GeoTIFF read with
// GDAL, in which case each ray's intersection is found by fixed-point
// iteration Z_{k+1} = DEM(X(Z_k), Y(Z_k)) from the mean height.
//
// A pair is selected when area(A n B) / min(area A, area B) >=
// min_overlap_share; pairs are counted within a strip and across strips.
// Images without a prior (no GNSS position or no attitude) are paired with
// every other image (exhaustive), with a warning in the report.

#include "core/scene.h"
#include "matching/feature_types.h"

#include <Eigen/Core>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace aat {

// Terrain height in the mapping frame, m.
class TerrainHeight {
 public:
  virtual ~TerrainHeight() = default;
  // Z (mapping frame) at mapping-frame (X, Y); NaN where unknown.
  virtual double HeightAt(double x_m, double y_m) const = 0;
  // A representative height (start of the ray iteration), m.
  virtual double MeanHeight() const = 0;
};

class ConstantTerrainHeight : public TerrainHeight {
 public:
  explicit ConstantTerrainHeight(double height_m) : height_m_(height_m) {}
  double HeightAt(double, double) const override { return height_m_; }
  double MeanHeight() const override { return height_m_; }

 private:
  double height_m_;
};

// A single-band DEM raster read with GDAL (GeoTIFF or any GDAL format),
// georeferenced in the project CRS with ellipsoidal heights (or in the
// mapping frame for `local` projects); `frame` converts. Heights are
// bilinearly interpolated; nodata and outside: NaN. Throws InputError
// naming the file when it cannot be read.
class DemTerrainHeight : public TerrainHeight {
 public:
  DemTerrainHeight(const std::string& path,
                   std::shared_ptr<const MappingFrame> frame);
  double HeightAt(double x_m, double y_m) const override;
  double MeanHeight() const override { return mean_height_m_; }

 private:
  std::shared_ptr<const MappingFrame> frame_;
  int width_ = 0, height_ = 0;
  double geo_transform_[6] = {0, 1, 0, 0, 0, -1};
  std::vector<float> values_;
  double nodata_ = -1e30;
  bool has_nodata_ = false;
  double mean_height_m_ = 0.0;
};

struct PairSelectionOptions {
  // Minimum overlap share of the smaller footprint, (0, 1].
  double min_overlap_share = 0.1;
  // Samples per image edge for the footprint, >= 2 (corners included).
  int footprint_samples_per_edge = 8;
  // Without priors: pair everything (true) or select nothing (false).
  bool exhaustive_without_priors = true;
  bool Check() const;
};

struct ImageFootprint {
  ImageId image_id = kInvalidImageId;
  StripId strip_id = kInvalidStripId;
  bool valid = false;  // false: no prior, or rays missing the terrain
  std::vector<Eigen::Vector2d> polygon_in_mapping;  // convex, CCW
  double area_m2 = 0.0;
};

// Footprint of one image from its EO; `valid` false when a border ray does
// not hit the terrain (points upwards) or the DEM gives no height.
ImageFootprint ComputeFootprint(const Camera& camera,
                                const ExteriorOrientation& eo,
                                const TerrainHeight& terrain,
                                int samples_per_edge);

// Area of the intersection of two convex polygons, m^2.
double ConvexOverlapArea(const std::vector<Eigen::Vector2d>& a,
                         const std::vector<Eigen::Vector2d>& b);

struct PairSelectionReport {
  int num_images = 0;
  int num_images_without_prior = 0;
  int64_t num_pairs = 0;
  int64_t num_pairs_within_strip = 0;
  int64_t num_pairs_across_strips = 0;
  int64_t num_exhaustive_pairs = 0;  // n (n - 1) / 2
  std::vector<std::string> warnings;
  std::string BriefReport() const;
};

// Selects the pairs of `footprints` (one per image; invalid ones are paired
// exhaustively if the options say so). Pairs sorted by (image_id1,
// image_id2), image_id1 < image_id2.
std::vector<ImagePair> SelectPairs(
    const std::vector<ImageFootprint>& footprints,
    const PairSelectionOptions& options,
    PairSelectionReport* report = nullptr);

// Prior EO (DirectGeoreference with the project's calibration and the
// trajectory velocity) of every image that has a GNSS position and attitude.
std::map<ImageId, ExteriorOrientation> PriorExteriorOrientations(
    const Project& project);

// The whole step for a project: footprints from DirectGeoreference with the
// project's calibration, then SelectPairs.
std::vector<ImagePair> SelectPairsForProject(
    const Project& project,
    const TerrainHeight& terrain,
    const PairSelectionOptions& options,
    PairSelectionReport* report);

}  // namespace aat

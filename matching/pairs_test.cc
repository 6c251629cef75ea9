// SPDX-License-Identifier: BSD-3-Clause
#include "matching/pairs.h"

#include "core/logging.h"
#include "tests/test_utils.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <set>

namespace aat {
namespace {

// Square 1000 x 1000 px sensor, 10 um pixels, c = 10 mm: a nadir image from
// 1000 m above flat terrain covers exactly 1000 m x 1000 m.
Camera SquareCamera() {
  Camera camera;
  camera.width_px = 1000;
  camera.height_px = 1000;
  camera.pixel_pitch_mm = 0.01;
  camera.camera_constant_mm = 10.0;
  return camera;
}

ImageFootprint NadirFootprint(ImageId id,
                              StripId strip,
                              double x,
                              double y,
                              const TerrainHeight& terrain) {
  ExteriorOrientation eo;  // identity attitude: looking straight down
  eo.center_in_mapping = Eigen::Vector3d(x, y, 1000.0);
  ImageFootprint f = ComputeFootprint(SquareCamera(), eo, terrain, 4);
  f.image_id = id;
  f.strip_id = strip;
  return f;
}

TEST(PairSelectionOptions, Check) {
  EXPECT_TRUE(PairSelectionOptions().Check());
  PairSelectionOptions o;
  o.min_overlap_share = 0.0;
  EXPECT_FALSE(o.Check());
  o = PairSelectionOptions();
  o.min_overlap_share = 1.5;
  EXPECT_FALSE(o.Check());
  o = PairSelectionOptions();
  o.footprint_samples_per_edge = 1;
  EXPECT_FALSE(o.Check());
}

TEST(ComputeFootprint, NadirSquare) {
  const ConstantTerrainHeight flat(0.0);
  const ImageFootprint f = NadirFootprint(1, 1, 0.0, 0.0, flat);
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.area_m2, 1e6, 1.0);
  // From 100 m terrain the distance is 900 m: 900 m x 900 m.
  const ImageFootprint g =
      NadirFootprint(1, 1, 0.0, 0.0, ConstantTerrainHeight(100.0));
  EXPECT_NEAR(g.area_m2, 0.81e6, 1.0);
}

// Two strips of four images along X, base 400 m (60 % forward overlap), the
// second strip 700 m north (30 % side overlap). Overlap shares:
//   within a strip, |i - j| = 1: 600/1000 = 0.6; 2: 0.2; 3: 0 (no overlap);
//   across, same station: 0.3; one station apart: 0.6 * 0.3 = 0.18;
//   two apart: 0.2 * 0.3 = 0.06; three apart: 0.
// With min share 0.1: within 2 x (3 + 2) = 10 pairs, across 4 + 6 = 10,
// 20 of 28.
TEST(SelectPairs, TwoStrips) {
  const ConstantTerrainHeight flat(0.0);
  std::vector<ImageFootprint> footprints;
  for (int s = 0; s < 2; ++s) {
    for (int i = 0; i < 4; ++i) {
      footprints.push_back(
          NadirFootprint(4 * s + i + 1, s + 1, 400.0 * i, 700.0 * s, flat));
    }
  }
  PairSelectionOptions options;
  options.min_overlap_share = 0.1;
  PairSelectionReport report;
  const auto pairs = SelectPairs(footprints, options, &report);
  EXPECT_EQ(report.num_pairs, 20);
  EXPECT_EQ(report.num_pairs_within_strip, 10);
  EXPECT_EQ(report.num_pairs_across_strips, 10);
  EXPECT_EQ(report.num_exhaustive_pairs, 28);
  std::set<std::pair<ImageId, ImageId>> expected;
  for (ImageId a = 1; a <= 8; ++a) {
    for (ImageId b = a + 1; b <= 8; ++b) {
      const int sa = (a - 1) / 4, sb = (b - 1) / 4;
      const int ia = (a - 1) % 4, ib = (b - 1) % 4;
      const int d = std::abs(ia - ib);
      if ((sa == sb && d <= 2) || (sa != sb && d <= 1)) expected.insert({a, b});
    }
  }
  std::set<std::pair<ImageId, ImageId>> got;
  for (const ImagePair& p : pairs) {
    got.insert({p.image_id1, p.image_id2});
    if (p.image_id1 == 1 && p.image_id2 == 2) {
      EXPECT_NEAR(p.overlap_share, 0.6, 1e-4);
    }
    if (p.image_id1 == 1 && p.image_id2 == 6) {
      EXPECT_NEAR(p.overlap_share, 0.18, 1e-4);
    }
  }
  EXPECT_EQ(got, expected);
  // A stricter threshold of 0.25 keeps neighbours in strip (0.6) and the
  // same station across (0.3): 2 x 3 + 4 = 10.
  options.min_overlap_share = 0.25;
  EXPECT_EQ(SelectPairs(footprints, options, &report).size(), 10u);
}

TEST(SelectPairs, ExhaustiveWithoutPriorsWarns) {
  const ConstantTerrainHeight flat(0.0);
  std::vector<ImageFootprint> footprints = {
      NadirFootprint(1, 1, 0.0, 0.0, flat),
      NadirFootprint(2, 1, 5000.0, 0.0, flat)};
  ImageFootprint no_prior;
  no_prior.image_id = 3;
  footprints.push_back(no_prior);
  PairSelectionReport report;
  const auto pairs = SelectPairs(footprints, PairSelectionOptions(), &report);
  // 1-2 do not overlap; 3 pairs with both: (1,3), (2,3).
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].image_id1, 1u);
  EXPECT_EQ(pairs[0].image_id2, 3u);
  EXPECT_EQ(report.num_images_without_prior, 1);
  ASSERT_EQ(report.warnings.size(), 1u);
  PairSelectionOptions strict;
  strict.exhaustive_without_priors = false;
  EXPECT_TRUE(SelectPairs(footprints, strict, &report).empty());
}

TEST(DemTerrainHeight, GeoTiffPlane) {
  // A 21 x 21 DEM with 100 m posts over [-1000, 1100] (local CRS), heights
  // Z = 100 + 0.01 X: a nadir image at X = 0 from 1000 m sees the height
  // 100 at its centre; bilinear interpolation of a plane is exact.
  testing::TempDir dir;
  const std::string path = dir / "dem.tif";
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  ASSERT_NE(driver, nullptr);
  GDALDataset* ds =
      driver->Create(path.c_str(), 21, 21, 1, GDT_Float32, nullptr);
  double gt[6] = {-1050.0, 100.0, 0.0, 1050.0, 0.0, -100.0};
  ds->SetGeoTransform(gt);
  std::vector<float> values(21 * 21);
  for (int r = 0; r < 21; ++r) {
    for (int c = 0; c < 21; ++c) {
      const double x = -1000.0 + 100.0 * c;
      values[r * 21 + c] = static_cast<float>(100.0 + 0.01 * x);
    }
  }
  ASSERT_EQ(
      ds->GetRasterBand(1)->RasterIO(
          GF_Write, 0, 0, 21, 21, values.data(), 21, 21, GDT_Float32, 0, 0),
      CE_None);
  GDALClose(ds);
  const DemTerrainHeight dem(path, nullptr);
  EXPECT_NEAR(dem.HeightAt(0.0, 0.0), 100.0, 1e-4);
  EXPECT_NEAR(dem.HeightAt(250.0, -333.0), 102.5, 1e-4);
  EXPECT_TRUE(std::isnan(dem.HeightAt(5000.0, 0.0)));
  const ImageFootprint f = NadirFootprint(1, 1, 0.0, 0.0, dem);
  ASSERT_TRUE(f.valid);
  // Roughly the 900 m square of a 100 m terrain (the slope tilts it a bit).
  EXPECT_NEAR(f.area_m2, 0.81e6, 0.02e6);
  EXPECT_THROW(DemTerrainHeight(dir / "missing.tif", nullptr), InputError);
}

}  // namespace
}  // namespace aat

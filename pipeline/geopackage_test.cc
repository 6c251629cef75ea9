// SPDX-License-Identifier: BSD-3-Clause
// The GeoPackage of a block small enough to draw by hand: two nadir images
// 1000 m above flat ground at Z = 0 (c = 100 mm, a 10 x 10 mm format, so
// each footprint is a 100 m square around the nadir point), one tie point,
// one control point and one check point with known offsets. Read back with
// GDAL's OGR reader; the integration test report_test reads a real run's
// file with `ogrinfo`.
#include "pipeline/geopackage.h"

#include "tests/test_projects.h"
#include "tests/test_utils.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

namespace aat {
namespace {

namespace fs = std::filesystem;

struct HandBlock {
  Project project;
  OrientedBlock block;
  BundleAdjustmentSummary summary;
  BundleAdjustmentResult result;
  CheckPointAccuracy check_points;
};

HandBlock MakeHandBlock(std::shared_ptr<MappingFrame> frame,
                        const std::string& crs) {
  HandBlock b;
  b.project = testing::OneCameraProject(1000, 1000, 100.0, {"img1", "img2"});
  b.project.frame = std::move(frame);
  b.project.crs = crs;
  b.project.angle_unit = AngleUnit::GON;
  b.block.cameras = b.project.cameras;
  for (int i = 0; i < 2; ++i) {
    b.project.images[i].strip_id = 1;
    ExteriorOrientation eo;  // nadir: camera axes = mapping axes
    eo.center_in_mapping = {60.0 * i, 0.0, 1000.0};
    b.block.eos[i + 1] = eo;
    AdjustedImage adjusted;
    adjusted.image_id = i + 1;
    adjusted.eo = eo;
    adjusted.num_image_points = 7 + i;
    Eigen::Matrix<double, 6, 1> sigma;
    sigma << 0.01, 0.02, 0.03, GonToRad(0.001), GonToRad(0.002),
        GonToRad(0.003);
    adjusted.sigma = sigma;
    b.result.images.push_back(adjusted);
  }
  ImageGnssImuResiduals residuals;
  residuals.image_id = 2;
  residuals.gnss_m = Eigen::Vector3d(0.1, -0.2, 0.3);
  residuals.imu_rad = Eigen::Vector3d(GonToRad(0.01), 0, GonToRad(-0.02));
  b.summary.image_residuals.push_back(residuals);

  AdjustedPoint tie;
  tie.point_id = 5;
  tie.position_in_mapping = {30, 10, 2};
  tie.covariance = Eigen::Vector3d(0.04, 0.09, 0.16).asDiagonal();
  tie.num_rays = 2;
  b.result.points.push_back(tie);

  GroundPoint gcp;
  gcp.point_id = 1;
  gcp.name = "G1";
  gcp.position_in_mapping = {10, 20, 1};
  b.project.ground_points.push_back(gcp);
  AdjustedPoint control;
  control.kind = AdjustedPointKind::CONTROL;
  control.point_id = 1;
  control.name = "G1";
  control.position_in_mapping =
      gcp.position_in_mapping + Eigen::Vector3d(0.01, 0.02, -0.03);
  control.num_rays = 2;
  b.result.points.push_back(control);

  GroundPoint icp = gcp;
  icp.point_id = 2;
  icp.name = "C1";
  icp.role = GroundPointRole::CHECK;
  icp.position_in_mapping = {40, -10, 3};
  b.project.ground_points.push_back(icp);
  CheckPointError error;
  error.name = "C1";
  error.error_m = {0.05, 0, 0};
  error.predicted_sigma_m = {0.02, 0.02, 0.04};
  error.num_rays = 2;
  b.check_points.points.push_back(error);
  for (GroundPoint& p : b.project.ground_points)
    p.position_in_crs = b.project.frame->CrsFromMapping(p.position_in_mapping);
  return b;
}

std::vector<GisColumn> Columns(const HandBlock& b) {
  return {{"dso", &b.block, nullptr, nullptr, nullptr, &b.check_points},
          {"aat", &b.block, &b.summary, &b.result, nullptr, &b.check_points}};
}

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using Dataset = std::unique_ptr<GDALDataset, DatasetCloser>;

Dataset Open(const std::string& path) {
  GDALAllRegister();
  return Dataset(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
}

// The features of `layer` whose `adjustment` is `key`.
std::vector<OGRFeatureUniquePtr> Features(GDALDataset* d,
                                          const char* layer,
                                          const std::string& key) {
  OGRLayer* l = d->GetLayerByName(layer);
  EXPECT_NE(l, nullptr) << layer;
  std::vector<OGRFeatureUniquePtr> out;
  if (l == nullptr) return out;
  l->ResetReading();
  for (auto& f : *l) {
    if (key == f->GetFieldAsString("adjustment"))
      out.push_back(OGRFeatureUniquePtr(f->Clone()));
  }
  return out;
}

TEST(GeoPackage, LayersOfAHandBlockInALocalFrame) {
  const HandBlock b = MakeHandBlock(MappingFrame::Local(), "local");
  testing::TempDir dir;
  const std::string path = dir.path() + "/block.gpkg";
  WriteGeoPackage(path, b.project, Columns(b), 0.0);
  Dataset d = Open(path);
  ASSERT_TRUE(d) << path;
  EXPECT_EQ(d->GetLayerCount(), 5);
  EXPECT_EQ(std::string(d->GetDriver()->GetDescription()), "GPKG");

  // Footprints: 2 per column; image 2's is the square 10..110 x -50..50.
  EXPECT_EQ(Features(d.get(), "footprints", "dso").size(), 2u);
  auto footprints = Features(d.get(), "footprints", "aat");
  ASSERT_EQ(footprints.size(), 2u);
  OGRFeature* f = footprints[1].get();
  EXPECT_STREQ(f->GetFieldAsString("image"), "img2");
  OGREnvelope envelope;
  f->GetGeometryRef()->getEnvelope(&envelope);
  EXPECT_NEAR(envelope.MinX, 10.0, 1e-9);
  EXPECT_NEAR(envelope.MaxX, 110.0, 1e-9);
  EXPECT_NEAR(envelope.MinY, -50.0, 1e-9);
  EXPECT_NEAR(envelope.MaxY, 50.0, 1e-9);
  EXPECT_NEAR(f->GetFieldAsDouble("X0"), 60.0, 1e-9);
  EXPECT_NEAR(f->GetFieldAsDouble("Z0"), 1000.0, 1e-9);
  EXPECT_NEAR(f->GetFieldAsDouble("sigma_Z0_m"), 0.03, 1e-12);
  EXPECT_NEAR(f->GetFieldAsDouble("sigma_kappa_gon"), 0.003, 1e-12);
  EXPECT_EQ(f->GetFieldAsInteger("image_points"), 8);
  EXPECT_NEAR(f->GetFieldAsDouble("gnss_vY_m"), -0.2, 1e-12);
  EXPECT_NEAR(f->GetFieldAsDouble("imu_v_yaw_gon"), -0.02, 1e-12);
  // Image 1 has no GNSS/IMU residual: the fields are null, not 0.
  EXPECT_FALSE(footprints[0]->IsFieldSetAndNotNull(
      footprints[0]->GetFieldIndex("gnss_vX_m")));
  EXPECT_EQ(Features(d.get(), "projection_centres", "aat").size(), 2u);

  // The tie point: only the adjustment has one, with its sigma.
  EXPECT_TRUE(Features(d.get(), "tie_points", "dso").empty());
  auto ties = Features(d.get(), "tie_points", "aat");
  ASSERT_EQ(ties.size(), 1u);
  EXPECT_EQ(ties[0]->GetFieldAsInteger("rays"), 2);
  EXPECT_NEAR(ties[0]->GetFieldAsDouble("sigma_Y_m"), 0.3, 1e-12);
  const OGRPoint* tie = ties[0]->GetGeometryRef()->toPoint();
  EXPECT_NEAR(tie->getX(), 30.0, 1e-9);
  EXPECT_NEAR(tie->getZ(), 2.0, 1e-9);

  // Ground points: the check point in both columns, the GCP where it was
  // control; residual vectors at their known positions.
  EXPECT_EQ(Features(d.get(), "control_points", "dso").size(), 1u);
  auto ground = Features(d.get(), "control_points", "aat");
  ASSERT_EQ(ground.size(), 2u);
  EXPECT_STREQ(ground[0]->GetFieldAsString("name"), "G1");
  EXPECT_STREQ(ground[0]->GetFieldAsString("role"), "control");
  EXPECT_NEAR(ground[0]->GetFieldAsDouble("dZ_m"), -0.03, 1e-9);
  EXPECT_FALSE(ground[0]->IsFieldSetAndNotNull(
      ground[0]->GetFieldIndex("sigma_X_m")));  // no covariance
  EXPECT_STREQ(ground[1]->GetFieldAsString("role"), "check");
  EXPECT_NEAR(ground[1]->GetFieldAsDouble("dX_m"), 0.05, 1e-12);
  EXPECT_NEAR(ground[1]->GetFieldAsDouble("sigma_Z_m"), 0.04, 1e-12);
  const OGRPoint* c1 = ground[1]->GetGeometryRef()->toPoint();
  EXPECT_NEAR(c1->getX(), 40.0, 1e-9);
  EXPECT_NEAR(c1->getY(), -10.0, 1e-9);
  // The largest vector is 0.05 m, the block 60 m: drawn 10^floor(log10(
  // 0.05 * 60 / 0.05)) = 10x enlarged.
  auto vectors = Features(d.get(), "residual_vectors", "aat");
  ASSERT_EQ(vectors.size(), 2u);
  EXPECT_DOUBLE_EQ(vectors[1]->GetFieldAsDouble("scale"), 10.0);
  const OGRLineString* line = vectors[1]->GetGeometryRef()->toLineString();
  ASSERT_EQ(line->getNumPoints(), 2);
  EXPECT_NEAR(line->getX(1) - line->getX(0), 0.5, 1e-9);
  EXPECT_NEAR(vectors[1]->GetFieldAsDouble("length_m"), 0.05, 1e-12);
}

TEST(GeoPackage, ProjectCrsIsTheLayersSpatialReference) {
  const auto frame = std::make_shared<MappingFrame>(
      "EPSG:32632", Eigen::Vector3d(59.2, 10.95, 0.0));
  const HandBlock b = MakeHandBlock(frame, "EPSG:32632");
  testing::TempDir dir;
  const std::string path = dir.path() + "/block.gpkg";
  WriteGeoPackage(path, b.project, Columns(b), 0.0);
  Dataset d = Open(path);
  ASSERT_TRUE(d);
  for (const char* name : {"footprints", "tie_points", "control_points"}) {
    const OGRSpatialReference* srs = d->GetLayerByName(name)->GetSpatialRef();
    ASSERT_NE(srs, nullptr) << name;
    EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "32632") << name;
  }
  // The check point lies where the project has it in the CRS (easting,
  // northing: UTM 32N near 59.2 N 10.95 E).
  auto ground = Features(d.get(), "control_points", "dso");
  ASSERT_EQ(ground.size(), 1u);
  const OGRPoint* c1 = ground[0]->GetGeometryRef()->toPoint();
  const Eigen::Vector3d known = b.project.ground_points[1].position_in_crs;
  EXPECT_NEAR(c1->getX(), known.x(), 1e-6);
  EXPECT_NEAR(c1->getY(), known.y(), 1e-6);
  EXPECT_GT(c1->getX(), 600000.0);
  EXPECT_LT(c1->getX(), 700000.0);
  EXPECT_GT(c1->getY(), 6500000.0);
}

TEST(GeoPackage, AnUnwritablePathIsAnErrorNamingIt) {
  const HandBlock b = MakeHandBlock(MappingFrame::Local(), "local");
  testing::TempDir dir;
  const std::string path = dir.path() + "/no_such_folder/block.gpkg";
  try {
    WriteGeoPackage(path, b.project, Columns(b), 0.0);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path() + "/no_such_folder"));
}

TEST(GeoPackage, FootprintHeightIsTheMedianTiePointHeight) {
  HandBlock b = MakeHandBlock(MappingFrame::Local(), "local");
  for (double z : {10.0, 30.0}) {
    AdjustedPoint p;
    p.position_in_mapping = {0, 0, z};
    b.result.points.push_back(p);
  }
  // Ties at 2, 10, 30 (the control point does not count): median 10.
  EXPECT_DOUBLE_EQ(FootprintGroundHeight(b.project, &b.result), 10.0);
  // Without tie points: the ground points' mean (1 + 3) / 2.
  EXPECT_DOUBLE_EQ(FootprintGroundHeight(b.project, nullptr), 2.0);
}

}  // namespace
}  // namespace aat

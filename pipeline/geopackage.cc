// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/geopackage.h"

#include "core/atomic_file.h"
#include "core/rotation.h"
#include "core/units.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <ogr_feature.h>
#include <ogr_geometry.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <unistd.h>
#include <utility>

namespace aat {

namespace {

[[noreturn]] void ThrowGdalError(const std::string& path,
                                 const std::string& what) {
  const std::string gdal = CPLGetLastErrorMsg();
  throw std::runtime_error("cannot write " + path + ": " + what +
                           (gdal.empty() ? "" : " (GDAL: " + gdal + ")"));
}

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};
struct FeatureDestroyer {
  void operator()(OGRFeature* feature) const {
    OGRFeature::DestroyFeature(feature);
  }
};
using FeaturePtr = std::unique_ptr<OGRFeature, FeatureDestroyer>;

// A layer being filled: its fields by name, features written at once.
class LayerWriter {
 public:
  LayerWriter(GDALDataset* dataset,
              const std::string& name,
              const OGRSpatialReference* srs,
              OGRwkbGeometryType type,
              const std::vector<std::pair<std::string, OGRFieldType>>& fields,
              const std::string& path)
      : path_(path) {
    layer_ = dataset->CreateLayer(
        name.c_str(), const_cast<OGRSpatialReference*>(srs), type, nullptr);
    if (layer_ == nullptr) ThrowGdalError(path, "cannot create layer " + name);
    for (const auto& [field, field_type] : fields) {
      OGRFieldDefn definition(field.c_str(), field_type);
      if (layer_->CreateField(&definition) != OGRERR_NONE)
        ThrowGdalError(path, "cannot create field " + name + "." + field);
    }
  }

  FeaturePtr NewFeature() const {
    return FeaturePtr(OGRFeature::CreateFeature(layer_->GetLayerDefn()));
  }
  void Write(OGRFeature* feature, OGRGeometry* geometry) {
    feature->SetGeometry(geometry);
    if (layer_->CreateFeature(feature) != OGRERR_NONE)
      ThrowGdalError(
          path_, std::string("cannot write a feature of ") + layer_->GetName());
  }

 private:
  OGRLayer* layer_ = nullptr;
  std::string path_;
};

OGRPoint PointOf(const Eigen::Vector3d& crs) {
  return OGRPoint(crs.x(), crs.y(), crs.z());
}

void SetVector(OGRFeature* feature,
               const char* const names[3],
               const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) feature->SetField(names[i], v[i]);
}

// The fields of one image's orientation, in the project's angle unit.
std::vector<std::pair<std::string, OGRFieldType>> FootprintFields(
    const std::string& unit) {
  std::vector<std::pair<std::string, OGRFieldType>> fields = {
      {"adjustment", OFTString},
      {"image", OFTString},
      {"strip", OFTInteger},
      {"X0", OFTReal},
      {"Y0", OFTReal},
      {"Z0", OFTReal},
      {"omega_" + unit, OFTReal},
      {"phi_" + unit, OFTReal},
      {"kappa_" + unit, OFTReal},
      {"sigma_X0_m", OFTReal},
      {"sigma_Y0_m", OFTReal},
      {"sigma_Z0_m", OFTReal},
      {"sigma_omega_" + unit, OFTReal},
      {"sigma_phi_" + unit, OFTReal},
      {"sigma_kappa_" + unit, OFTReal},
      {"image_points", OFTInteger},
      {"gnss_vX_m", OFTReal},
      {"gnss_vY_m", OFTReal},
      {"gnss_vZ_m", OFTReal},
      {"imu_v_roll_" + unit, OFTReal},
      {"imu_v_pitch_" + unit, OFTReal},
      {"imu_v_yaw_" + unit, OFTReal},
      {"tie_points", OFTInteger},
      {"covered_regions", OFTInteger},
      {"tie_residual_rms_um", OFTReal},
      {"weak", OFTInteger}};
  return fields;
}

// The layers of one file, filled column by column.
class GeoPackageLayers {
 public:
  GeoPackageLayers(GDALDataset* dataset,
                   const Project& project,
                   const OGRSpatialReference* srs,
                   const std::string& path)
      : project_(project),
        unit_(AngleUnitName(project.angle_unit)),
        footprints_(dataset,
                    "footprints",
                    srs,
                    wkbPolygon,
                    FootprintFields(unit_),
                    path),
        centres_(dataset,
                 "projection_centres",
                 srs,
                 wkbPoint25D,
                 {{"adjustment", OFTString},
                  {"image", OFTString},
                  {"strip", OFTInteger}},
                 path),
        ties_(dataset,
              "tie_points",
              srs,
              wkbPoint25D,
              {{"adjustment", OFTString},
               {"point_id", OFTInteger64},
               {"rays", OFTInteger},
               {"sigma_X_m", OFTReal},
               {"sigma_Y_m", OFTReal},
               {"sigma_Z_m", OFTReal}},
              path),
        ground_(dataset,
                "control_points",
                srs,
                wkbPoint25D,
                {{"adjustment", OFTString},
                 {"name", OFTString},
                 {"role", OFTString},
                 {"dX_m", OFTReal},
                 {"dY_m", OFTReal},
                 {"dZ_m", OFTReal},
                 {"sigma_X_m", OFTReal},
                 {"sigma_Y_m", OFTReal},
                 {"sigma_Z_m", OFTReal},
                 {"rays", OFTInteger}},
                path),
        vectors_(dataset,
                 "residual_vectors",
                 srs,
                 wkbLineString25D,
                 {{"adjustment", OFTString},
                  {"name", OFTString},
                  {"role", OFTString},
                  {"scale", OFTReal},
                  {"length_m", OFTReal}},
                 path) {}

  void Add(const GisColumn& column, double ground_z) {
    AddImages(column, ground_z);
    if (column.result != nullptr) AddTiePoints(column);
    AddGroundPoints(column);
  }

 private:
  Eigen::Vector3d Crs(const Eigen::Vector3d& in_mapping) const {
    return project_.frame->CrsFromMapping(in_mapping);
  }

  void AddImages(const GisColumn& column, double ground_z) {
    std::map<ImageId, const AdjustedImage*> adjusted;
    std::map<ImageId, const ImageGnssImuResiduals*> residuals;
    std::map<ImageId, const ImageTiePoints*> ties;
    if (column.result != nullptr) {
      for (const AdjustedImage& image : column.result->images)
        adjusted[image.image_id] = &image;
    }
    if (column.summary != nullptr) {
      for (const ImageGnssImuResiduals& r : column.summary->image_residuals)
        residuals[r.image_id] = &r;
    }
    if (column.tie_points != nullptr) {
      for (const ImageTiePoints& t : column.tie_points->images)
        ties[t.image_id] = &t;
    }
    const auto angle = [&](double rad) {
      return FromRadians(rad, project_.angle_unit);
    };
    for (const Image& image : project_.images) {
      const auto eo = column.block->eos.find(image.image_id);
      if (eo == column.block->eos.end()) continue;
      const Camera& camera = column.block->cameras.at(image.camera_id);
      FeaturePtr f = footprints_.NewFeature();
      f->SetField("adjustment", column.key.c_str());
      f->SetField("image", image.name.c_str());
      f->SetField("strip", image.strip_id);
      const Eigen::Vector3d center = Crs(eo->second.center_in_mapping);
      const char* const xyz[3] = {"X0", "Y0", "Z0"};
      SetVector(f.get(), xyz, center);
      const Eigen::Vector3d opk =
          OpkFromRotation(eo->second.mapping_from_camera);
      const std::string opk_names[3] = {
          "omega_" + unit_, "phi_" + unit_, "kappa_" + unit_};
      for (int i = 0; i < 3; ++i)
        f->SetField(opk_names[i].c_str(), angle(opk[i]));
      if (const auto a = adjusted.find(image.image_id); a != adjusted.end()) {
        f->SetField("image_points", a->second->num_image_points);
        if (a->second->sigma) {
          const auto& s = *a->second->sigma;
          const char* const sxyz[3] = {
              "sigma_X0_m", "sigma_Y0_m", "sigma_Z0_m"};
          SetVector(f.get(), sxyz, s.head<3>());
          for (int i = 0; i < 3; ++i) {
            f->SetField(("sigma_" + opk_names[i]).c_str(), angle(s[3 + i]));
          }
        }
      }
      if (const auto r = residuals.find(image.image_id); r != residuals.end()) {
        if (r->second->gnss_m) {
          const char* const v[3] = {"gnss_vX_m", "gnss_vY_m", "gnss_vZ_m"};
          SetVector(f.get(), v, *r->second->gnss_m);
        }
        if (r->second->imu_rad) {
          const std::string v[3] = {"imu_v_roll_" + unit_,
                                    "imu_v_pitch_" + unit_,
                                    "imu_v_yaw_" + unit_};
          for (int i = 0; i < 3; ++i)
            f->SetField(v[i].c_str(), angle((*r->second->imu_rad)[i]));
        }
      }
      if (const auto t = ties.find(image.image_id); t != ties.end()) {
        f->SetField("tie_points", t->second->num_points);
        f->SetField("covered_regions", t->second->num_covered_regions);
        f->SetField("tie_residual_rms_um", t->second->residual_rms_um);
        f->SetField("weak", t->second->weak ? 1 : 0);
      }
      OGRLinearRing ring;
      const auto corners = FootprintOnPlane(eo->second, camera, ground_z);
      for (const Eigen::Vector3d& corner : corners) {
        const Eigen::Vector3d c = Crs(corner);
        ring.addPoint(c.x(), c.y());
      }
      ring.closeRings();
      OGRPolygon polygon;
      polygon.addRing(&ring);
      footprints_.Write(f.get(), &polygon);

      FeaturePtr p = centres_.NewFeature();
      p->SetField("adjustment", column.key.c_str());
      p->SetField("image", image.name.c_str());
      p->SetField("strip", image.strip_id);
      OGRPoint point = PointOf(center);
      centres_.Write(p.get(), &point);
    }
  }

  void AddTiePoints(const GisColumn& column) {
    const char* const sigma[3] = {"sigma_X_m", "sigma_Y_m", "sigma_Z_m"};
    for (const AdjustedPoint& tie : column.result->points) {
      if (tie.kind != AdjustedPointKind::TIE) continue;
      FeaturePtr f = ties_.NewFeature();
      f->SetField("adjustment", column.key.c_str());
      f->SetField("point_id", static_cast<GIntBig>(tie.point_id));
      f->SetField("rays", tie.num_rays);
      if (tie.covariance) {
        SetVector(f.get(), sigma, tie.covariance->diagonal().cwiseSqrt());
      }
      OGRPoint point = PointOf(Crs(tie.position_in_mapping));
      ties_.Write(f.get(), &point);
    }
  }

  struct GroundResidual {
    const GroundPoint* point = nullptr;
    std::string role;
    Eigen::Vector3d residual_m = Eigen::Vector3d::Zero();
    std::optional<Eigen::Vector3d> sigma_m;
    int rays = 0;
  };

  // Adjusted minus known for the control points of the adjustment, estimated
  // minus known for the check points.
  std::vector<GroundResidual> GroundResiduals(const GisColumn& column) const {
    std::vector<GroundResidual> out;
    if (column.result != nullptr) {
      for (const AdjustedPoint& p : column.result->points) {
        if (p.kind != AdjustedPointKind::CONTROL) continue;
        const GroundPoint* known = project_.FindGroundPoint(p.name);
        if (known == nullptr) continue;
        GroundResidual r;
        r.point = known;
        r.role = "control";
        r.residual_m = p.position_in_mapping - known->position_in_mapping;
        if (p.covariance) r.sigma_m = p.covariance->diagonal().cwiseSqrt();
        r.rays = p.num_rays;
        out.push_back(r);
      }
    }
    if (column.check_points != nullptr) {
      for (const CheckPointError& e : column.check_points->points) {
        const GroundPoint* known = project_.FindGroundPoint(e.name);
        if (known == nullptr) continue;
        GroundResidual r;
        r.point = known;
        r.role = "check";
        r.residual_m = e.error_m;
        if (e.predicted_sigma_m.squaredNorm() > 0)
          r.sigma_m = e.predicted_sigma_m;
        r.rays = e.num_rays;
        out.push_back(r);
      }
    }
    return out;
  }

  void AddGroundPoints(const GisColumn& column) {
    const std::vector<GroundResidual> residuals = GroundResiduals(column);
    // Vectors drawn 10^k times enlarged so that the largest is about a
    // twentieth of the block's extent.
    double largest = 0.0;
    for (const GroundResidual& r : residuals)
      largest = std::max(largest, r.residual_m.norm());
    const double scale =
        largest > 0
            ? std::pow(
                  10.0,
                  std::floor(std::log10(0.05 * BlockExtentM(column) / largest)))
            : 1.0;
    const char* const d[3] = {"dX_m", "dY_m", "dZ_m"};
    const char* const sigma[3] = {"sigma_X_m", "sigma_Y_m", "sigma_Z_m"};
    for (const GroundResidual& r : residuals) {
      FeaturePtr f = ground_.NewFeature();
      f->SetField("adjustment", column.key.c_str());
      f->SetField("name", r.point->name.c_str());
      f->SetField("role", r.role.c_str());
      SetVector(f.get(), d, r.residual_m);
      if (r.sigma_m) SetVector(f.get(), sigma, *r.sigma_m);
      f->SetField("rays", r.rays);
      OGRPoint point = PointOf(Crs(r.point->position_in_mapping));
      ground_.Write(f.get(), &point);

      FeaturePtr v = vectors_.NewFeature();
      v->SetField("adjustment", column.key.c_str());
      v->SetField("name", r.point->name.c_str());
      v->SetField("role", r.role.c_str());
      v->SetField("scale", scale);
      v->SetField("length_m", r.residual_m.norm());
      OGRLineString line;
      const Eigen::Vector3d from = Crs(r.point->position_in_mapping);
      const Eigen::Vector3d to =
          Crs(r.point->position_in_mapping + scale * r.residual_m);
      line.addPoint(from.x(), from.y(), from.z());
      line.addPoint(to.x(), to.y(), to.z());
      vectors_.Write(v.get(), &line);
    }
  }

  // The larger side of the bounding box of the projection centres, m (1 for
  // a single image).
  static double BlockExtentM(const GisColumn& column) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
    for (const auto& [id, eo] : column.block->eos) {
      lo = lo.cwiseMin(eo.center_in_mapping.head<2>());
      hi = hi.cwiseMax(eo.center_in_mapping.head<2>());
    }
    return column.block->eos.size() < 2 ? 1.0
                                        : std::max(1.0, (hi - lo).maxCoeff());
  }

  const Project& project_;
  std::string unit_;
  LayerWriter footprints_, centres_, ties_, ground_, vectors_;
};

}  // namespace

void WriteGeoPackage(const std::string& path,
                     const Project& project,
                     const std::vector<GisColumn>& columns,
                     double ground_z) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GPKG");
  if (driver == nullptr) ThrowGdalError(path, "GDAL has no GPKG driver");
  // Built in GDAL's memory file system, then written in one piece by the
  // atomic writer.
  static std::atomic<int> counter{0};
  const std::string memory = "/vsimem/aat_" + std::to_string(::getpid()) + "_" +
                             std::to_string(counter++) + ".gpkg";
  CPLErrorReset();
  {
    std::unique_ptr<GDALDataset, DatasetCloser> dataset(
        driver->Create(memory.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!dataset) ThrowGdalError(path, "cannot create the GeoPackage");
    std::optional<OGRSpatialReference> srs;
    if (!project.frame->is_local()) {
      srs.emplace();
      srs->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      if (srs->SetFromUserInput(project.crs.c_str()) != OGRERR_NONE)
        ThrowGdalError(path, "GDAL does not know the CRS " + project.crs);
    }
    try {
      GeoPackageLayers layers(
          dataset.get(), project, srs ? &*srs : nullptr, path);
      if (dataset->StartTransaction() != OGRERR_NONE)
        ThrowGdalError(path, "cannot start a transaction");
      for (const GisColumn& column : columns) layers.Add(column, ground_z);
      if (dataset->CommitTransaction() != OGRERR_NONE)
        ThrowGdalError(path, "cannot commit the features");
    } catch (...) {
      dataset.reset();
      VSIUnlink(memory.c_str());
      throw;
    }
  }
  vsi_l_offset size = 0;
  GByte* bytes = VSIGetMemFileBuffer(memory.c_str(), &size, TRUE);
  if (bytes == nullptr) ThrowGdalError(path, "the GeoPackage was not built");
  const std::string_view content(reinterpret_cast<const char*>(bytes),
                                 static_cast<size_t>(size));
  try {
    WriteFileAtomically(path, content);
  } catch (...) {
    CPLFree(bytes);
    throw;
  }
  CPLFree(bytes);
}

}  // namespace aat

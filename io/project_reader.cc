// SPDX-License-Identifier: BSD-3-Clause
// LoadProject: project.yaml and the files it names (docs/project-file.md),
// each format read by its own reader (project_yaml.h, gnss_imu_reader.h,
// exif_folder_reader.h, ground_points_reader.h,
// image_measurements_reader.h); here they are put in order, and every
// position is converted into the mapping frame once it is set up.
#include "core/geodesy.h"
#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"
#include "io/csv_position.h"
#include "io/exif_folder_reader.h"
#include "io/gnss_imu_reader.h"
#include "io/ground_points_reader.h"
#include "io/image_measurements_reader.h"
#include "io/project_io.h"
#include "io/project_yaml.h"

#include <Eigen/Geometry>
#include <glog/logging.h>

#include <memory>
#include <utility>
#include <vector>

namespace aat {

namespace {

class ProjectLoader {
 public:
  explicit ProjectLoader(const std::string& yaml_path)
      : settings_(ReadProjectYaml(yaml_path, &project_)) {}

  Project Load() {
    if (!project_.gnss_imu_path.empty()) {
      if (project_.cameras.empty()) {
        settings_.yaml.Fail(
            settings_.root,
            "cameras",
            "required key is missing (a GNSS/IMU file needs cameras)");
      }
      ReadGnssImuCsv(project_.gnss_imu_path,
                     settings_.crs.get(),
                     settings_.first_camera_id,
                     &project_,
                     &image_positions_);
    } else if (!project_.images_dir.empty()) {
      if (settings_.geo_path.empty() && !settings_.geo_disabled) {
        FindGeoFileBesideImages(project_, &settings_.geo_path);
      }
      ReadImagesFromExif(settings_, &project_, &image_positions_);
    }
    if (!settings_.mounting_given) {
      // Gimbal angles read from EXIF were converted to the aerial mounting
      // (ReadImagesFromExif).
      project_.nominal_body_from_camera = DefaultBodyFromCameraMounting();
    }
    if (project_.cameras.empty()) {
      settings_.yaml.Fail(settings_.root,
                          "cameras",
                          "no camera: give `cameras` (required unless the "
                          "images' EXIF describes the camera)");
    }
    if (!project_.ground_points_path.empty()) {
      ReadGroundPointsCsv(project_.ground_points_path,
                          settings_.crs.get(),
                          &project_,
                          &point_positions_);
    }
    if (!project_.gcp_list_path.empty()) {
      ReadGcpListFile(project_.gcp_list_path,
                      settings_.crs.get(),
                      &project_,
                      &point_positions_);
    }
    ApplyCheckPoints(settings_, &project_);
    SetUpFrame();
    if (!project_.measurements_path.empty()) {
      ReadImageMeasurementsCsv(
          project_.measurements_path, false, project_, &project_.measurements);
    }
    if (!project_.tie_points_path.empty()) {
      ReadImageMeasurementsCsv(
          project_.tie_points_path, true, project_, &project_.tie_measurements);
    }
    if (!settings_.calibration_path.empty()) {
      project_.calibration =
          ReadCalibrationYaml(settings_.calibration_path, project_);
    }
    if (!project_.strip_options.from_column) {
      AssignStrips(project_.strip_options, &project_.images);
    }
    return std::move(project_);
  }

 private:
  void SetUpFrame() {
    if (!settings_.crs) {
      // `origin` with `crs: local`: the local frame is the ENU tangent plane
      // there, and R_n^m follows each exposure (DESIGN.md section 2).
      project_.frame = settings_.origin
                           ? MappingFrame::LocalTangentPlane(*settings_.origin)
                           : MappingFrame::Local();
    } else {
      Eigen::Vector3d origin;
      if (settings_.origin) {
        origin = *settings_.origin;
      } else {
        // Centroid of the GNSS positions (else of the ground points), taken
        // in ECEF so that it is well defined anywhere, at height 0.
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int count = 0;
        for (size_t i = 0; i < project_.images.size(); ++i) {
          if (!project_.images[i].gnss_imu.has_position) continue;
          sum += EcefFromGeodetic(image_positions_[i].lat_lon_h);
          ++count;
        }
        if (count == 0) {
          for (const PendingPosition& p : point_positions_) {
            sum += EcefFromGeodetic(p.lat_lon_h);
            ++count;
          }
        }
        if (count == 0) {
          settings_.yaml.Fail(
              settings_.root,
              "origin",
              "no GNSS position or ground point to put the mapping "
              "frame origin at: give `origin`");
        }
        origin = GeodeticFromEcef(sum / count);
        origin.z() = 0.0;
      }
      project_.frame = std::make_shared<MappingFrame>(project_.crs, origin);
    }
    const MappingFrame& frame = *project_.frame;
    for (size_t i = 0; i < project_.images.size(); ++i) {
      GnssImuObservation& obs = project_.images[i].gnss_imu;
      const PendingPosition& p = image_positions_[i];
      if (frame.is_local()) {
        obs.position_in_mapping = p.in_crs;
        obs.mapping_from_nav = frame.MappingFromNavAt(p.in_crs);
      } else if (obs.has_position) {
        obs.position_in_mapping = frame.MappingFromGeodetic(p.lat_lon_h);
        obs.mapping_from_nav = frame.MappingFromNav(p.lat_lon_h);
      } else {
        // No position: R_n^m at the origin (the best available).
        obs.mapping_from_nav = frame.MappingFromNav(frame.origin_lat_lon_h());
      }
    }
    // A local frame without an origin has one R_n^m (the NED -> ENU axis
    // swap) for the whole block: exact only over a small area, where the
    // local vertical turns by (distance / earth radius).
    if (frame.is_local() && !frame.has_tangent_origin()) {
      Eigen::AlignedBox3d box;
      bool attitudes = false;
      for (const Image& image : project_.images) {
        if (!image.gnss_imu.has_attitude || !image.gnss_imu.has_position)
          continue;
        attitudes = true;
        box.extend(image.gnss_imu.position_in_mapping);
      }
      const double tilt_rad =
          attitudes ? 0.5 * box.sizes().head<2>().norm() / 6371000.0 : 0.0;
      if (tilt_rad > MgonToRad(1.0)) {
        LOG(WARNING) << project_.path
                     << ": crs local without `origin`: one R_n^m for a block "
                        "of "
                     << static_cast<int>(box.sizes().head<2>().norm())
                     << " m, whose local vertical turns by up to "
                     << RadToMgon(tilt_rad)
                     << " mgon across it; give `origin: [lat, lon, h]` of "
                        "the local frame (ENU axes) so that R_n^m follows "
                        "each exposure";
      }
    }
    for (size_t i = 0; i < project_.ground_points.size(); ++i) {
      const PendingPosition& p = point_positions_[i];
      project_.ground_points[i].position_in_mapping =
          frame.is_local() ? p.in_crs : frame.MappingFromGeodetic(p.lat_lon_h);
    }
  }

  Project project_;  // before settings_, which ReadProjectYaml fills it
  ProjectYaml settings_;
  std::vector<PendingPosition> image_positions_;  // per image
  std::vector<PendingPosition> point_positions_;  // per ground point
};

}  // namespace

Project LoadProject(const std::string& yaml_path) {
  return ProjectLoader(yaml_path).Load();
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// A project's image folder read from EXIF/XMP, with ODM's geo.txt
// (docs/project-file.md, "Images without a GNSS/IMU file (EXIF/XMP)").
#include "io/exif_folder_reader.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"
#include "io/exif_reader.h"
#include "io/geo_file.h"

#include <glog/logging.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <tuple>

namespace aat {

namespace {

namespace fs = std::filesystem;

// The stochastic model of a drone folder read from EXIF/XMP, where the
// project does not give one (docs/project-file.md): consumer GNSS and
// gimbal/compass attitudes rather than the seed's survey-grade table 3.
// GNSS: DJI's hover accuracy specification (horizontal 1.5 m, vertical
// 0.5 m with the barometer); attitude: tilt of a stabilised gimbal 1 deg,
// heading from the magnetic compass 3 deg; image: half a pixel of the
// camera (SIFT keypoints on JPEGs).
constexpr double kExifGnssSigmaXyM = 1.5;
constexpr double kExifGnssSigmaZM = 0.5;
constexpr double kExifTiltSigmaDeg = 1.0;
constexpr double kExifHeadingSigmaDeg = 3.0;
constexpr double kExifImageSigmaPx = 0.5;

bool IsImageFileName(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) {
    return std::tolower(c);
  });
  return ext == ".jpg" || ext == ".jpeg";
}

class ExifFolderReader {
 public:
  ExifFolderReader(const ProjectYaml& settings,
                   Project* project,
                   std::vector<PendingPosition>* positions)
      : settings_(settings),
        project_(*project),
        image_positions_(*positions),
        transformer_(settings.crs.get()) {}

  void Read() {
    if (!settings_.geo_path.empty()) geo_ = ReadGeoEntries();
    geo_used_.assign(geo_ ? geo_->file.entries.size() : 0, false);
    const std::vector<fs::path> files = ListImages();
    cameras_from_exif_ = project_.cameras.empty();
    for (const fs::path& file : files) ReadImage(file);
    LogSources(static_cast<int>(files.size()));
    SetDefaultStochasticModel();
  }

 private:
  // The geo.txt entries by image name, with the file's CRS converter (null
  // when it is the project's).
  struct GeoEntries {
    GeoFile file;
    std::unique_ptr<CrsTransformer> own_crs;
    std::map<std::string, size_t> index_of_image;
  };

  GeoEntries ReadGeoEntries() {
    GeoEntries geo;
    geo.file = ReadGeoFile(settings_.geo_path);
    const GeoFile& file = geo.file;
    if (!transformer_) {
      ThrowInputError(file.path,
                      file.crs_line,
                      "crs",
                      "image positions from a geo file need a geodetic "
                      "project CRS, not local (" +
                          project_.path + ")");
    }
    if (file.crs != project_.crs) {
      try {
        geo.own_crs = std::make_unique<CrsTransformer>(file.crs);
      } catch (const std::invalid_argument& e) {
        ThrowInputError(file.path, file.crs_line, "crs", e.what());
      }
    }
    for (size_t i = 0; i < file.entries.size(); ++i) {
      geo.index_of_image.emplace(file.entries[i].image, i);
    }
    return geo;
  }

  // The position of a geo.txt entry; `exif` supplies the height when the
  // entry has no z.
  PendingPosition GeoPosition(const GeoEntries& geo,
                              const GeoFileEntry& entry,
                              const ImageMetadata& exif) {
    const std::string& path = geo.file.path;
    const CrsTransformer& file_crs = geo.own_crs ? *geo.own_crs : *transformer_;
    const Eigen::Vector3d& xyz = entry.position_in_crs;
    if (file_crs.is_geographic()) {
      if (std::abs(xyz.y()) > 90.0) {
        ThrowInputError(path,
                        entry.line,
                        "y",
                        "|latitude| must be <= 90 (x is the longitude)");
      }
      if (std::abs(xyz.x()) > 360.0) {
        ThrowInputError(path, entry.line, "x", "|longitude| must be <= 360");
      }
    }
    PendingPosition position;
    try {
      position.lat_lon_h = file_crs.GeodeticFromCrs(xyz);
      if (!entry.has_z) {
        if (!exif.lat_lon_h) {
          ThrowInputError(path,
                          entry.line,
                          "z",
                          "no z, and the image has no EXIF GPS altitude to "
                          "take it from");
        }
        position.lat_lon_h.z() = exif.lat_lon_h->z();
      }
      position.in_crs = !geo.own_crs && entry.has_z
                            ? xyz
                            : transformer_->CrsFromGeodetic(position.lat_lon_h);
    } catch (const std::invalid_argument& e) {
      ThrowInputError(path, entry.line, "x", e.what());
    }
    return position;
  }

  // R_b^n (roll, pitch, yaw) of a geo.txt attitude for the project's
  // mounting: the file's angles are those of the aerial mounting (geo_file.h);
  // with another `mounting` the same camera rotation R_c^n is expressed for
  // it, R_b^n = R_c^n (R_c^b0)^T.
  Eigen::Vector3d GeoAttitude(const GeoFileEntry& entry) const {
    const Eigen::Vector3d aerial =
        RollPitchYawFromGeoFile(*entry.yaw_pitch_roll_deg);
    if (!settings_.mounting_given) return aerial;
    const Eigen::Matrix3d nav_from_camera =
        RotationFromRollPitchYaw(aerial.x(), aerial.y(), aerial.z()) *
        DefaultBodyFromCameraMounting();
    return RollPitchYawFromRotation(Eigen::Matrix3d(
        nav_from_camera * project_.nominal_body_from_camera.transpose()));
  }

  // The JPEG files of the image folder, sorted by name (the image ids).
  std::vector<fs::path> ListImages() const {
    std::vector<fs::path> files;
    for (const fs::directory_entry& entry :
         fs::directory_iterator(project_.images_dir)) {
      if (entry.is_regular_file() && IsImageFileName(entry.path())) {
        files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      settings_.yaml.Fail(settings_.root["images"],
                          "images",
                          "no JPEG images in " + project_.images_dir);
    }
    return files;
  }

  void ReadImage(const fs::path& file) {
    const std::string path = file.string();
    const ImageMetadata metadata = ReadImageMetadata(path);
    Image image;
    image.image_id = static_cast<ImageId>(project_.images.size() + 1);
    image.name = file.filename().string();
    image.time_s = metadata.time_s.value_or(0.0);
    image.camera_id = CameraOf(metadata, path);
    PendingPosition position;
    if (metadata.lat_lon_h) position = ExifPosition(metadata, path, &image);
    const GeoFileEntry* geo_entry = nullptr;
    if (geo_) {
      const auto it = geo_->index_of_image.find(image.name);
      if (it != geo_->index_of_image.end()) {
        geo_used_[it->second] = true;
        geo_entry = &geo_->file.entries[it->second];
      }
    }
    if (geo_entry != nullptr) {
      position = GeoFilePosition(*geo_entry, metadata, &image);
    } else {
      ++position_sources_[metadata.position_source];
    }
    SetAttitude(geo_entry, metadata, path, &image);
    if (metadata.gps_img_direction_deg) ++num_heading_only_;
    if (metadata.orientation != 1) ++orientations_[metadata.orientation];
    if (const std::string note = ImageSizeNote(metadata); !note.empty()) {
      if (num_size_notes_++ == 0) first_size_note_ = image.name + ": " + note;
    }
    ++calibration_sources_[CalibrationSourceOf(metadata)];
    image.height_above_takeoff_m = metadata.relative_altitude_m;
    project_.images.push_back(image);
    image_positions_.push_back(position);
  }

  // Camera: one per distinct (model, focal length, sensor, size) when the
  // project has none; else the camera named like the EXIF model, else the
  // first.
  CameraId CameraOf(const ImageMetadata& metadata, const std::string& path) {
    if (cameras_from_exif_) {
      const std::optional<Camera> camera = CameraFromMetadata(metadata);
      if (!camera) {
        ThrowInputError(path,
                        0,
                        "Exif.Photo.FocalLength",
                        "focal length, image size or sensor size missing: "
                        "give `cameras` in the project");
      }
      const auto key = std::make_tuple(camera->name,
                                       camera->camera_constant_mm,
                                       camera->pixel_pitch_mm,
                                       camera->width_px,
                                       camera->height_px);
      auto it = exif_cameras_.find(key);
      if (it == exif_cameras_.end()) {
        Camera c = *camera;
        c.camera_id = static_cast<CameraId>(project_.cameras.size() + 1);
        project_.cameras[c.camera_id] = c;
        it = exif_cameras_.emplace(key, c.camera_id).first;
      }
      return it->second;
    }
    CameraId camera_id = settings_.first_camera_id;
    for (const auto& [id, camera] : project_.cameras) {
      if (!camera.name.empty() && camera.name == metadata.model) {
        camera_id = id;
        break;
      }
    }
    const Camera& camera = project_.cameras.at(camera_id);
    if (metadata.width_px > 0 && (metadata.width_px != camera.width_px ||
                                  metadata.height_px != camera.height_px)) {
      ThrowInputError(path,
                      0,
                      "image",
                      "image size " + std::to_string(metadata.width_px) + "x" +
                          std::to_string(metadata.height_px) +
                          " differs from camera " + std::to_string(camera_id) +
                          "'s " + std::to_string(camera.width_px) + "x" +
                          std::to_string(camera.height_px));
    }
    return camera_id;
  }

  // The GNSS position of the EXIF/XMP tags (metadata.lat_lon_h is set),
  // with the receiver's accuracy where the tags give it.
  PendingPosition ExifPosition(const ImageMetadata& metadata,
                               const std::string& path,
                               Image* image) {
    const std::string field =
        metadata.position_source == PositionSource::DJI_XMP
            ? "Xmp.drone-dji.GpsLatitude"
            : "Exif.GPSInfo.GPSLatitude";
    if (!transformer_) {
      ThrowInputError(path,
                      0,
                      field,
                      "GNSS positions from the images need a geodetic "
                      "project CRS, not local (" +
                          project_.path + ")");
    }
    PendingPosition position;
    position.lat_lon_h = *metadata.lat_lon_h;
    try {
      position.in_crs = transformer_->CrsFromGeodetic(position.lat_lon_h);
    } catch (const std::invalid_argument& e) {
      ThrowInputError(path, 0, field, e.what());
    }
    image->gnss_imu.has_position = true;
    image->gnss_imu.position_in_crs = position.in_crs;
    if (metadata.gnss_sigma_xy_m && metadata.gnss_sigma_z_m &&
        !settings_.gnss_sigma_given) {
      // The receiver's own estimate (Camera:GPSXYAccuracy/GPSZAccuracy)
      // replaces the consumer-grade default, not a stated model.
      image->gnss_imu.position_sigma_m =
          Eigen::Vector3d(*metadata.gnss_sigma_xy_m,
                          *metadata.gnss_sigma_xy_m,
                          *metadata.gnss_sigma_z_m);
      ++num_gnss_sigma_;
    }
    return position;
  }

  // geo.txt overrides the EXIF position, and with it the EXIF accuracy,
  // which described that position.
  PendingPosition GeoFilePosition(const GeoFileEntry& entry,
                                  const ImageMetadata& metadata,
                                  Image* image) {
    const PendingPosition position = GeoPosition(*geo_, entry, metadata);
    image->gnss_imu.has_position = true;
    image->gnss_imu.position_in_crs = position.in_crs;
    if (image->gnss_imu.position_sigma_m) --num_gnss_sigma_;
    image->gnss_imu.position_sigma_m.reset();
    if (entry.horizontal_accuracy_m) {
      // A per-image value: it overrides the project's model, as the
      // GNSS/IMU CSV's sigma columns do.
      image->gnss_imu.position_sigma_m =
          Eigen::Vector3d(*entry.horizontal_accuracy_m,
                          *entry.horizontal_accuracy_m,
                          *entry.vertical_accuracy_m);
      ++num_geo_sigmas_;
    }
    ++num_geo_positions_;
    if (!entry.has_z) ++num_geo_exif_heights_;
    return position;
  }

  // The attitude of the geo.txt entry, else of the EXIF/XMP tags.
  void SetAttitude(const GeoFileEntry* geo_entry,
                   const ImageMetadata& metadata,
                   const std::string& path,
                   Image* image) {
    if (geo_entry != nullptr && geo_entry->yaw_pitch_roll_deg) {
      image->gnss_imu.roll_pitch_yaw_rad = GeoAttitude(*geo_entry);
      image->gnss_imu.has_attitude = true;
      ++num_geo_attitudes_;
      return;
    }
    const std::optional<MetadataAttitude> attitude =
        AttitudeFromMetadata(metadata);
    if (!attitude) return;
    // One source for the whole folder: a mixture (gimbal angles in some
    // images, airframe angles in others) would mean different frames.
    if (attitude_source_ && *attitude_source_ != attitude->source) {
      ThrowInputError(path,
                      0,
                      "attitude",
                      std::string(AttitudeSourceName(attitude->source)) +
                          " here, " + AttitudeSourceName(*attitude_source_) +
                          " in an earlier image: all images of a folder "
                          "must carry the same attitude tags");
    }
    attitude_source_ = attitude->source;
    // With a `mounting` the vendor's own angles apply (e.g. dji_gimbal);
    // else the same camera rotation as a body with the aerial mounting
    // (exif_reader.h, AttitudeFromMetadata).
    image->gnss_imu.roll_pitch_yaw_rad =
        settings_.mounting_given ? attitude->vendor_roll_pitch_yaw_rad
                                 : attitude->aerial_roll_pitch_yaw_rad;
    image->gnss_imu.has_attitude = true;
    ++num_attitudes_;
  }

  // Once per folder: which tags each value came from.
  void LogSources(int n) const {
    std::string positions = geo_ ? "geo file in " +
                                       std::to_string(num_geo_positions_) +
                                       " of " + std::to_string(n)
                                 : "";
    for (const auto& [source, count] : position_sources_) {
      if (!positions.empty()) positions += ", ";
      positions += std::string(PositionSourceName(source)) + " in " +
                   std::to_string(count) + " of " + std::to_string(n);
    }
    std::string calibrations;
    for (const auto& [source, count] : calibration_sources_) {
      if (!calibrations.empty()) calibrations += ", ";
      calibrations +=
          source + " in " + std::to_string(count) + " of " + std::to_string(n);
    }
    if (geo_) LogGeoFile(n);
    if (num_size_notes_ > 0) {
      LOG(WARNING) << project_.images_dir << ": the EXIF image size differs "
                   << "from the stored pixel grid in " << num_size_notes_
                   << " of " << n << " images (resized?), e.g. "
                   << first_size_note_ << "; the cameras use the stored grid";
    }
    for (const auto& [orientation, count] : orientations_) {
      LOG(INFO) << project_.images_dir << ": EXIF Orientation " << orientation
                << " in " << count << " of " << n
                << " images, not applied: pixel coordinates refer to the "
                   "stored (un-rotated) grid, and so does the camera";
    }
    LOG(INFO) << project_.images_dir << ": attitude: "
              << (attitude_source_ ? AttitudeSourceName(*attitude_source_)
                                   : "none")
              << " in " << num_attitudes_ << " of " << n << " images"
              << (geo_ ? ", geo file yaw/pitch/roll in " +
                             std::to_string(num_geo_attitudes_)
                       : "")
              << "; position: " << positions
              << "; GNSS sigma: Camera:GPSXY/ZAccuracy in " << num_gnss_sigma_
              << " of " << n
              << "; heading-only EXIF GPSImgDirection (not used) in "
              << num_heading_only_ << " of " << n << "; camera: "
              << (cameras_from_exif_ ? calibrations : "from the project");
  }

  // What the geo file gave, and its entries that name no image.
  void LogGeoFile(int n) const {
    std::string unknown;
    int num_unknown = 0;
    for (size_t i = 0; i < geo_used_.size(); ++i) {
      if (geo_used_[i]) continue;
      if (num_unknown++ < 3) {
        unknown += (unknown.empty() ? "" : ", ") + geo_->file.entries[i].image +
                   " (line " + std::to_string(geo_->file.entries[i].line) + ")";
      }
    }
    LOG(INFO) << geo_->file.path << " (" << geo_->file.crs << "): position in "
              << num_geo_positions_ << " of " << n
              << " images (the others keep their EXIF/XMP; height from "
                 "EXIF in "
              << num_geo_exif_heights_ << "), yaw/pitch/roll in "
              << num_geo_attitudes_ << " (all-zero placeholders: "
              << geo_->file.num_zero_angle_placeholders
              << "), horizontal/vertical accuracy in " << num_geo_sigmas_;
    if (num_unknown > 0) {
      LOG(WARNING) << geo_->file.path << ": " << num_unknown
                   << " entries name no image of " << project_.images_dir
                   << ", ignored: " << unknown
                   << (num_unknown > 3 ? ", ..." : "");
    }
  }

  // Consumer-grade defaults where the project gives no stochastic model.
  void SetDefaultStochasticModel() {
    if (!settings_.gnss_sigma_given) {
      project_.stochastic.gnss_sigma_m = Eigen::Vector3d(
          kExifGnssSigmaXyM, kExifGnssSigmaXyM, kExifGnssSigmaZM);
    }
    if (!settings_.imu_sigma_given) {
      project_.stochastic.imu_sigma_rad =
          Eigen::Vector3d(DegToRad(kExifTiltSigmaDeg),
                          DegToRad(kExifTiltSigmaDeg),
                          DegToRad(kExifHeadingSigmaDeg));
    }
    if (!settings_.image_sigma_given) {
      // The smallest pixel of the images' cameras.
      double pitch_mm = 0.0;
      for (const Image& image : project_.images) {
        const double p = project_.cameras.at(image.camera_id).pixel_pitch_mm;
        if (pitch_mm == 0.0 || p < pitch_mm) pitch_mm = p;
      }
      project_.stochastic.image_sigma_mm = kExifImageSigmaPx * pitch_mm;
    }
  }

  const ProjectYaml& settings_;
  Project& project_;
  std::vector<PendingPosition>& image_positions_;  // per image
  const CrsTransformer* transformer_;              // null for `local`
  std::optional<GeoEntries> geo_;                  // geo.txt, if any
  std::vector<bool> geo_used_;  // per geo.txt entry: names an image
  bool cameras_from_exif_ = false;
  std::map<std::tuple<std::string, double, double, int, int>, CameraId>
      exif_cameras_;
  // Tallies for LogSources.
  int num_geo_positions_ = 0, num_geo_attitudes_ = 0, num_geo_sigmas_ = 0;
  int num_geo_exif_heights_ = 0;
  std::map<int, int> orientations_;  // EXIF Orientation != 1 -> count
  int num_size_notes_ = 0;
  std::string first_size_note_;
  std::optional<AttitudeSource> attitude_source_;  // all images agree
  std::map<PositionSource, int> position_sources_;
  std::map<std::string, int> calibration_sources_;
  int num_attitudes_ = 0, num_gnss_sigma_ = 0, num_heading_only_ = 0;
};

}  // namespace

// ODM's project layout (project/images and project/geo.txt): a geo.txt in
// the image folder, else in its parent, is used when the project names
// none (`geo: none` turns the search off). OpenSfM/ODM's image_groups.txt
// is noted, not used: it assigns images to split-merge submodels (ODM's
// --split-image-groups), not to cameras.
void FindGeoFileBesideImages(const Project& project, std::string* geo_path) {
  fs::path images = fs::path(project.images_dir).lexically_normal();
  if (images.filename().empty()) images = images.parent_path();
  const fs::path folders[2] = {images, images.parent_path()};
  for (const fs::path& folder : folders) {
    const fs::path geo = folder / "geo.txt";
    if (geo_path->empty() && fs::is_regular_file(geo)) {
      *geo_path = geo.string();
      LOG(INFO) << project.path << ": using the image geolocation file "
                << *geo_path
                << " (ODM geo.txt beside the images; `geo: none` ignores "
                   "it)";
    }
    const fs::path groups = folder / "image_groups.txt";
    if (fs::is_regular_file(groups)) {
      LOG(INFO) << groups.string()
                << ": not used (OpenSfM/ODM split-merge submodel groups, "
                   "not camera groups; cameras come from EXIF or "
                   "`cameras`)";
    }
  }
}

void ReadImagesFromExif(const ProjectYaml& settings,
                        Project* project,
                        std::vector<PendingPosition>* positions) {
  ExifFolderReader(settings, project, positions).Read();
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "io/exif_reader.h"

#include "core/logging.h"
#include "core/rotation.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/xmp_metadata.h"

#include <exiv2/exiv2.hpp>
#include <glog/logging.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <mutex>
#include <utility>
#include <vector>

namespace aat {

namespace {

// Exiv2 0.27 hands out std::auto_ptr, deprecated in C++17.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"

void InitializeExiv2() {
  static std::once_flag once;
  std::call_once(once, []() {
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
    Exiv2::XmpParser::initialize();
  });
}

const Exiv2::Exifdatum* FindExif(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  return it == exif.end() ? nullptr : &*it;
}

// A positive finite rational/number tag, or std::nullopt when absent or 0/0.
std::optional<double> ExifNumber(const std::string& path,
                                 const Exiv2::ExifData& exif,
                                 const char* key,
                                 long index = 0) {
  const Exiv2::Exifdatum* datum = FindExif(exif, key);
  if (datum == nullptr || datum->count() <= index) return std::nullopt;
  const Exiv2::Rational r = datum->toRational(index);
  if (datum->typeId() == Exiv2::unsignedRational ||
      datum->typeId() == Exiv2::signedRational) {
    if (r.second == 0) return std::nullopt;
    return static_cast<double>(r.first) / r.second;
  }
  const double value = datum->toFloat(index);
  if (!std::isfinite(value)) ThrowInputError(path, 0, key, "not a number");
  return value;
}

std::string ExifString(const Exiv2::ExifData& exif, const char* key) {
  const Exiv2::Exifdatum* datum = FindExif(exif, key);
  if (datum == nullptr) return "";
  std::string text = datum->toString();
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) {
    text.pop_back();
  }
  return text;
}

// Degrees from a GPS (deg, min, sec) rational triple and its N/S/E/W ref.
std::optional<double> GpsAngle(const std::string& path,
                               const Exiv2::ExifData& exif,
                               const char* key,
                               const char* ref_key,
                               char negative_ref) {
  const Exiv2::Exifdatum* datum = FindExif(exif, key);
  if (datum == nullptr) return std::nullopt;
  if (datum->count() != 3) ThrowInputError(path, 0, key, "expected 3 values");
  double dms[3];
  for (long i = 0; i < 3; ++i) {
    const std::optional<double> v = ExifNumber(path, exif, key, i);
    if (!v) ThrowInputError(path, 0, key, "malformed rational");
    dms[i] = *v;
  }
  double angle = dms[0] + dms[1] / 60.0 + dms[2] / 3600.0;
  const std::string ref = ExifString(exif, ref_key);
  if (!ref.empty() && ref[0] == negative_ref) angle = -angle;
  return angle;
}

// Days from 1970-01-01 to y-m-d (H. Hinnant's days_from_civil).
long long DaysFromCivil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

}  // namespace

std::optional<double> SecondsFromExifDateTime(const std::string& text) {
  // "YYYY:MM:DD HH:MM:SS", 19 characters.
  if (text.size() < 19 || text[4] != ':' || text[7] != ':' || text[10] != ' ' ||
      text[13] != ':' || text[16] != ':') {
    return std::nullopt;
  }
  long long parts[6];
  const int offsets[6] = {0, 5, 8, 11, 14, 17};
  const int lengths[6] = {4, 2, 2, 2, 2, 2};
  for (int i = 0; i < 6; ++i) {
    if (!ParseInteger(text.substr(offsets[i], lengths[i]), &parts[i]) ||
        parts[i] < 0) {
      return std::nullopt;
    }
  }
  if (parts[1] < 1 || parts[1] > 12 || parts[2] < 1 || parts[2] > 31 ||
      parts[3] > 23 || parts[4] > 59 || parts[5] > 60) {
    return std::nullopt;
  }
  const long long days = DaysFromCivil(parts[0],
                                       static_cast<unsigned>(parts[1]),
                                       static_cast<unsigned>(parts[2]));
  return static_cast<double>(days * 86400 + parts[3] * 3600 + parts[4] * 60 +
                             parts[5]);
}

ImageMetadata ReadImageMetadata(const std::string& path) {
  InitializeExiv2();
  ImageMetadata metadata;
  metadata.path = path;
  Exiv2::Image::AutoPtr image;
  try {
    image = Exiv2::ImageFactory::open(path);
    if (image.get() == nullptr) {
      ThrowInputError(path, 0, "image", "cannot open the image");
    }
    image->readMetadata();
  } catch (const Exiv2::AnyError& e) {
    ThrowInputError(path,
                    0,
                    "image",
                    std::string("cannot read the image metadata: ") + e.what());
  }
  const Exiv2::ExifData& exif = image->exifData();
  const Exiv2::XmpData& xmp = image->xmpData();
  const std::string& packet = image->xmpPacket();

  try {
    metadata.make = ExifString(exif, "Exif.Image.Make");
    metadata.model = ExifString(exif, "Exif.Image.Model");
    const auto width = ExifNumber(path, exif, "Exif.Photo.PixelXDimension");
    const auto height = ExifNumber(path, exif, "Exif.Photo.PixelYDimension");
    if (width && height && *width >= 1.0 && *height >= 1.0) {
      metadata.exif_width_px = static_cast<int>(std::lround(*width));
      metadata.exif_height_px = static_cast<int>(std::lround(*height));
    }
    // The stored grid: Exiv2 takes pixelWidth/Height of a JPEG from its SOF
    // marker while reading the metadata, without decoding; they are 0 for a
    // file without one.
    if (image->pixelWidth() > 0 && image->pixelHeight() > 0) {
      metadata.width_px = image->pixelWidth();
      metadata.height_px = image->pixelHeight();
    } else {
      metadata.width_px = metadata.exif_width_px;
      metadata.height_px = metadata.exif_height_px;
    }
    if (const auto orientation =
            ExifNumber(path, exif, "Exif.Image.Orientation")) {
      metadata.orientation = static_cast<int>(std::lround(*orientation));
    }
    metadata.focal_length_mm = ExifNumber(path, exif, "Exif.Photo.FocalLength");
    metadata.focal_length_35mm_mm =
        ExifNumber(path, exif, "Exif.Photo.FocalLengthIn35mmFilm");
    if (metadata.focal_length_mm && !(*metadata.focal_length_mm > 0.0)) {
      metadata.focal_length_mm.reset();
    }
    if (metadata.focal_length_35mm_mm &&
        !(*metadata.focal_length_35mm_mm > 0.0)) {
      metadata.focal_length_35mm_mm.reset();
    }
    // FocalPlaneXResolution: pixels per unit; unit 2 = inch, 3 = cm, 4 = mm.
    const auto resolution =
        ExifNumber(path, exif, "Exif.Photo.FocalPlaneXResolution");
    if (resolution && *resolution > 0.0) {
      const auto unit =
          ExifNumber(path, exif, "Exif.Photo.FocalPlaneResolutionUnit");
      const int code = unit ? static_cast<int>(*unit) : 2;
      const double mm_per_unit =
          code == 3 ? 10.0 : (code == 4 ? 1.0 : (code == 5 ? 1e-3 : 25.4));
      metadata.focal_plane_pixel_pitch_mm = mm_per_unit / *resolution;
    }

    const auto lat = GpsAngle(path,
                              exif,
                              "Exif.GPSInfo.GPSLatitude",
                              "Exif.GPSInfo.GPSLatitudeRef",
                              'S');
    const auto lon = GpsAngle(path,
                              exif,
                              "Exif.GPSInfo.GPSLongitude",
                              "Exif.GPSInfo.GPSLongitudeRef",
                              'W');
    const XmpIndex xmp_index(path, xmp, packet);
    ReadVendorXmp(path, xmp_index, &metadata);

    std::optional<double> altitude =
        ExifNumber(path, exif, "Exif.GPSInfo.GPSAltitude");
    if (altitude) {
      const auto altitude_ref =
          ExifNumber(path, exif, "Exif.GPSInfo.GPSAltitudeRef");
      if (altitude_ref && *altitude_ref == 1.0) *altitude = -*altitude;
    } else if (metadata.dji_absolute_altitude_m) {
      altitude = metadata.dji_absolute_altitude_m;
    } else {
      altitude = metadata.sensefly_altitude_wgs84_m;
    }
    if (lat && lon) {
      if (std::abs(*lat) > 90.0 || std::abs(*lon) > 180.0) {
        ThrowInputError(path,
                        0,
                        "Exif.GPSInfo.GPSLatitude",
                        "position outside the valid range");
      }
      metadata.lat_lon_h = Eigen::Vector3d(*lat, *lon, altitude.value_or(0.0));
      metadata.position_source = PositionSource::EXIF_GPS;
    } else if (const auto dji = DjiXmpLatLon(path, xmp_index)) {
      metadata.lat_lon_h = Eigen::Vector3d(
          dji->x(), dji->y(), metadata.dji_absolute_altitude_m.value_or(0.0));
      metadata.position_source = PositionSource::DJI_XMP;
    }

    // GPSImgDirection: degrees from true ('T', the default) or magnetic
    // ('M') north.
    metadata.gps_img_direction_deg =
        ExifNumber(path, exif, "Exif.GPSInfo.GPSImgDirection");
    if (metadata.gps_img_direction_deg) {
      if (!(*metadata.gps_img_direction_deg >= 0.0 &&
            *metadata.gps_img_direction_deg <= 360.0)) {
        ThrowInputError(
            path, 0, "Exif.GPSInfo.GPSImgDirection", "outside [0, 360] deg");
      }
      const std::string ref =
          ExifString(exif, "Exif.GPSInfo.GPSImgDirectionRef");
      if (!ref.empty() && ref[0] != 'T' && ref[0] != 'M') {
        ThrowInputError(path,
                        0,
                        "Exif.GPSInfo.GPSImgDirectionRef",
                        "'" + ref + "' is neither T (true) nor M (magnetic)");
      }
      metadata.gps_img_direction_magnetic = !ref.empty() && ref[0] == 'M';
    }

    const std::string date = ExifString(exif, "Exif.Photo.DateTimeOriginal");
    if (!date.empty()) {
      metadata.time_s = SecondsFromExifDateTime(date);
      if (!metadata.time_s) {
        ThrowInputError(path,
                        0,
                        "Exif.Photo.DateTimeOriginal",
                        "'" + date + "' is not YYYY:MM:DD HH:MM:SS");
      }
      const std::string subsec =
          ExifString(exif, "Exif.Photo.SubSecTimeOriginal");
      long long digits = 0;
      if (!subsec.empty() && ParseInteger(subsec, &digits) && digits >= 0) {
        *metadata.time_s +=
            digits / std::pow(10.0, static_cast<double>(subsec.size()));
      }
    }
  } catch (const Exiv2::AnyError& e) {
    ThrowInputError(
        path, 0, "image", std::string("malformed metadata: ") + e.what());
  }
  return metadata;
}

#pragma GCC diagnostic pop

const char* AttitudeSourceName(AttitudeSource source) {
  switch (source) {
    case AttitudeSource::NONE:
      return "none";
    case AttitudeSource::DJI_GIMBAL:
      return "DJI drone-dji:Gimbal*Degree";
    case AttitudeSource::DJI_FLIGHT:
      return "DJI drone-dji:Flight*Degree";
    case AttitudeSource::PIX4D_CAMERA:
      return "Pix4D Camera:Roll/Pitch/Yaw";
    case AttitudeSource::SENSEFLY_CAMERA:
      return "senseFly Camera:Roll/Pitch/Yaw";
    case AttitudeSource::SENSEFLY_PLATFORM:
      return "senseFly sensefly:RollAngle/PitchAngle/Heading";
  }
  return "unknown";
}

const char* PositionSourceName(PositionSource source) {
  switch (source) {
    case PositionSource::NONE:
      return "none";
    case PositionSource::EXIF_GPS:
      return "EXIF GPS";
    case PositionSource::DJI_XMP:
      return "DJI drone-dji:GpsLatitude/GpsLongitude";
  }
  return "unknown";
}

Eigen::Matrix3d DjiGimbalFromCamera() {
  Eigen::Matrix3d r;
  r << 0, 0, -1,  //
      1, 0, 0,    //
      0, -1, 0;
  return r;
}

std::optional<MetadataAttitude> AttitudeFromMetadata(
    const ImageMetadata& metadata) {
  MetadataAttitude attitude;
  Eigen::Vector3d rpy_deg;
  if (metadata.gimbal_roll_pitch_yaw_deg) {
    attitude.source = AttitudeSource::DJI_GIMBAL;
    rpy_deg = *metadata.gimbal_roll_pitch_yaw_deg;
  } else if (metadata.camera_roll_pitch_yaw_deg) {
    attitude.source = metadata.camera_namespace;
    rpy_deg = *metadata.camera_roll_pitch_yaw_deg;
    // ODM's "Sensefly roll flip" (opendm/photo.py): senseFly cameras write
    // the roll with the opposite sign.
    std::string make = metadata.make;
    for (char& c : make) c = static_cast<char>(std::tolower(c));
    if (attitude.source == AttitudeSource::SENSEFLY_CAMERA ||
        make == "sensefly") {
      rpy_deg.x() = -rpy_deg.x();
    }
  } else if (metadata.sensefly_roll_pitch_heading_deg) {
    attitude.source = AttitudeSource::SENSEFLY_PLATFORM;
    rpy_deg = *metadata.sensefly_roll_pitch_heading_deg;
  } else if (metadata.flight_roll_pitch_yaw_deg) {
    attitude.source = AttitudeSource::DJI_FLIGHT;
    rpy_deg = *metadata.flight_roll_pitch_yaw_deg;
  } else {
    return std::nullopt;
  }
  const Eigen::Vector3d rpy(
      DegToRad(rpy_deg.x()), DegToRad(rpy_deg.y()), DegToRad(rpy_deg.z()));
  attitude.vendor_roll_pitch_yaw_rad = rpy;
  // Wrap yaw to (-pi, pi] (Sequoia files mix -27 and 330.8 deg).
  attitude.vendor_roll_pitch_yaw_rad.z() =
      std::atan2(std::sin(rpy.z()), std::cos(rpy.z()));
  const Eigen::Matrix3d nav_from_vendor =
      RotationFromRollPitchYaw(rpy.x(), rpy.y(), rpy.z());
  if (attitude.source == AttitudeSource::DJI_GIMBAL) {
    // R_b^n(aerial) = R_g^n R_c^g (R_c^b0)^T.
    const Eigen::Matrix3d nav_from_body =
        nav_from_vendor * DjiGimbalFromCamera() *
        DefaultBodyFromCameraMounting().transpose();
    attitude.aerial_roll_pitch_yaw_rad =
        RollPitchYawFromRotation(nav_from_body);
  } else {
    attitude.aerial_roll_pitch_yaw_rad = attitude.vendor_roll_pitch_yaw_rad;
  }
  return attitude;
}

namespace {

enum class CalibrationChoice { EXIF, PIX4D, DJI_DEWARP };

// Pixel pitch (mm) of CameraFromMetadata on the stored grid, 0 when
// unknown.
double PixelPitchMm(const ImageMetadata& metadata) {
  if (metadata.focal_plane_pixel_pitch_mm) {
    return *metadata.focal_plane_pixel_pitch_mm *
           ExifPixelsPerImagePixel(metadata);
  }
  const int long_side_px = std::max(metadata.width_px, metadata.height_px);
  if (metadata.focal_length_mm && metadata.focal_length_35mm_mm &&
      long_side_px > 0) {
    // OpenSfM (exif.py) normalises the 35 mm equivalent by 36 mm, the long
    // side of the frame, and its focal ratio by the image's long side.
    const double sensor_long_side_mm =
        36.0 * *metadata.focal_length_mm / *metadata.focal_length_35mm_mm;
    return sensor_long_side_mm / long_side_px;
  }
  return 0.0;
}

// Which calibration seeds the camera; a factory calibration whose focal
// length is more than 10% from EXIF's (a wrong record or one for another
// image size) is not used.
CalibrationChoice ChooseCalibration(const ImageMetadata& metadata,
                                    double pitch_mm,
                                    std::string* why_not) {
  const double f_mm = metadata.focal_length_mm.value_or(0.0);
  const auto near_exif = [f_mm](double c_mm) {
    return std::abs(c_mm - f_mm) <= 0.1 * f_mm;
  };
  if (metadata.pix4d_calibration &&
      metadata.pix4d_calibration->focal_length_mm) {
    const double c = *metadata.pix4d_calibration->focal_length_mm;
    if (near_exif(c)) return CalibrationChoice::PIX4D;
    *why_not = "Camera:PerspectiveFocalLength " + std::to_string(c) +
               " mm is more than 10% from the EXIF focal length";
  }
  if (metadata.dji_dewarp) {
    // DewarpData is in pixels of the EXIF size.
    const Eigen::Vector2d& f = metadata.dji_dewarp->focal_length_px;
    const double c =
        0.5 * (f.x() + f.y()) * pitch_mm / ExifPixelsPerImagePixel(metadata);
    if (std::abs(f.x() - f.y()) > 0.01 * f.x()) {
      *why_not = "DewarpData fx and fy differ by more than 1%";
    } else if (!near_exif(c)) {
      *why_not = "DewarpData focal length " + std::to_string(c) +
                 " mm is more than 10% from the EXIF focal length";
    } else {
      return CalibrationChoice::DJI_DEWARP;
    }
  }
  return CalibrationChoice::EXIF;
}

}  // namespace

namespace {

// How the stored grid relates to the EXIF size.
enum class SizeRelation { EQUAL, SCALED, TRANSPOSED, OTHER };

SizeRelation RelateSizes(const ImageMetadata& metadata) {
  const int w = metadata.width_px, h = metadata.height_px;
  const int ew = metadata.exif_width_px, eh = metadata.exif_height_px;
  if (w <= 0 || h <= 0 || ew <= 0 || eh <= 0 || (w == ew && h == eh)) {
    return SizeRelation::EQUAL;
  }
  // The same aspect ratio to the rounding of a resize (a pixel either way).
  const auto proportional = [](int a, int b, int c, int d) {
    return std::abs(static_cast<double>(a) * d - static_cast<double>(b) * c) <=
           std::max(a, b) + std::max(c, d);
  };
  if (proportional(w, h, ew, eh)) return SizeRelation::SCALED;
  if (proportional(w, h, eh, ew)) return SizeRelation::TRANSPOSED;
  return SizeRelation::OTHER;
}

}  // namespace

double ExifPixelsPerImagePixel(const ImageMetadata& metadata) {
  switch (RelateSizes(metadata)) {
    case SizeRelation::EQUAL:
      return 1.0;
    case SizeRelation::TRANSPOSED:
      return static_cast<double>(metadata.exif_height_px) / metadata.width_px;
    case SizeRelation::SCALED:
    case SizeRelation::OTHER:
      break;
  }
  return static_cast<double>(metadata.exif_width_px) / metadata.width_px;
}

std::string ImageSizeNote(const ImageMetadata& metadata) {
  const SizeRelation relation = RelateSizes(metadata);
  if (relation == SizeRelation::EQUAL) return "";
  std::string note =
      "EXIF PixelX/YDimension " + std::to_string(metadata.exif_width_px) + "x" +
      std::to_string(metadata.exif_height_px) +
      " differs from the stored grid " + std::to_string(metadata.width_px) +
      "x" + std::to_string(metadata.height_px);
  if (relation == SizeRelation::TRANSPOSED) {
    note += " (transposed: pixels rotated by software)";
  } else if (relation == SizeRelation::OTHER) {
    note += " (another aspect ratio: cropped? scaled by the width)";
  }
  if (metadata.focal_plane_pixel_pitch_mm) {
    note += "; FocalPlaneXResolution pixel pitch x " +
            FormatDouble(ExifPixelsPerImagePixel(metadata));
  }
  return note;
}

std::string CalibrationSourceOf(const ImageMetadata& metadata) {
  std::string why_not;
  switch (ChooseCalibration(metadata, PixelPitchMm(metadata), &why_not)) {
    case CalibrationChoice::PIX4D:
      return "Pix4D Camera:Perspective*";
    case CalibrationChoice::DJI_DEWARP:
      return "DJI DewarpData";
    case CalibrationChoice::EXIF:
      break;
  }
  return "EXIF focal length";
}

std::optional<Camera> CameraFromMetadata(const ImageMetadata& metadata) {
  if (!metadata.focal_length_mm || metadata.width_px <= 0 ||
      metadata.height_px <= 0) {
    return std::nullopt;
  }
  const double p = PixelPitchMm(metadata);
  if (!(p > 0.0)) return std::nullopt;
  Camera camera;
  camera.name = metadata.model;
  camera.camera_constant_mm = *metadata.focal_length_mm;
  camera.pixel_pitch_mm = p;
  camera.width_px = metadata.width_px;
  camera.height_px = metadata.height_px;
  camera.nominal = true;
  if (metadata.line_readout_time_ns) {
    // Per row, in ns (exif_reader.h), times the rows of the stored grid.
    camera.rolling_shutter_readout_s =
        *metadata.line_readout_time_ns * 1e-9 * metadata.height_px;
  }
  std::string why_not;
  const CalibrationChoice choice = ChooseCalibration(metadata, p, &why_not);
  if (!why_not.empty()) {
    LOG(WARNING) << metadata.path
                 << ": factory calibration not used: " << why_not;
  }
  const double w = camera.WidthMm(), h = camera.HeightMm();
  if (choice == CalibrationChoice::PIX4D) {
    const Pix4dCalibration& pix4d = *metadata.pix4d_calibration;
    camera.camera_constant_mm = *pix4d.focal_length_mm;
    if (pix4d.principal_point_mm) {
      // From the top-left corner, y down, to the image centre, y' up.
      camera.principal_point_mm =
          Eigen::Vector2d(pix4d.principal_point_mm->x() - 0.5 * w,
                          0.5 * h - pix4d.principal_point_mm->y());
    }
    if (pix4d.r1_r2_r3_t1_t2) {
      const Eigen::Matrix<double, 5, 1>& d = *pix4d.r1_r2_r3_t1_t2;
      camera.k1 = d[0];
      camera.k2 = d[1];
      camera.k3 = d[2];
      // OpenCV's (p1, p2) = (T1, T2); core/camera.h: p1 = p2_cv, p2 = -p1_cv.
      camera.p1 = d[4];
      camera.p2 = -d[3];
    }
  } else if (choice == CalibrationChoice::DJI_DEWARP) {
    const DjiDewarpData& dewarp = *metadata.dji_dewarp;
    const double p_exif = p / ExifPixelsPerImagePixel(metadata);
    camera.camera_constant_mm =
        0.5 * (dewarp.focal_length_px.x() + dewarp.focal_length_px.y()) *
        p_exif;
    camera.principal_point_mm =
        Eigen::Vector2d(dewarp.principal_point_offset_px.x() * p_exif,
                        -dewarp.principal_point_offset_px.y() * p_exif);
    camera.k1 = dewarp.k1;
    camera.k2 = dewarp.k2;
    camera.k3 = dewarp.k3;
    camera.p1 = dewarp.p2;
    camera.p2 = -dewarp.p1;
  }
  return camera;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "io/exif_reader.h"

#include <cmath>
#include <exiv2/exiv2.hpp>
#include <mutex>

#include "core/logging.h"
#include "io/csv.h"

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

// A DJI XMP value: first from Exiv2's parsed XMP, else (older Exiv2 builds
// without the namespace) from the raw packet text `drone-dji:Name="value"`.
std::optional<double> DjiXmpNumber(const std::string& path,
                                   const Exiv2::XmpData& xmp,
                                   const std::string& packet,
                                   const std::string& name) {
  std::string text;
  const auto it = xmp.findKey(Exiv2::XmpKey("Xmp.drone-dji." + name));
  if (it != xmp.end()) {
    text = it->toString();
  } else {
    const std::string needle = "drone-dji:" + name + "=\"";
    const size_t start = packet.find(needle);
    if (start == std::string::npos) return std::nullopt;
    const size_t begin = start + needle.size();
    const size_t end = packet.find('"', begin);
    if (end == std::string::npos) return std::nullopt;
    text = packet.substr(begin, end - begin);
  }
  double value = 0.0;
  if (!ParseFiniteDouble(text, &value)) {
    ThrowInputError(path,
                    0,
                    "Xmp.drone-dji." + name,
                    "'" + text + "' is not a finite number");
  }
  return value;
}

std::optional<Eigen::Vector3d> DjiRollPitchYaw(const std::string& path,
                                               const Exiv2::XmpData& xmp,
                                               const std::string& packet,
                                               const std::string& prefix) {
  const auto roll = DjiXmpNumber(path, xmp, packet, prefix + "RollDegree");
  const auto pitch = DjiXmpNumber(path, xmp, packet, prefix + "PitchDegree");
  const auto yaw = DjiXmpNumber(path, xmp, packet, prefix + "YawDegree");
  if (!roll && !pitch && !yaw) return std::nullopt;
  if (!roll || !pitch || !yaw) {
    ThrowInputError(path,
                    0,
                    "Xmp.drone-dji." + prefix + "*Degree",
                    "roll, pitch and yaw must all be present");
  }
  return Eigen::Vector3d(*roll, *pitch, *yaw);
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
    metadata.width_px =
        width ? static_cast<int>(std::lround(*width)) : image->pixelWidth();
    metadata.height_px =
        height ? static_cast<int>(std::lround(*height)) : image->pixelHeight();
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
    if (lat && lon) {
      double altitude =
          ExifNumber(path, exif, "Exif.GPSInfo.GPSAltitude").value_or(0.0);
      const auto altitude_ref =
          ExifNumber(path, exif, "Exif.GPSInfo.GPSAltitudeRef");
      if (altitude_ref && *altitude_ref == 1.0) altitude = -altitude;
      if (std::abs(*lat) > 90.0 || std::abs(*lon) > 180.0) {
        ThrowInputError(path,
                        0,
                        "Exif.GPSInfo.GPSLatitude",
                        "position outside the valid range");
      }
      metadata.lat_lon_h = Eigen::Vector3d(*lat, *lon, altitude);
    }

    metadata.gimbal_roll_pitch_yaw_deg =
        DjiRollPitchYaw(path, xmp, packet, "Gimbal");
    metadata.flight_roll_pitch_yaw_deg =
        DjiRollPitchYaw(path, xmp, packet, "Flight");
    metadata.relative_altitude_m =
        DjiXmpNumber(path, xmp, packet, "RelativeAltitude");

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

std::optional<Camera> CameraFromMetadata(const ImageMetadata& metadata) {
  if (!metadata.focal_length_mm || metadata.width_px <= 0 ||
      metadata.height_px <= 0) {
    return std::nullopt;
  }
  Camera camera;
  camera.name = metadata.model;
  camera.camera_constant_mm = *metadata.focal_length_mm;
  camera.width_px = metadata.width_px;
  camera.height_px = metadata.height_px;
  camera.nominal = true;
  if (metadata.focal_plane_pixel_pitch_mm) {
    camera.pixel_pitch_mm = *metadata.focal_plane_pixel_pitch_mm;
  } else if (metadata.focal_length_35mm_mm) {
    // OpenSfM (exif.py) takes the 35 mm equivalent on the frame width.
    const double sensor_width_mm =
        36.0 * *metadata.focal_length_mm / *metadata.focal_length_35mm_mm;
    camera.pixel_pitch_mm = sensor_width_mm / metadata.width_px;
  } else {
    return std::nullopt;
  }
  return camera;
}

}  // namespace aat

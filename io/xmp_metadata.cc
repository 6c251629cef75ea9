// SPDX-License-Identifier: BSD-3-Clause
// The XMP of an image (io/xmp_metadata.h): property lookup by namespace, and
// the vendors' properties (DJI, Pix4D's and senseFly's Camera namespaces,
// senseFly) mapped onto ImageMetadata.
#include "io/xmp_metadata.h"

#include "core/logging.h"
#include "io/csv.h"

#include <cmath>
#include <utility>

namespace aat {

namespace {

// Exiv2 0.27 hands out std::auto_ptr, deprecated in C++17.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"

constexpr char kDjiNs[] = "http://www.dji.com/drone-dji/1.0/";
constexpr char kPix4dNs[] = "http://pix4d.com/camera/1.0/";
constexpr char kSenseflyCameraNs[] = "http://ns.sensefly.com/Camera/1.0/";
constexpr char kSenseflyNs[] = "http://ns.sensefly.com/sensefly/1.0/";

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

// A number as XMP writers store it: decimal, or a rational "a/b".
bool ParseXmpNumber(const std::string& text, double* value) {
  const std::string t = Trim(text);
  const size_t slash = t.find('/');
  if (slash == std::string::npos) return ParseFiniteDouble(t, value);
  double num = 0.0, den = 0.0;
  if (!ParseFiniteDouble(t.substr(0, slash), &num) ||
      !ParseFiniteDouble(t.substr(slash + 1), &den) || den == 0.0) {
    return false;
  }
  *value = num / den;
  return true;
}

void CheckAngles(const std::string& path,
                 const std::string& field,
                 const Eigen::Vector3d& rpy_deg) {
  if (std::abs(rpy_deg.x()) > 360.0 || std::abs(rpy_deg.y()) > 360.0 ||
      std::abs(rpy_deg.z()) > 360.0) {
    ThrowInputError(path, 0, field, "angle outside [-360, 360] deg");
  }
}

}  // namespace

XmpIndex::XmpIndex(const std::string& path,
                   const Exiv2::XmpData& xmp,
                   const std::string& packet)
    : path_(path), packet_(packet) {
  for (const Exiv2::Xmpdatum& datum : xmp) {
    std::string ns;
    try {
      ns = Exiv2::XmpProperties::ns(datum.groupName());
    } catch (const Exiv2::AnyError&) {
      continue;  // a prefix without a namespace: not one we read
    }
    values_.emplace(std::make_pair(ns, datum.tagName()),
                    std::make_pair(datum.key(), datum.toString()));
  }
}

std::optional<std::string> XmpIndex::Text(const std::string& ns,
                                          const std::string& name,
                                          std::string* key) const {
  const auto it = values_.find(std::make_pair(ns, name));
  if (it != values_.end()) {
    *key = it->second.first;
    return it->second.second;
  }
  return PacketText(ns, name, key);
}

std::optional<double> XmpIndex::Number(const std::string& ns,
                                       const std::string& name) const {
  std::string key;
  const std::optional<std::string> text = Text(ns, name, &key);
  if (!text) return std::nullopt;
  double value = 0.0;
  if (!ParseXmpNumber(*text, &value)) {
    ThrowInputError(path_, 0, key, "'" + *text + "' is not a finite number");
  }
  return value;
}

std::optional<std::vector<double>> XmpIndex::Numbers(const std::string& ns,
                                                     const std::string& name,
                                                     size_t count) const {
  std::string key;
  const std::optional<std::string> text = Text(ns, name, &key);
  if (!text) return std::nullopt;
  std::vector<double> values;
  if (!SplitNumbers(*text, ',', &values) || values.size() != count) {
    ThrowInputError(path_,
                    0,
                    key,
                    "'" + *text + "' is not " + std::to_string(count) +
                        " comma-separated numbers");
  }
  return values;
}

std::optional<Eigen::Vector3d> XmpIndex::Triple(
    const std::string& ns,
    const std::string& roll,
    const std::string& pitch,
    const std::string& yaw,
    const std::string& label) const {
  const auto r = Number(ns, roll);
  const auto p = Number(ns, pitch);
  const auto y = Number(ns, yaw);
  if (!r && !p && !y) return std::nullopt;
  if (!r || !p || !y) {
    std::string key;
    const std::string missing = !r ? roll : (!p ? pitch : yaw);
    const std::string present = r ? roll : (p ? pitch : yaw);
    Text(ns, present, &key);
    ThrowInputError(
        path_,
        0,
        key,
        label + ": " + missing + " is missing (give all three angles or none)");
  }
  return Eigen::Vector3d(*r, *p, *y);
}

bool XmpIndex::SplitNumbers(const std::string& text,
                            char separator,
                            std::vector<double>* values) {
  size_t begin = 0;
  while (true) {
    const size_t end = text.find(separator, begin);
    double value = 0.0;
    if (!ParseXmpNumber(text.substr(begin, end - begin), &value)) {
      return false;
    }
    values->push_back(value);
    if (end == std::string::npos) return true;
    begin = end + 1;
  }
}

std::optional<std::string> XmpIndex::PacketText(const std::string& ns,
                                                const std::string& name,
                                                std::string* key) const {
  if (packet_.empty()) return std::nullopt;
  const std::string declaration = "=\"" + ns + "\"";
  size_t at = packet_.find(declaration);
  while (at != std::string::npos) {
    const size_t colon = packet_.rfind(':', at);
    const size_t xmlns = packet_.rfind("xmlns:", at);
    if (colon != std::string::npos && xmlns != std::string::npos &&
        colon == xmlns + 5) {
      const std::string prefix = packet_.substr(colon + 1, at - colon - 1);
      const std::string found_key = "Xmp." + prefix + "." + name;
      const std::string attribute = prefix + ":" + name + "=\"";
      size_t begin = packet_.find(attribute);
      if (begin != std::string::npos) {
        begin += attribute.size();
        const size_t end = packet_.find('"', begin);
        if (end != std::string::npos) {
          *key = found_key;
          return packet_.substr(begin, end - begin);
        }
      }
      const std::string element = "<" + prefix + ":" + name + ">";
      begin = packet_.find(element);
      if (begin != std::string::npos) {
        begin += element.size();
        const size_t end = packet_.find('<', begin);
        if (end != std::string::npos) {
          *key = found_key;
          return packet_.substr(begin, end - begin);
        }
      }
    }
    at = packet_.find(declaration, at + 1);
  }
  return std::nullopt;
}

void ReadVendorXmp(const std::string& path,
                   const XmpIndex& xmp,
                   ImageMetadata* metadata) {
  metadata->gimbal_roll_pitch_yaw_deg = xmp.Triple(kDjiNs,
                                                   "GimbalRollDegree",
                                                   "GimbalPitchDegree",
                                                   "GimbalYawDegree",
                                                   "DJI gimbal angles");
  metadata->flight_roll_pitch_yaw_deg = xmp.Triple(kDjiNs,
                                                   "FlightRollDegree",
                                                   "FlightPitchDegree",
                                                   "FlightYawDegree",
                                                   "DJI flight angles");
  metadata->relative_altitude_m = xmp.Number(kDjiNs, "RelativeAltitude");
  metadata->dji_absolute_altitude_m = xmp.Number(kDjiNs, "AbsoluteAltitude");

  // Camera:Roll/Pitch/Yaw: Pix4D's namespace first, then senseFly's.
  for (const auto& [ns, source] :
       {std::make_pair(kPix4dNs, AttitudeSource::PIX4D_CAMERA),
        std::make_pair(kSenseflyCameraNs, AttitudeSource::SENSEFLY_CAMERA)}) {
    const auto rpy = xmp.Triple(ns, "Roll", "Pitch", "Yaw", "Camera angles");
    if (rpy && !metadata->camera_roll_pitch_yaw_deg) {
      metadata->camera_roll_pitch_yaw_deg = rpy;
      metadata->camera_namespace = source;
    }
    const auto xy = xmp.Number(ns, "GPSXYAccuracy");
    const auto z = xmp.Number(ns, "GPSZAccuracy");
    for (const auto& [value, name] : {std::make_pair(xy, "GPSXYAccuracy"),
                                      std::make_pair(z, "GPSZAccuracy")}) {
      if (value && !(*value > 0.0)) {
        std::string key;
        xmp.Text(ns, name, &key);
        ThrowInputError(path, 0, key, "must be > 0");
      }
    }
    if (xy && !metadata->gnss_sigma_xy_m) metadata->gnss_sigma_xy_m = xy;
    if (z && !metadata->gnss_sigma_z_m) metadata->gnss_sigma_z_m = z;
  }
  metadata->sensefly_roll_pitch_heading_deg = xmp.Triple(
      kSenseflyNs, "RollAngle", "PitchAngle", "Heading", "senseFly angles");
  metadata->sensefly_height_m = xmp.Number(kSenseflyNs, "Height");
  metadata->sensefly_altitude_wgs84_m =
      xmp.Number(kSenseflyNs, "AltitudeWGS84");
  for (const auto& [rpy, field] :
       {std::make_pair(metadata->gimbal_roll_pitch_yaw_deg,
                       "Xmp.drone-dji.GimbalYawDegree"),
        std::make_pair(metadata->flight_roll_pitch_yaw_deg,
                       "Xmp.drone-dji.FlightYawDegree"),
        std::make_pair(metadata->camera_roll_pitch_yaw_deg, "Xmp.Camera.Yaw"),
        std::make_pair(metadata->sensefly_roll_pitch_heading_deg,
                       "Xmp.sensefly.Heading")}) {
    if (rpy) CheckAngles(path, field, *rpy);
  }

  std::string key;
  metadata->line_readout_time_ns = xmp.Number(kPix4dNs, "LineReadoutTime");
  if (metadata->line_readout_time_ns &&
      !(*metadata->line_readout_time_ns >= 0.0 &&
        *metadata->line_readout_time_ns < 1e6)) {
    xmp.Text(kPix4dNs, "LineReadoutTime", &key);
    ThrowInputError(path, 0, key, "must be in [0, 1e6) ns");
  }

  // Pix4D factory calibration (perspective model only).
  const std::optional<std::string> model_type =
      xmp.Text(kPix4dNs, "ModelType", &key);
  if (!model_type || Trim(*model_type) == "perspective") {
    Pix4dCalibration calibration;
    calibration.focal_length_mm =
        xmp.Number(kPix4dNs, "PerspectiveFocalLength");
    if (calibration.focal_length_mm && !(*calibration.focal_length_mm > 0.0)) {
      xmp.Text(kPix4dNs, "PerspectiveFocalLength", &key);
      ThrowInputError(path, 0, key, "must be > 0");
    }
    if (const auto pp = xmp.Numbers(kPix4dNs, "PrincipalPoint", 2)) {
      calibration.principal_point_mm = Eigen::Vector2d((*pp)[0], (*pp)[1]);
    }
    if (const auto d = xmp.Numbers(kPix4dNs, "PerspectiveDistortion", 5)) {
      calibration.r1_r2_r3_t1_t2 = Eigen::Matrix<double, 5, 1>(d->data());
    }
    if (calibration.focal_length_mm || calibration.principal_point_mm ||
        calibration.r1_r2_r3_t1_t2) {
      metadata->pix4d_calibration = calibration;
    }
  }

  // DJI DewarpData "date;fx,fy,cx,cy,k1,k2,p1,p2,k3".
  if (const auto text = xmp.Text(kDjiNs, "DewarpData", &key)) {
    const size_t semicolon = text->rfind(';');
    const std::string numbers =
        semicolon == std::string::npos ? *text : text->substr(semicolon + 1);
    std::vector<double> v;
    if (!XmpIndex::SplitNumbers(numbers, ',', &v) || v.size() != 9) {
      ThrowInputError(
          path,
          0,
          key,
          "'" + *text + "' is not 'date;fx,fy,cx,cy,k1,k2,p1,p2,k3'");
    }
    bool all_zero = true;
    for (double x : v) all_zero &= x == 0.0;
    if (!all_zero) {
      if (!(v[0] > 0.0) || !(v[1] > 0.0)) {
        ThrowInputError(path, 0, key, "focal lengths fx, fy must be > 0");
      }
      DjiDewarpData dewarp;
      dewarp.focal_length_px = Eigen::Vector2d(v[0], v[1]);
      dewarp.principal_point_offset_px = Eigen::Vector2d(v[2], v[3]);
      dewarp.k1 = v[4];
      dewarp.k2 = v[5];
      dewarp.p1 = v[6];
      dewarp.p2 = v[7];
      dewarp.k3 = v[8];
      metadata->dji_dewarp = dewarp;
    }
  }
}

// DJI's XMP position: GpsLatitude, GpsLongitude (GpsLongtitude in some
// firmwares), AbsoluteAltitude; all or none of latitude and longitude.
std::optional<Eigen::Vector2d> DjiXmpLatLon(const std::string& path,
                                            const XmpIndex& xmp) {
  const auto lat = xmp.Number(kDjiNs, "GpsLatitude");
  auto lon = xmp.Number(kDjiNs, "GpsLongitude");
  if (!lon) lon = xmp.Number(kDjiNs, "GpsLongtitude");
  if (!lat && !lon) return std::nullopt;
  std::string key;
  if (!lat || !lon) {
    // Name the tag that is there.
    if (!xmp.Text(kDjiNs, "GpsLatitude", &key) &&
        !xmp.Text(kDjiNs, "GpsLongitude", &key)) {
      xmp.Text(kDjiNs, "GpsLongtitude", &key);
    }
    ThrowInputError(
        path, 0, key, "latitude and longitude must both be present");
  }
  if (std::abs(*lat) > 90.0 || std::abs(*lon) > 180.0) {
    xmp.Text(kDjiNs, "GpsLatitude", &key);
    ThrowInputError(path, 0, key, "position outside the valid range");
  }
  return Eigen::Vector2d(*lat, *lon);
}

#pragma GCC diagnostic pop

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Image metadata of drone JPEGs with Exiv2: EXIF GPS position, DJI XMP
// gimbal and flight attitude, focal length, sensor size and capture time, so
// that a drone folder can run without a GNSS/IMU CSV (docs/project-file.md,
// "Images without a GNSS/IMU file").
//
// Values are taken as the device wrote them: the GPS altitude is DJI's
// reported altitude (nominally above sea level; no geoid model is applied, so
// expect tens of metres of offset from the ellipsoidal height, which the
// GNSS shift of the calibration absorbs); attitudes are autopilot/gimbal
// values at 0.1 deg resolution, not photogrammetric omega, phi, kappa.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "core/camera.h"

namespace aat {

struct ImageMetadata {
  std::string path;
  std::string make, model;  // Exif.Image.Make / Model, e.g. "DJI", "FC300S"
  int width_px = 0;         // Exif.Photo.PixelX/YDimension, else the image's
  int height_px = 0;
  std::optional<double> focal_length_mm;       // Exif.Photo.FocalLength
  std::optional<double> focal_length_35mm_mm;  // FocalLengthIn35mmFilm
  // Pixel pitch from FocalPlaneXResolution and its unit, mm.
  std::optional<double> focal_plane_pixel_pitch_mm;
  // (lat_deg, lon_deg, h_m) from Exif.GPSInfo (WGS84; h: GPSAltitude).
  std::optional<Eigen::Vector3d> lat_lon_h;
  // DJI XMP drone-dji:GimbalRoll/Pitch/YawDegree: the camera's attitude in
  // NED (pitch -90 deg = nadir), degrees.
  std::optional<Eigen::Vector3d> gimbal_roll_pitch_yaw_deg;
  // DJI XMP drone-dji:FlightRoll/Pitch/YawDegree: the airframe's attitude.
  std::optional<Eigen::Vector3d> flight_roll_pitch_yaw_deg;
  // DJI XMP drone-dji:RelativeAltitude: barometric height above the take-off
  // point, m.
  std::optional<double> relative_altitude_m;
  // Exif.Photo.DateTimeOriginal (+ SubSecTimeOriginal) as seconds since
  // 1970-01-01 00:00:00, the clock taken as UTC (no time zone in EXIF).
  std::optional<double> time_s;
};

// Reads the metadata of one image. Throws InputError "path: field 'x': ..."
// when the file is not an image Exiv2 can read or a tag is malformed.
ImageMetadata ReadImageMetadata(const std::string& path);

// A nominal camera from the metadata: c = focal length; pixel pitch from the
// focal-plane resolution when present, else from the 35 mm equivalent focal
// length, taken on the frame width as OpenSfM does
// (sensor width = 36 mm * f / f35); principal point at the centre, no
// distortion; Camera::nominal is set. std::nullopt when the focal length,
// the image size or both sources of the sensor size are missing.
std::optional<Camera> CameraFromMetadata(const ImageMetadata& metadata);

// Seconds since 1970-01-01 of an EXIF date "YYYY:MM:DD HH:MM:SS"
// (proleptic Gregorian calendar); std::nullopt when malformed.
std::optional<double> SecondsFromExifDateTime(const std::string& text);

}  // namespace aat

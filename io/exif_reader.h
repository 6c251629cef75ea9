// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Image metadata of drone and aerial-camera JPEGs with Exiv2, so that an
// image folder can run without a GNSS/IMU CSV (docs/project-file.md,
// "Images without a GNSS/IMU file"): EXIF GPS position, the attitude and
// GNSS accuracy of the common XMP flavours, a factory calibration, focal
// length, sensor size and capture time.
//
// Flavours read (namespaces matched by URI, whatever prefix a file uses):
//   DJI       http://www.dji.com/drone-dji/1.0/   GimbalRoll/Pitch/YawDegree,
//             FlightRoll/Pitch/YawDegree, RelativeAltitude, GpsLatitude,
//             GpsLongitude (or the firmware typo GpsLongtitude),
//             AbsoluteAltitude, DewarpData
//   Pix4D     http://pix4d.com/camera/1.0/        Roll, Pitch, Yaw,
//             GPSXYAccuracy, GPSZAccuracy, ModelType, PerspectiveFocalLength,
//             PrincipalPoint, PerspectiveDistortion (Parrot Sequoia,
//             MicaSense and others write this "Camera:" namespace)
//   senseFly  http://ns.sensefly.com/Camera/1.0/  Roll, Pitch, Yaw,
//             GPSXYAccuracy, GPSZAccuracy ("Camera:" form of senseFly cameras)
//             http://ns.sensefly.com/sensefly/1.0/ RollAngle, PitchAngle,
//             Heading, Height, AltitudeWGS84 (platform form)
//   EXIF      GPSLatitude/Longitude/Altitude (+Ref), GPSImgDirection (+Ref)
// An absent tag is absent, never an error; a present tag whose value cannot
// be read is an InputError "path: field 'Xmp.prefix.Name': ...". Exiv2
// throws for keys of unregistered namespaces, so no XmpKey is ever built:
// the parsed XmpData is indexed by (namespace URI, property), and when a
// property is not there (Exiv2 could not parse the packet) the raw packet
// text is searched for `prefix:Name="value"` or `<prefix:Name>value<`.
//
// Angle conventions and their conversion to the IMU attitude of DESIGN.md
// section 2 (R_b^n = Rz(yaw) Ry(pitch) Rx(roll), NED; body x forward, y right,
// z down) are documented at MetadataAttitude below.
//
// Values are taken as the device wrote them: the GPS altitude is the reported
// altitude (nominally above sea level; no geoid model is applied, so expect
// tens of metres of offset from the ellipsoidal height, which the GNSS shift
// of the calibration absorbs); attitudes are autopilot/gimbal values at
// 0.1-1 deg quality, not photogrammetric omega, phi, kappa.

#include "core/camera.h"

#include <Eigen/Core>

#include <optional>
#include <string>

namespace aat {

// Where an image's attitude was read from.
enum class AttitudeSource {
  NONE,
  DJI_GIMBAL,       // drone-dji:GimbalRoll/Pitch/YawDegree
  DJI_FLIGHT,       // drone-dji:FlightRoll/Pitch/YawDegree
  PIX4D_CAMERA,     // Camera:Roll/Pitch/Yaw, http://pix4d.com/camera/1.0/
  SENSEFLY_CAMERA,  // Camera:Roll/Pitch/Yaw, http://ns.sensefly.com/Camera/1.0/
  SENSEFLY_PLATFORM,  // sensefly:RollAngle/PitchAngle/Heading
};

// Where an image's position was read from.
enum class PositionSource {
  NONE,
  EXIF_GPS,  // Exif.GPSInfo.GPSLatitude/Longitude
  DJI_XMP,   // drone-dji:GpsLatitude/GpsLongitude (EXIF GPS missing)
};

// Log and message names, e.g. "Pix4D Camera:Roll/Pitch/Yaw", "EXIF GPS".
const char* AttitudeSourceName(AttitudeSource source);
const char* PositionSourceName(PositionSource source);

// Pix4D "perspective" factory calibration (Camera:ModelType absent or
// "perspective"), in Pix4D's units and axes. Pix4D's image frame has its
// origin at the top-left corner of the image, x right, y down, in mm of the
// sensor; its distortion acts on homogeneous coordinates (x right, y down):
//   xd = x (1 + R1 r^2 + R2 r^4 + R3 r^6) + 2 T1 x y + T2 (r^2 + 2 x^2)
//   yd = y (1 + R1 r^2 + R2 r^4 + R3 r^6) + 2 T2 x y + T1 (r^2 + 2 y^2)
// i.e. OpenCV's model with (k1, k2, k3, p1, p2) = (R1, R2, R3, T1, T2).
struct Pix4dCalibration {
  std::optional<double> focal_length_mm;  // Camera:PerspectiveFocalLength
  // Camera:PrincipalPoint "cx,cy": from the top-left corner, y down, mm.
  std::optional<Eigen::Vector2d> principal_point_mm;
  // Camera:PerspectiveDistortion "R1,R2,R3,T1,T2", dimensionless.
  std::optional<Eigen::Matrix<double, 5, 1>> r1_r2_r3_t1_t2;
};

// DJI drone-dji:DewarpData "date;fx,fy,cx,cy,k1,k2,p1,p2,k3" (OpenCV's
// model, as orthority reads it): focal lengths in pixels, (cx, cy) the offset
// of the principal point from the image centre in pixels (x right, y down),
// OpenCV's distortion coefficients. An all-zero record is taken as absent.
struct DjiDewarpData {
  Eigen::Vector2d focal_length_px = Eigen::Vector2d::Zero();  // fx, fy
  Eigen::Vector2d principal_point_offset_px = Eigen::Vector2d::Zero();
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;  // OpenCV
};

struct ImageMetadata {
  std::string path;
  std::string make, model;  // Exif.Image.Make / Model, e.g. "DJI", "FC300S"
  // Size of the stored pixel grid: the JPEG's decoded size (its SOF marker,
  // Exiv2's pixelWidth/pixelHeight), else Exif.Photo.PixelX/YDimension. The
  // camera always refers to this grid, whatever Orientation says.
  int width_px = 0;
  int height_px = 0;
  // Exif.Photo.PixelX/YDimension as written, 0 when absent. Differs from
  // the decoded size after a resize by software that kept the camera's EXIF
  // (FocalPlaneXResolution then refers to this size; see
  // ExifPixelsPerImagePixel).
  int exif_width_px = 0;
  int exif_height_px = 0;
  // Exif.Image.Orientation (1 = stored grid upright, 6 = rotate 90 deg
  // clockwise to view, ...); 1 when absent. Recorded only: pixel coordinates
  // always refer to the stored grid.
  int orientation = 1;
  std::optional<double> focal_length_mm;       // Exif.Photo.FocalLength
  std::optional<double> focal_length_35mm_mm;  // FocalLengthIn35mmFilm
  // Pixel pitch from FocalPlaneXResolution and its unit, mm, as written: a
  // pixel of the EXIF size (exif_width_px), not necessarily of the stored
  // grid.
  std::optional<double> focal_plane_pixel_pitch_mm;

  // (lat_deg, lon_deg, h_m), WGS84, from `position_source`. h: EXIF
  // GPSAltitude, else drone-dji:AbsoluteAltitude, else
  // sensefly:AltitudeWGS84, else 0.
  std::optional<Eigen::Vector3d> lat_lon_h;
  PositionSource position_source = PositionSource::NONE;
  // Camera:GPSXYAccuracy / GPSZAccuracy (Pix4D or senseFly namespace): the
  // receiver's own 1-sigma estimates, horizontal and vertical, m.
  std::optional<double> gnss_sigma_xy_m;
  std::optional<double> gnss_sigma_z_m;

  // DJI XMP drone-dji:GimbalRoll/Pitch/YawDegree: the camera's attitude in
  // NED (pitch -90 deg = nadir), degrees.
  std::optional<Eigen::Vector3d> gimbal_roll_pitch_yaw_deg;
  // DJI XMP drone-dji:FlightRoll/Pitch/YawDegree: the airframe's attitude.
  std::optional<Eigen::Vector3d> flight_roll_pitch_yaw_deg;
  // Camera:Roll/Pitch/Yaw as written, degrees (pitch 0 = nadir), and the
  // namespace it came from (PIX4D_CAMERA or SENSEFLY_CAMERA).
  std::optional<Eigen::Vector3d> camera_roll_pitch_yaw_deg;
  AttitudeSource camera_namespace = AttitudeSource::NONE;
  // sensefly:RollAngle/PitchAngle/Heading as written, degrees.
  std::optional<Eigen::Vector3d> sensefly_roll_pitch_heading_deg;
  // sensefly:Height (m, recorded, not used) and sensefly:AltitudeWGS84 (m).
  std::optional<double> sensefly_height_m;
  std::optional<double> sensefly_altitude_wgs84_m;
  // Exif.GPSInfo.GPSImgDirection, degrees clockwise from north in [0, 360),
  // and whether GPSImgDirectionRef says magnetic ('M') rather than true
  // north. A heading without tilt: recorded, not used as an attitude (the
  // project's GNSS/IMU observation carries all three angles or none, and
  // which axis the direction refers to differs between devices).
  std::optional<double> gps_img_direction_deg;
  bool gps_img_direction_magnetic = false;

  // DJI XMP drone-dji:RelativeAltitude: barometric height above the take-off
  // point, m.
  std::optional<double> relative_altitude_m;
  // drone-dji:AbsoluteAltitude, m (the altitude when EXIF GPS has none).
  std::optional<double> dji_absolute_altitude_m;

  // Factory calibrations from XMP, as written (units above).
  std::optional<Pix4dCalibration> pix4d_calibration;
  std::optional<DjiDewarpData> dji_dewarp;
  // Camera:LineReadoutTime (Pix4D namespace): the rolling shutter's readout
  // time of one row, taken as nanoseconds (Parrot Sequoia: 47500, i.e.
  // 47.5 us per row and 164 ms for its 3456 rows). The unit is not
  // documented; on ../shared/data/garfield_sequoia the angular rates the
  // adjustment estimates with this reading agree in scale with the camera's
  // own gyro record (XMP Camera:IMUAngularVelocity) to 0.8-1.3, where
  // reading 47500 as microseconds for the whole frame made them 2.8-4.5
  // times too large (docs/real-folders.md). Absent for a global shutter or
  // an unknown one.
  std::optional<double> line_readout_time_ns;

  // Exif.Photo.DateTimeOriginal (+ SubSecTimeOriginal) as seconds since
  // 1970-01-01 00:00:00, the clock taken as UTC (no time zone in EXIF).
  std::optional<double> time_s;
};

// Reads the metadata of one image. Throws InputError "path: field 'x': ..."
// when the file is not an image Exiv2 can read or a present tag is
// malformed (not a number, wrong count, out of range, a partial
// roll/pitch/yaw triple).
ImageMetadata ReadImageMetadata(const std::string& path);

// The attitude an image's metadata implies. Sources in order of preference:
// DJI gimbal, Camera:Roll/Pitch/Yaw, senseFly platform angles, DJI flight.
//
// `vendor_roll_pitch_yaw_rad` are the vendor's angles as an R_b^n of the
// vendor's own body (yaw wrapped to (-pi, pi]); they are used as they are
// when the project gives a `mounting`. `aerial_roll_pitch_yaw_rad` express
// the same camera rotation R_c^n as the attitude of a body carrying the
// camera with the nominal aerial mounting R_c^b0 (DefaultBodyFromCameraMounting:
// image y' along body x, x' along body y, z' along body -z), i.e.
//   R_b^n(aerial) = R_c^n (R_c^b0)^T.
//
// Per source (angles in degrees as written; R(r, p, y) = Rz(y) Ry(p) Rx(r)):
//  - DJI_GIMBAL: the gimbal frame looks along its x axis at pitch 0 and
//    at nadir at pitch -90 (mounting preset dji_gimbal, R_c^g below), so
//    R_c^n = R(r, p, y) R_c^g with R_c^g = [0 0 -1; 1 0 0; 0 -1 0];
//    vendor = (r, p, y). The aerial form avoids the gimbal lock of pitch -90
//    (a nadir view has roll, pitch near 0 and yaw = the gimbal yaw).
//    R_c^g (R_c^b0)^T = Ry(90 deg), so R_b^n(aerial) = R(r, p, y) Ry(90 deg);
//    OpenSfM's R(r, p + 90, y) is the same for r = 0.
//  - PIX4D_CAMERA: Pix4D's definition ("How are yaw, pitch, roll defined"):
//    yaw 0 and pitch 0 = nadir with the top of the image to the north, yaw
//    90 = top to the east, pitch 90 = looking forward, rotation order of
//    Baeumker (R_b^n = Rz Ry Rx) with the top of the image forward: exactly
//    our aerial mounting, so vendor = aerial = (r, p, y). ODM and OpenSfM
//    convert these tags the same way.
//  - SENSEFLY_CAMERA: as PIX4D_CAMERA but with the roll negated,
//    (-r, p, y), as ODM does for senseFly cameras (opendm/photo.py, "Sensefly
//    roll flip"). The roll of a Pix4D-namespace record is negated too when
//    Exif.Image.Make is "senseFly" (ODM's rule is by make).
//  - SENSEFLY_PLATFORM: the airframe attitude of a fixed wing with a body-
//    fixed nadir camera, read as aviation angles with the aerial mounting:
//    (RollAngle, PitchAngle, Heading). No vendor documentation found.
//  - DJI_FLIGHT: the airframe's (r, p, y) with the camera taken as body-
//    fixed in the aerial mounting (as before; no gimbal information).
// GPSImgDirection alone gives no attitude (see ImageMetadata).
struct MetadataAttitude {
  AttitudeSource source = AttitudeSource::NONE;
  Eigen::Vector3d vendor_roll_pitch_yaw_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d aerial_roll_pitch_yaw_rad = Eigen::Vector3d::Zero();
};
std::optional<MetadataAttitude> AttitudeFromMetadata(
    const ImageMetadata& metadata);

// DJI's gimbal frame R_c^g (the dji_gimbal mounting preset): columns are
// image x' = gimbal y, y' = gimbal -z, z' = gimbal -x (it looks along x).
Eigen::Matrix3d DjiGimbalFromCamera();

// A camera from the metadata, with Camera::nominal set: it comes from image
// metadata, not from a calibration certificate, and needs self-calibration
// (the adjustment's `auto` set frees its principal point and radial
// distortion), whether or not a factory calibration seeded it.
//
// The camera's image size is the stored grid (width_px, height_px). Pixel
// pitch p from the focal-plane resolution when present, scaled to the stored
// grid (p = pitch_exif * ExifPixelsPerImagePixel), else from the 35 mm
// equivalent focal length on the long side of the frame, as OpenSfM
// normalises its focal ratio (sensor long side = 36 mm * f / f35, p = that /
// max(W, H)). Without a factory calibration: c = EXIF
// focal length, principal point at the centre, no distortion. With one (its
// focal length within 10% of the EXIF focal length, else it is ignored with
// a warning), its values are converted to core/camera.h's model
// (image coordinates from the image centre, y' up; decentring
// p1 = p2_opencv, p2 = -p1_opencv):
//  - Pix4D: c = PerspectiveFocalLength; x0 = cx - W p / 2, y0 = H p / 2 - cy;
//    k1..k3 = R1..R3, p1 = T2, p2 = -T1.
//  - DJI DewarpData (used when fx and fy agree within 1%), in pixels of
//    the EXIF size, i.e. of pitch p_exif = p / ExifPixelsPerImagePixel:
//    c = (fx + fy) / 2 * p_exif; x0 = cx_offset * p_exif,
//    y0 = -cy_offset * p_exif;
//    k1, k2, k3 as given, p1 = p2_dji, p2 = -p1_dji.
// std::nullopt when the focal length, the image size or both sources of the
// sensor size are missing.
std::optional<Camera> CameraFromMetadata(const ImageMetadata& metadata);

// EXIF pixels per stored-grid pixel: exif_width_px / width_px (2 for an
// image halved by a resize), 1 when the EXIF size is absent or equal. When
// the stored grid is the EXIF size transposed (pixels rotated by software),
// the axes are matched crosswise (exif_height_px / width_px). When the two
// sizes have other aspect ratios (a crop, perhaps after a resize) the width
// ratio is used, which is exact for a pure resize only.
double ExifPixelsPerImagePixel(const ImageMetadata& metadata);

// A sentence when the EXIF size and the stored grid differ ("EXIF size
// 4000x3000, decoded 2000x1500: pixel pitch x 2"), "" when they agree or the
// EXIF size is absent; for the folder log.
std::string ImageSizeNote(const ImageMetadata& metadata);

// Which calibration CameraFromMetadata would use: "Pix4D Camera:Perspective*",
// "DJI DewarpData" or "EXIF focal length" (for the folder log).
std::string CalibrationSourceOf(const ImageMetadata& metadata);

// Seconds since 1970-01-01 of an EXIF date "YYYY:MM:DD HH:MM:SS"
// (proleptic Gregorian calendar); std::nullopt when malformed.
std::optional<double> SecondsFromExifDateTime(const std::string& text);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The XMP half of ReadImageMetadata (io/exif_reader.h), apart from the EXIF
// basics: the XMP properties of one image looked up by namespace URI, and
// the vendor-specific mappings onto ImageMetadata (DJI's drone-dji
// namespace; Pix4D's and senseFly's Camera namespaces; senseFly's own).
// Used by exif_reader.cc only. Every error is an InputError naming the
// image and the tag ("Xmp.prefix.Name", with the file's prefix).

#include "io/exif_reader.h"

#include <Eigen/Core>
#include <exiv2/exiv2.hpp>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace aat {

// The XMP properties of one image, looked up by namespace URI and property
// name. Exiv2's decoder registers every namespace of the packet under the
// packet's (or a made-unique) prefix, so each parsed datum's prefix maps back
// to its URI; nothing here builds an XmpKey, which throws for unregistered
// prefixes.
class XmpIndex {
 public:
  // `packet` is the raw XMP packet, searched for properties Exiv2 could not
  // parse ("" for none).
  XmpIndex(const std::string& path,
           const Exiv2::XmpData& xmp,
           const std::string& packet);

  // The text of property `name` of namespace `ns`, or std::nullopt when
  // absent; `key` receives the name used in error messages
  // ("Xmp.prefix.Name", with the file's prefix).
  std::optional<std::string> Text(const std::string& ns,
                                  const std::string& name,
                                  std::string* key) const;

  // A finite number, std::nullopt when absent; InputError when present but
  // not a number.
  std::optional<double> Number(const std::string& ns,
                               const std::string& name) const;

  // `count` comma-separated finite numbers, std::nullopt when absent.
  std::optional<std::vector<double>> Numbers(const std::string& ns,
                                             const std::string& name,
                                             size_t count) const;

  // A (roll, pitch, yaw) triple; all three or none.
  std::optional<Eigen::Vector3d> Triple(const std::string& ns,
                                        const std::string& roll,
                                        const std::string& pitch,
                                        const std::string& yaw,
                                        const std::string& label) const;

  // Numbers separated by `separator` (decimal or "a/b"); false when one is
  // not a finite number.
  static bool SplitNumbers(const std::string& text,
                           char separator,
                           std::vector<double>* values);

 private:
  // Fallback for packets Exiv2 could not parse (older DJI firmwares): the
  // prefix the packet declares for `ns`, then `prefix:name="value"` or
  // `<prefix:name>value<`.
  std::optional<std::string> PacketText(const std::string& ns,
                                        const std::string& name,
                                        std::string* key) const;

  std::string path_;
  std::string packet_;
  std::map<std::pair<std::string, std::string>,
           std::pair<std::string, std::string>>
      values_;
};

// Fills the XMP fields of `metadata` (gimbal and flight angles, relative and
// absolute altitude, the Camera namespaces' attitude, senseFly's altitude,
// DJI's calibration DewarpData, ...; exif_reader.h says which field comes
// from which property).
void ReadVendorXmp(const std::string& path,
                   const XmpIndex& xmp,
                   ImageMetadata* metadata);

// DJI's XMP position: GpsLatitude, GpsLongitude (GpsLongtitude in some
// firmwares) in degrees; std::nullopt when neither is there, InputError when
// only one is or it is out of range.
std::optional<Eigen::Vector2d> DjiXmpLatLon(const std::string& path,
                                            const XmpIndex& xmp);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// XmpIndex and DjiXmpLatLon (io/xmp_metadata.cc) on a raw XMP packet
// that Exiv2 did not parse (the fallback of older DJI firmwares); the
// vendor mappings on tagged JPEGs in exif_reader_test.cc.
#include "io/xmp_metadata.h"

#include "core/logging.h"
#include "io/reader_test_utils.h"

#include <exiv2/exiv2.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace aat {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr char kDjiNs[] = "http://www.dji.com/drone-dji/1.0/";

TEST(XmpIndex, PacketFallbackAttributesAndElements) {
  // The packet's own prefix ("dji" here) names the key in errors.
  const std::string packet =
      "<x:xmpmeta><rdf:Description xmlns:dji=\"" + std::string(kDjiNs) +
      "\" dji:GimbalYawDegree=\"+45.50\" dji:RelativeAltitude=\"79/2\">"
      "<dji:FlightYawDegree>-12</dji:FlightYawDegree>"
      "<dji:GpsLatitude>abc</dji:GpsLatitude>"
      "</rdf:Description></x:xmpmeta>";
  const Exiv2::XmpData none;
  const XmpIndex xmp("img.jpg", none, packet);
  std::string key;
  EXPECT_EQ(xmp.Text(kDjiNs, "GimbalYawDegree", &key), "+45.50");
  EXPECT_EQ(key, "Xmp.dji.GimbalYawDegree");
  EXPECT_EQ(xmp.Number(kDjiNs, "GimbalYawDegree"), 45.5);
  EXPECT_EQ(xmp.Number(kDjiNs, "RelativeAltitude"), 39.5);  // a rational
  EXPECT_EQ(xmp.Number(kDjiNs, "FlightYawDegree"), -12.0);  // an element
  EXPECT_FALSE(xmp.Number(kDjiNs, "GimbalRollDegree").has_value());
  EXPECT_FALSE(xmp.Number("http://other/", "GimbalYawDegree").has_value());
  EXPECT_THAT(testing::InputErrorOf([&] { xmp.Number(kDjiNs, "GpsLatitude"); }),
              HasSubstr("img.jpg: field 'Xmp.dji.GpsLatitude': 'abc' is not "
                        "a finite number"));
}

TEST(XmpIndex, SplitNumbers) {
  std::vector<double> values;
  EXPECT_TRUE(XmpIndex::SplitNumbers("1, 2.5 ,3/4", ',', &values));
  EXPECT_THAT(values, ElementsAre(1.0, 2.5, 0.75));
  values.clear();
  EXPECT_FALSE(XmpIndex::SplitNumbers("1,,2", ',', &values));
  values.clear();
  EXPECT_FALSE(XmpIndex::SplitNumbers("1,2/0", ',', &values));
}

TEST(DjiXmpLatLon, BothOrNone) {
  const Exiv2::XmpData none;
  const std::string head =
      "<rdf:Description xmlns:drone-dji=\"" + std::string(kDjiNs) + "\" ";
  EXPECT_FALSE(
      DjiXmpLatLon("a.jpg", XmpIndex("a.jpg", none, head + "/>")).has_value());
  // Some firmwares spell it GpsLongtitude.
  const auto lat_lon =
      DjiXmpLatLon("a.jpg",
                   XmpIndex("a.jpg",
                            none,
                            head + "drone-dji:GpsLatitude=\"-46.5\" "
                                   "drone-dji:GpsLongtitude=\"169.25\"/>"));
  ASSERT_TRUE(lat_lon.has_value());
  EXPECT_EQ(*lat_lon, Eigen::Vector2d(-46.5, 169.25));
  EXPECT_THAT(
      testing::InputErrorOf([&] {
        DjiXmpLatLon(
            "a.jpg",
            XmpIndex(
                "a.jpg", none, head + "drone-dji:GpsLatitude=\"-46.5\"/>"));
      }),
      HasSubstr("a.jpg: field 'Xmp.drone-dji.GpsLatitude': latitude "
                "and longitude must both be present"));
}

}  // namespace
}  // namespace aat

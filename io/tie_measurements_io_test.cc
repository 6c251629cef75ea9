// SPDX-License-Identifier: BSD-3-Clause
#include "io/tie_measurements_io.h"

#include "core/logging.h"
#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace aat {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(ReadTiePointObjectCsv, PointsByLabel) {
  testing::TempDir dir;
  const std::string path = dir / "tiepoints_object.csv";
  testing::WriteTextFile(path,
                         "point,X_m,Y_m,Z_m,rays,max_angle_deg,rms_px\n"
                         "1,10.5,20.25,3.0,2,12.0,0.4\n"
                         "7,1,2,3,4,5,6\n");
  const auto points = ReadTiePointObjectCsv(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points.at("1").position_in_mapping,
            Eigen::Vector3d(10.5, 20.25, 3.0));
  EXPECT_DOUBLE_EQ(points.at("1").rms_px, 0.4);
  EXPECT_DOUBLE_EQ(points.at("7").rms_px, 6.0);
}

TEST(ReadTiePointObjectCsv, EachBadLineNamedByFileLineAndField) {
  testing::TempDir dir;
  const std::string path = dir / "tiepoints_object.csv";
  const std::string header = "point,X_m,Y_m,Z_m,rays,max_angle_deg,rms_px\n";
  testing::WriteTextFile(path, header + "1,10.5,x,3.0,2,12.0,0.4\n");
  EXPECT_THAT([&] { ReadTiePointObjectCsv(path); },
              ThrowsMessage<InputError>(HasSubstr(path + ":2: field 'Y_m'")));
  testing::WriteTextFile(path, header + "1,1,2,3,2,12.0,\n");
  EXPECT_THAT(
      [&] { ReadTiePointObjectCsv(path); },
      ThrowsMessage<InputError>(HasSubstr(path + ":2: field 'rms_px'")));
  testing::WriteTextFile(path,
                         header + "1,1,2,3,2,12.0,0.4\n\n1,1,2,3,2,12.0,0.4\n");
  EXPECT_THAT([&] { ReadTiePointObjectCsv(path); },
              ThrowsMessage<InputError>(
                  HasSubstr(path + ":4: field 'point': repeated point 1")));
}

}  // namespace
}  // namespace aat

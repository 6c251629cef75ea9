// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/footprints.h"

#include "tests/test_projects.h"

#include <gtest/gtest.h>

namespace aat {
namespace {

std::array<Eigen::Vector3d, 4> Square(double x, double y, double half) {
  return {Eigen::Vector3d(x - half, y + half, 0),
          Eigen::Vector3d(x + half, y + half, 0),
          Eigen::Vector3d(x + half, y - half, 0),
          Eigen::Vector3d(x - half, y - half, 0)};
}

TEST(Footprints, OverlapOfQuadrilaterals) {
  EXPECT_TRUE(FootprintsOverlap(Square(0, 0, 1), Square(1.5, 0.5, 1)));
  EXPECT_TRUE(FootprintsOverlap(Square(0, 0, 1), Square(0, 0, 0.1)));
  // Sharing an edge only is no overlap; apart is none.
  EXPECT_FALSE(FootprintsOverlap(Square(0, 0, 1), Square(2, 0, 1)));
  EXPECT_FALSE(FootprintsOverlap(Square(0, 0, 1), Square(5, 5, 1)));
  // A diamond beside a square's corner: their boxes overlap, they do not
  // (only the diamond's edge normal separates them).
  const std::array<Eigen::Vector3d, 4> diamond = {Eigen::Vector3d(2.5, 1.0, 0),
                                                  Eigen::Vector3d(3.5, 2.0, 0),
                                                  Eigen::Vector3d(2.5, 3.0, 0),
                                                  Eigen::Vector3d(1.5, 2.0, 0)};
  EXPECT_FALSE(FootprintsOverlap(Square(0, 0, 1.6), diamond));
  EXPECT_FALSE(FootprintsOverlap(diamond, Square(0, 0, 1.6)));
  EXPECT_TRUE(FootprintsOverlap(Square(0, 0, 1.9), diamond));
}

TEST(Footprints, NadirFootprintOnThePlane) {
  const Camera camera =
      testing::OneCameraProject(1000, 500, 100.0, {}).cameras.at(1);
  ExteriorOrientation eo;  // nadir
  eo.center_in_mapping = {10, 20, 1010};
  // 1000 m above the plane Z = 10: the 10 x 5 mm format covers 100 x 50 m.
  const auto f = FootprintOnPlane(eo, camera, 10.0);
  EXPECT_NEAR((f[0] - Eigen::Vector3d(-40, 45, 10)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((f[2] - Eigen::Vector3d(60, -5, 10)).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace aat

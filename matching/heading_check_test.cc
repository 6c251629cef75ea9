// SPDX-License-Identifier: BSD-3-Clause
#include "matching/heading_check.h"

#include "core/geodesy.h"
#include "core/rotation.h"
#include "core/sensor_orientation.h"
#include "core/units.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

namespace aat {
namespace {

// A nadir camera at `center` whose image y' points along `heading_deg`
// (clockwise from north), tilted by a little roll and pitch.
ExteriorOrientation NadirEo(const Eigen::Vector3d& center,
                            double heading_deg,
                            double tilt_deg = 0.0) {
  ExteriorOrientation eo;
  eo.center_in_mapping = center;
  eo.mapping_from_camera = MappingFromCamera(
      EnuFromNedAxes(),
      Eigen::Vector3d(
          DegToRad(tilt_deg), DegToRad(-tilt_deg), DegToRad(heading_deg)),
      DefaultBodyFromCameraMounting());
  return eo;
}

// The relative orientation two true EOs give: P2 = R P1 + t in the CV
// camera frames, t of unit length.
VerifiedPair TruePair(ImageId id1,
                      const ExteriorOrientation& eo1,
                      ImageId id2,
                      const ExteriorOrientation& eo2) {
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Matrix3d cv1 = flip * eo1.mapping_from_camera.transpose();
  const Eigen::Matrix3d cv2 = flip * eo2.mapping_from_camera.transpose();
  const Eigen::Matrix3d r = cv2 * cv1.transpose();
  const Eigen::Vector3d t =
      (cv2 * (eo1.center_in_mapping - eo2.center_in_mapping)).normalized();
  const Eigen::Quaterniond q(r);
  return {id1, id2, Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()), t, 100};
}

// Two strips of three images, 14 m base, 25 m apart, 40 m up; every camera
// looks along +45 deg (NE). Strip 2 (images 4-6) is flown backwards, to the
// SW. `prior_heading_2` is the heading its metadata gives.
struct Block {
  std::map<ImageId, ExteriorOrientation> truth, prior;
  std::vector<VerifiedPair> pairs;
};
Block MakeBlock(double prior_heading_2) {
  Block block;
  const Eigen::Vector3d along(std::sqrt(0.5), std::sqrt(0.5), 0.0);
  const Eigen::Vector3d across(std::sqrt(0.5), -std::sqrt(0.5), 0.0);
  for (int i = 0; i < 6; ++i) {
    const int strip = i / 3;
    const int k = strip == 0 ? i : 5 - i;  // strip 2 runs backwards
    const Eigen::Vector3d center =
        14.0 * k * along + 25.0 * strip * across + Eigen::Vector3d(0, 0, 40);
    const ImageId id = static_cast<ImageId>(i + 1);
    block.truth[id] = NadirEo(center, 45.0, 0.3 * i);
    block.prior[id] =
        NadirEo(center, strip == 0 ? 45.0 + 0.5 * i : prior_heading_2);
  }
  for (ImageId a = 1; a <= 6; ++a) {
    for (ImageId b = a + 1; b <= 6; ++b) {
      if ((block.truth[a].center_in_mapping - block.truth[b].center_in_mapping)
              .norm() < 32.0) {
        block.pairs.push_back(TruePair(a, block.truth[a], b, block.truth[b]));
      }
    }
  }
  return block;
}

TEST(CheckPriorHeadings, Nominal) {
  // Strip 2 flown backwards, its metadata says -135 deg: its images get
  // 180 deg, those of strip 1 (correct to 2.5 deg) nothing.
  const Block block = MakeBlock(-135.0);
  const HeadingCheckReport report =
      CheckPriorHeadings(block.prior, block.pairs, HeadingCheckOptions());
  ASSERT_EQ(report.num_images_checked, 6);
  ASSERT_EQ(report.images.size(), 6u);
  EXPECT_EQ(report.NumCorrected(), 3);
  for (const HeadingCheck& c : report.images) {
    SCOPED_TRACE(c.image_id);
    if (c.image_id <= 3) {
      EXPECT_EQ(c.correction_rad, 0.0);
      EXPECT_LT(std::abs(c.median_error_rad), DegToRad(3.0));
    } else {
      EXPECT_NEAR(std::abs(c.correction_rad), kPi, 1e-12);
      EXPECT_EQ(c.num_agreeing, c.num_pairs);
      // Corrected, the prior looks where the truth does.
      const ExteriorOrientation eo =
          RotateAboutVertical(block.prior.at(c.image_id), c.correction_rad);
      const Eigen::Vector3d y_true =
          block.truth.at(c.image_id).mapping_from_camera.col(1);
      EXPECT_GT(eo.mapping_from_camera.col(1).dot(y_true), 0.99);
    }
  }
}

TEST(CheckPriorHeadings, SmallErrorsAreLeftToTheAdjustment) {
  // Strip 2's metadata 10 deg off: measured, not corrected.
  const Block block = MakeBlock(55.0);
  const HeadingCheckReport report =
      CheckPriorHeadings(block.prior, block.pairs, HeadingCheckOptions());
  EXPECT_EQ(report.NumCorrected(), 0);
  for (const HeadingCheck& c : report.images) {
    if (c.image_id >= 4) {
      // The prior turns 10 deg clockwise too far: the error is a
      // counter-clockwise rotation of 10 deg (within the tilts' effect).
      EXPECT_NEAR(RadToDeg(c.median_error_rad), 10.0, 1.0) << c.image_id;
    }
  }
}

TEST(CheckPriorHeadings, CorrectionsAreRounded) {
  // 100 deg off: corrected by a multiple of 15 deg (105).
  const Block block = MakeBlock(145.0);
  const HeadingCheckReport report =
      CheckPriorHeadings(block.prior, block.pairs, HeadingCheckOptions());
  EXPECT_EQ(report.NumCorrected(), 3);
  for (const HeadingCheck& c : report.images) {
    if (c.image_id >= 4) {
      EXPECT_NEAR(RadToDeg(c.correction_rad), 105.0, 1e-9) << c.image_id;
    }
  }
}

TEST(CheckPriorHeadings, ShortBasesAndFewInliersAreNotUsed) {
  Block block = MakeBlock(-135.0);
  HeadingCheckOptions options;
  options.min_baseline_m = 100.0;  // longer than every base
  EXPECT_EQ(
      CheckPriorHeadings(block.prior, block.pairs, options).num_images_checked,
      0);
  for (VerifiedPair& p : block.pairs) p.num_inliers = 14;
  EXPECT_EQ(CheckPriorHeadings(block.prior, block.pairs, HeadingCheckOptions())
                .num_images_checked,
            0);
}

TEST(CheckPriorHeadings, OneStrongPairSuffices) {
  // Image 4 (strip 2, misoriented) keeps only its pair with image 5: with 50
  // inliers it is corrected, with 49 (one pair, fewer than min_num_pairs)
  // not.
  Block block = MakeBlock(-135.0);
  std::vector<VerifiedPair> pairs;
  for (const VerifiedPair& p : block.pairs) {
    if (p.image_id1 == 4 && p.image_id2 == 5) pairs.push_back(p);
  }
  ASSERT_EQ(pairs.size(), 1u);
  pairs[0].num_inliers = 50;
  HeadingCheckReport report =
      CheckPriorHeadings(block.prior, pairs, HeadingCheckOptions());
  ASSERT_EQ(report.images.size(), 2u);
  EXPECT_EQ(report.NumCorrected(), 2);
  pairs[0].num_inliers = 49;
  report = CheckPriorHeadings(block.prior, pairs, HeadingCheckOptions());
  EXPECT_EQ(report.NumCorrected(), 0);
}

TEST(HeadingCheckOptions, Check) {
  EXPECT_TRUE(HeadingCheckOptions().Check());
  auto broken = [](auto change) {
    HeadingCheckOptions o;
    change(&o);
    return o.Check();
  };
  EXPECT_FALSE(
      broken([](HeadingCheckOptions* o) { o->max_heading_error_deg = 0; }));
  EXPECT_FALSE(
      broken([](HeadingCheckOptions* o) { o->max_heading_error_deg = 180; }));
  EXPECT_FALSE(
      broken([](HeadingCheckOptions* o) { o->correction_step_deg = 0; }));
  EXPECT_FALSE(broken([](HeadingCheckOptions* o) { o->min_num_inliers = 4; }));
  EXPECT_FALSE(broken([](HeadingCheckOptions* o) { o->min_baseline_m = 0; }));
  EXPECT_FALSE(
      broken([](HeadingCheckOptions* o) { o->max_base_elevation_deg = 90; }));
  EXPECT_FALSE(broken([](HeadingCheckOptions* o) { o->min_num_pairs = 0; }));
  EXPECT_FALSE(
      broken([](HeadingCheckOptions* o) { o->min_inliers_single_pair = 14; }));
  EXPECT_FALSE(
      broken([](HeadingCheckOptions* o) { o->min_agreeing_share = 0.5; }));
}

}  // namespace
}  // namespace aat

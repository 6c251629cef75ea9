// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/plausibility.h"

#include "adjustment/synthetic_block_for_tests.h"
#include "core/sensor_orientation.h"
#include "core/units.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace aat {
namespace {

using testing::MakeSyntheticBlock;
using testing::SyntheticBlock;
using testing::SyntheticBlockOptions;

// The default synthetic block (3 strips of 8 images at 1:5000, 60 % overlap,
// 6 GCPs, 4 ICPs) with the seed's noise, solved with set 9 like `aat
// adjust`.
struct Solved {
  SyntheticBlock block;
  BundleAdjustmentSummary summary;
  BundleAdjustmentResult result;
  std::map<ImageId, ExteriorOrientation> priors;
  std::vector<PlausibilityWarning> warnings;
};

// Direct georeferencing of every image with GNSS and attitude under the
// a-priori calibration (what matching/pairs.h PriorExteriorOrientations
// gives the pipeline).
std::map<ImageId, ExteriorOrientation> Priors(const Project& project) {
  const std::map<ImageId, Eigen::Vector3d> velocities =
      EstimateVelocities(project);
  std::map<ImageId, ExteriorOrientation> priors;
  for (const Image& image : project.images) {
    if (!image.gnss_imu.has_position || !image.gnss_imu.has_attitude) continue;
    priors[image.image_id] = DirectGeoreference(
        project, project.calibration, image, velocities.at(image.image_id));
  }
  return priors;
}

Solved Solve(SyntheticBlock block, bool data_snooping = true) {
  Solved s;
  s.block = std::move(block);
  BundleAdjustmentOptions options;
  options.num_threads = 2;
  options.data_snooping = data_snooping;
  s.priors = Priors(s.block.project);
  s.summary =
      BundleAdjuster(options, *BundleAdjustmentConfig::FromCalibrationSet("9"))
          .Solve(s.block.project, s.block.tie_measurements, &s.result);
  s.warnings = CheckPlausibility(
      s.block.project, s.block.tie_measurements, s.summary, s.result, s.priors);
  for (const PlausibilityWarning& w : s.warnings) {
    std::cout << PlausibilitySeverityName(w.severity) << ": " << w.code << ": "
              << w.message << "\n";
  }
  return s;
}

SyntheticBlockOptions BlockOptions() {
  SyntheticBlockOptions options;
  options.num_tie_points = 600;
  return options;
}

const PlausibilityWarning* Find(const std::vector<PlausibilityWarning>& ws,
                                const std::string& code) {
  for (const PlausibilityWarning& w : ws) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

std::set<std::string> Codes(const std::vector<PlausibilityWarning>& ws) {
  std::set<std::string> codes;
  for (const PlausibilityWarning& w : ws) codes.insert(w.code);
  return codes;
}

std::set<std::string> Items(const PlausibilityWarning& w) {
  return {w.items.begin(), w.items.end()};
}

// One image ("a.tif", camera 1), adjusted: a block for the checks that
// read only the summary's counts.
std::pair<Project, BundleAdjustmentResult> OneImageBlock() {
  Project project;
  Camera camera;
  camera.camera_id = 1;
  project.cameras[1] = camera;
  Image image;
  image.image_id = 1;
  image.name = "a.tif";
  image.camera_id = 1;
  project.images.push_back(image);
  BundleAdjustmentResult result;
  AdjustedImage adjusted;
  adjusted.image_id = 1;
  result.images.push_back(adjusted);
  return {project, result};
}

TEST(Plausibility, Nominal) {
  const Solved s = Solve(MakeSyntheticBlock(BlockOptions()));
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  EXPECT_TRUE(s.warnings.empty())
      << s.warnings.size() << " warnings, first " << s.warnings.front().message;
  EXPECT_FALSE(StrictPlausibilityFailure(s.warnings).has_value());
}

TEST(Plausibility, AttitudesOffByFiveDegreesNameTheirImages) {
  // Consumer-grade attitudes (a drone gimbal's XMP): sigma 0.5 deg.
  SyntheticBlockOptions options = BlockOptions();
  options.imu_sigma_rad = Eigen::Vector3d::Constant(DegToRad(0.5));
  SyntheticBlock block = MakeSyntheticBlock(options);
  // Three images, one per strip, roll / pitch / yaw off by 5 deg.
  const std::vector<int> bad = {4, 11, 19};
  std::set<std::string> names;
  for (size_t k = 0; k < bad.size(); ++k) {
    Image& image = block.project.images[bad[k]];
    image.gnss_imu.roll_pitch_yaw_rad[k] += DegToRad(5.0);
    names.insert(image.name);
  }
  const Solved s = Solve(block);
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  const PlausibilityWarning* rotation = Find(s.warnings, "rotation_vs_prior");
  ASSERT_NE(rotation, nullptr);
  EXPECT_EQ(Items(*rotation), names) << rotation->message;
  EXPECT_EQ(rotation->severity, PlausibilitySeverity::WARNING);
  // In the project's angle unit (5 deg = 5.56 gon, plus the 0.5 deg noise).
  EXPECT_NE(rotation->message.find("by more than 3.33 gon: "),
            std::string::npos)
      << rotation->message;
  const PlausibilityWarning* imu = Find(s.warnings, "imu_residuals");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(Items(*imu), names) << imu->message;
  EXPECT_EQ(Codes(s.warnings),
            (std::set<std::string>{"imu_residuals", "rotation_vs_prior"}));
  const std::optional<std::string> failure =
      StrictPlausibilityFailure(s.warnings);
  ASSERT_TRUE(failure.has_value());
  EXPECT_NE(failure->find("rotation_vs_prior"), std::string::npos) << *failure;
  EXPECT_NE(failure->find("imu_residuals"), std::string::npos) << *failure;
}

// The same blunders with metric attitudes (sigma 5.5 mgon: 5 deg is 1000
// sigma) defeat today's adjuster: the IMU observations pull the three images
// away in its first passes, the robust pass rejects most tie observations of
// the block and the adjustment ends with summary.success all the same.
// Whatever the adjuster makes of them, such a block must not pass --strict.
TEST(Plausibility, MetricAttitudeBlundersNeverPassStrict) {
  SyntheticBlock block = MakeSyntheticBlock(BlockOptions());
  const std::vector<int> bad = {4, 11, 19};
  for (size_t k = 0; k < bad.size(); ++k)
    block.project.images[bad[k]].gnss_imu.roll_pitch_yaw_rad[k] +=
        DegToRad(5.0);
  const Solved s = Solve(block);
  EXPECT_FALSE(s.warnings.empty());
  EXPECT_TRUE(StrictPlausibilityFailure(s.warnings).has_value());
}

TEST(Plausibility, GnssOffByTwentyMetresNamesItsImage) {
  SyntheticBlock block = MakeSyntheticBlock(BlockOptions());
  Image& image = block.project.images[9];
  image.gnss_imu.position_in_mapping += Eigen::Vector3d(12.0, -16.0, 0.0);
  const Solved s = Solve(block);
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  const PlausibilityWarning* gnss = Find(s.warnings, "gnss_residuals");
  ASSERT_NE(gnss, nullptr);
  EXPECT_EQ(Items(*gnss), std::set<std::string>{image.name}) << gnss->message;
  // Rejected by data snooping, judged all the same.
  EXPECT_NE(gnss->message.find("rejected"), std::string::npos) << gnss->message;
  // Nothing else is named. (The 200-sigma position pulls the image in the
  // adjuster's first passes, so that most of its tie observations are
  // rejected before data snooping removes the position: weak_image may name
  // it too.)
  for (const PlausibilityWarning& w : s.warnings) {
    EXPECT_EQ(Items(w), std::set<std::string>{image.name})
        << w.code << ": " << w.message;
  }
}

TEST(Plausibility, TwoRayTiePointsMakeAWeakBlock) {
  SyntheticBlock block = MakeSyntheticBlock(BlockOptions());
  // Every tie point keeps the first two of its measurements.
  std::map<PointId, int> kept;
  std::vector<ImageMeasurement> two_ray;
  for (const ImageMeasurement& m : block.tie_measurements) {
    if (kept[m.point_id]++ < 2) two_ray.push_back(m);
  }
  block.tie_measurements = two_ray;
  const Solved s = Solve(block);
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  const PlausibilityWarning* w = Find(s.warnings, "two_ray_points");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->message.find("(100 %"), std::string::npos) << w->message;
  EXPECT_TRUE(StrictPlausibilityFailure(s.warnings).has_value());
}

TEST(Plausibility, WeakImageAndSingleRayPoints) {
  SyntheticBlock block = MakeSyntheticBlock(BlockOptions());
  // Image 13 keeps only the measurements in the left third of its format
  // (3 of 9 cells).
  const Image& weak = block.project.images[12];
  const double third_mm = block.project.cameras.at(1).WidthMm() / 6.0;
  std::vector<ImageMeasurement> ties;
  for (const ImageMeasurement& m : block.tie_measurements) {
    if (m.image_id == weak.image_id && m.xy_mm.x() > -third_mm) continue;
    ties.push_back(m);
  }
  block.tie_measurements = ties;
  // ICP7 and GCP2 keep one measurement each.
  std::map<std::string, PointId> ids;
  for (const GroundPoint& p : block.project.ground_points)
    ids[p.name] = p.point_id;
  std::map<PointId, int> count;
  std::vector<ImageMeasurement> measurements;
  for (const ImageMeasurement& m : block.project.measurements) {
    if (m.image_id == weak.image_id && m.xy_mm.x() > -third_mm) continue;
    if ((m.point_id == ids.at("ICP7") || m.point_id == ids.at("GCP2")) &&
        count[m.point_id]++ > 0) {
      continue;
    }
    measurements.push_back(m);
  }
  block.project.measurements = measurements;
  const Solved s = Solve(block);
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  const PlausibilityWarning* w = Find(s.warnings, "weak_image");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(Items(*w), std::set<std::string>{weak.name}) << w->message;
  EXPECT_NE(w->message.find("3 of 9 cells"), std::string::npos) << w->message;
  const PlausibilityWarning* rays = Find(s.warnings, "single_ray_points");
  ASSERT_NE(rays, nullptr);
  EXPECT_EQ(Items(*rays), (std::set<std::string>{"GCP2", "ICP7"}))
      << rays->message;
}

TEST(Plausibility, WrongStatedSigmasShowInGroupSigma0) {
  SyntheticBlock block = MakeSyntheticBlock(BlockOptions());
  // GNSS noise 0.1 m stated as 0.03 m (sigma0 ~ 3: a WARNING); IMU noise
  // 5.5 / 8.9 mgon stated 5 times larger (sigma0 ~ 0.2: a NOTE). Without
  // data snooping, which would otherwise remove most GNSS positions (and
  // rejected_share say so).
  block.project.stochastic.gnss_sigma_m *= 0.3;
  block.project.stochastic.imu_sigma_rad *= 5.0;
  const Solved s = Solve(block, /*data_snooping=*/false);
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  bool gnss = false, imu = false;
  for (const PlausibilityWarning& w : s.warnings) {
    if (w.code != "sigma0_group") continue;
    if (w.message.find("the gnss group") != std::string::npos) {
      gnss = true;
      EXPECT_EQ(w.severity, PlausibilitySeverity::WARNING) << w.message;
    }
    if (w.message.find("the imu group") != std::string::npos) {
      imu = true;
      EXPECT_EQ(w.severity, PlausibilitySeverity::NOTE) << w.message;
    }
  }
  EXPECT_TRUE(gnss);
  EXPECT_TRUE(imu);
}

TEST(Plausibility, ManyTieBlundersShowAsRejectedShare) {
  SyntheticBlock block = MakeSyntheticBlock(BlockOptions());
  // Every third tie measurement off by 10 to 50 px (0.2 to 1 mm).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> size(0.2, 1.0), angle(0, 2 * kPi);
  for (size_t k = 0; k < block.tie_measurements.size(); k += 3) {
    const double e = size(rng), a = angle(rng);
    block.tie_measurements[k].xy_mm +=
        e * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  const Solved s = Solve(block);
  ASSERT_TRUE(s.summary.success) << s.summary.BriefReport();
  const PlausibilityWarning* w = Find(s.warnings, "rejected_share");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->message.find("tie-point image observations"), std::string::npos)
      << w->message;
}

TEST(Plausibility, StrictFailsOnWarningsNotOnNotes) {
  std::vector<PlausibilityWarning> warnings;
  EXPECT_FALSE(StrictPlausibilityFailure(warnings).has_value());
  PlausibilityWarning note;
  note.code = "sigma0_group";
  note.severity = PlausibilitySeverity::NOTE;
  note.message = "sigma0 of the gnss group is 0.2";
  warnings.push_back(note);
  EXPECT_FALSE(StrictPlausibilityFailure(warnings).has_value());
  PlausibilityWarning warning;
  warning.code = "two_ray_points";
  warning.message = "90 of 100 tie points have two rays only";
  warnings.push_back(warning);
  warnings.push_back(warning);
  const std::optional<std::string> failure =
      StrictPlausibilityFailure(warnings);
  ASSERT_TRUE(failure.has_value());
  EXPECT_EQ(*failure, "plausibility (--strict): 2 warnings: two_ray_points");
}

TEST(Plausibility, DroppedTiePoints) {
  const auto [project, result] = OneImageBlock();
  BundleAdjustmentSummary summary;
  summary.num_tie_points = 70;
  summary.num_dropped_points = 30;
  const std::vector<PlausibilityWarning> warnings =
      CheckPlausibility(project, {}, summary, result, {});
  const PlausibilityWarning* w = Find(warnings, "dropped_points");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->message,
            "30 of 100 tie points (30 %, limit 20 %) were dropped without "
            "two usable rays");
  summary.num_dropped_points = 17;  // 17 of 87: 19.5 %
  EXPECT_EQ(Find(CheckPlausibility(project, {}, summary, result, {}),
                 "dropped_points"),
            nullptr);
}

// Each group against its own limit and under its own name: 25 of 100 tie
// observations (25 % > 20 %), 4 of 10 GNSS positions (40 % > 30 %, named by
// image), 3 of 10 IMU attitudes (30 %, at the limit: not reported), 2 of 4
// GCP coordinates and 1 of 2 control image observations (50 % > 30 %); the
// calibration priors are never judged.
TEST(Plausibility, RejectedSharesNameTheirGroupAndLimit) {
  const auto [project, result] = OneImageBlock();
  BundleAdjustmentSummary summary;
  auto group = [&](ObservationGroup g, int active, int rejected) {
    ResidualGroupStatistics s;
    s.group = g;
    s.num_observations = active;
    s.num_rejected = rejected;
    summary.groups.push_back(s);
  };
  group(ObservationGroup::TIE_IMAGE, 75, 25);
  group(ObservationGroup::GNSS, 6, 4);
  group(ObservationGroup::IMU, 7, 3);
  group(ObservationGroup::GCP, 2, 2);
  group(ObservationGroup::CONTROL_IMAGE, 1, 1);
  group(ObservationGroup::PRIOR, 0, 5);
  for (const char* image : {"g1", "g2", "g3", "g4"}) {
    RejectedObservation r;
    r.group = ObservationGroup::GNSS;
    r.image = image;
    summary.rejected.push_back(r);
  }
  RejectedObservation imu;
  imu.group = ObservationGroup::IMU;
  imu.image = "i1";
  summary.rejected.push_back(imu);
  std::vector<const PlausibilityWarning*> shares;
  const std::vector<PlausibilityWarning> warnings =
      CheckPlausibility(project, {}, summary, result, {});
  for (const PlausibilityWarning& w : warnings) {
    if (w.code == "rejected_share") shares.push_back(&w);
  }
  ASSERT_EQ(shares.size(), 4u);
  EXPECT_EQ(shares[0]->message,
            "25 of 100 tie-point image observations (25 %, limit 20 %) were "
            "rejected as blunders");
  EXPECT_TRUE(shares[0]->items.empty());
  EXPECT_EQ(shares[1]->message,
            "4 of 10 GNSS positions (40 %, limit 30 %) were rejected as "
            "blunders: g1, g2, g3, g4");
  EXPECT_EQ(shares[1]->items,
            (std::vector<std::string>{"g1", "g2", "g3", "g4"}));
  EXPECT_EQ(shares[2]->message,
            "2 of 4 control point coordinates (50 %, limit 30 %) were "
            "rejected as blunders");
  EXPECT_EQ(shares[3]->message,
            "1 of 2 control point image observations (50 %, limit 30 %) were "
            "rejected as blunders");
  for (const PlausibilityWarning* w : shares) {
    EXPECT_EQ(w->severity, PlausibilitySeverity::WARNING);
  }
}

TEST(Plausibility, ReEstimatedGnssImuSigmasAreNotes) {
  const auto [project, result] = OneImageBlock();
  BundleAdjustmentSummary summary;
  summary.gnss_sigma_factor = 4.2;  // consumer GNSS 4.2 x worse than stated
  summary.imu_sigma_factor = 1.5;   // within [0.3, 2]
  int notes = 0;
  for (const PlausibilityWarning& w :
       CheckPlausibility(project, {}, summary, result, {})) {
    if (w.code != "sigma0_group") continue;
    ++notes;
    EXPECT_EQ(w.severity, PlausibilitySeverity::NOTE);
    EXPECT_EQ(w.message,
              "the gnss sigma was re-estimated as 4.2 x the stated one "
              "(variance component): the stated sigma is too optimistic");
  }
  EXPECT_EQ(notes, 1);
}

TEST(Plausibility, EmptyResultGivesNoWarnings) {
  const Project project;
  EXPECT_TRUE(
      CheckPlausibility(
          project, {}, BundleAdjustmentSummary(), BundleAdjustmentResult(), {})
          .empty());
}

TEST(PlausibilityOptions, Check) {
  EXPECT_TRUE(PlausibilityOptions().Check());
  auto broken = [](auto mutate) {
    PlausibilityOptions o;
    mutate(&o);
    return o.Check();
  };
  EXPECT_FALSE(broken([](auto* o) { o->max_normalized_residual = 0.0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_group_sigma0 = 0.9; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_group_sigma0 = 1.1; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_group_sigma0 = 0.0; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_group_redundancy = 0.5; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_rotation_vs_prior_rad = 0.0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_rejected_share_tie = 0.0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_rejected_share_gnss = 1.5; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_rejected_share_imu = -0.1; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_rejected_share_control = 0.0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_two_ray_share = 0.0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_dropped_share = 1.1; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_tie_points = -1; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_image_points = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_grid_cells = 10; }));
  EXPECT_FALSE(broken([](auto* o) { o->min_grid_cells = 0; }));
  EXPECT_FALSE(broken([](auto* o) { o->max_named_items = 0; }));
}

TEST(PlausibilitySeverity, NamesRoundTrip) {
  for (PlausibilitySeverity s :
       {PlausibilitySeverity::NOTE, PlausibilitySeverity::WARNING}) {
    EXPECT_EQ(ParsePlausibilitySeverity(PlausibilitySeverityName(s)), s);
  }
  EXPECT_FALSE(ParsePlausibilitySeverity("error").has_value());
}

}  // namespace
}  // namespace aat

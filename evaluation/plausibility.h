// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Plausibility of an integrated adjustment (issue 13 item 6). A bundle
// adjustment that converged is not necessarily a good one: consumer-grade
// attitudes off by degrees, data snooping that threw out half the GNSS
// positions, or a block held together by two-ray points all end with
// summary.success. CheckPlausibility() looks at what the adjustment produced
// and returns one warning per finding, each with a stable code:
//
//   gnss_residuals     GNSS positions off the adjusted block by more than
//                      k sigma (including observations rejected as blunders)
//   imu_residuals      the same for the IMU attitudes
//   rotation_vs_prior  adjusted attitudes that differ from the GNSS/IMU prior
//                      (direct georeferencing) by more than an absolute angle
//   sigma0_group       an observation group whose a-posteriori sigma0 says
//                      its stated sigma is wrong by a large factor
//   rejected_share     a large share of a group rejected as blunders
//   dropped_points     a large share of the tie points dropped (fewer than
//                      two usable rays left)
//   two_ray_points     most tie points measured in two images only
//   weak_image         images with few image points or with points in few
//                      cells of a 3 x 3 grid over the format
//   single_ray_points  control or check points measured in one image only
//
// Residuals here are those of the observations against the final adjusted
// block, recomputed from the observation equations (core/
// sensor_orientation.h, as in adjustment/cost_functors.h) for every image
// with GNSS/IMU, so that the observations data snooping rejected are judged
// too: the adjustment itself reports residuals of active observations only.
// Sigmas are the ones the adjustment used: the stated sigma times the
// variance-component factor where it re-estimated the GNSS/IMU sigmas
// (BundleAdjustmentOptions::estimate_gnss_imu_sigmas; a factor outside the
// sigma0 limits is itself a NOTE).
// Standardised residuals |v| / sigma are used, not Baarda's w = v / (sigma
// sqrt(r)): a rejected observation has no redundancy number. |v| / sigma <=
// |w|, so a threshold on |v| / sigma is conservative.
//
// Severities: WARNING means the adjusted orientation itself is suspect;
// NOTE means only the stated sigmas are wrong while the adjustment's
// weighting is not (a sigma too pessimistic, or one the adjustment
// re-estimated).
// --strict (StrictPlausibilityFailure) fails on warnings, not on notes.

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"
#include "core/types.h"
#include "core/units.h"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace aat {

enum class PlausibilitySeverity { NOTE, WARNING };

// "note", "warning".
const char* PlausibilitySeverityName(PlausibilitySeverity severity);
// Inverse of PlausibilitySeverityName; std::nullopt for any other text.
std::optional<PlausibilitySeverity> ParsePlausibilitySeverity(
    const std::string& name);

struct PlausibilityWarning {
  // One of the codes listed at the top of this file; stable (scripts and
  // tests match on it).
  std::string code;
  PlausibilitySeverity severity = PlausibilitySeverity::WARNING;
  // One line naming the group, image(s) or point(s) and the values (angles
  // in the project's angle unit), e.g. "adjusted attitudes of 2 of 24
  // images differ from the GNSS/IMU prior by more than 3 deg: img_3.tif
  // 5.01 deg, img_7.tif 4.98 deg".
  std::string message;
  // The images (or point names for single_ray_points) the warning is about,
  // all of them (the message names the first max_named_items); empty for a
  // block-wide finding.
  std::vector<std::string> items;
};

// Thresholds. They are meant for any block, metric or consumer grade; each
// comment says why a photogrammetrist would raise the flag there.
struct PlausibilityOptions {
  // A GNSS or IMU observation is implausible when a component of its
  // residual exceeds this many of its stated sigmas. Data snooping already
  // rejects |w| > 3.29 (alpha = 0.1 %); at 5 sigma a Gaussian error occurs
  // with probability 6e-7, so what is left is a gross error or a stated
  // sigma far too optimistic, not noise. > 0.
  double max_normalized_residual = 5.0;

  // Group sigma0 (sqrt(v'Pv / sum r)) outside [min, max] means the stated
  // sigma of the group is wrong by that factor. With redundancy r the
  // estimate scatters by about 1 / sqrt(2 r) (0.16 at r = 20), so 2 and 0.3
  // are far outside chance. Above 2 the group is over-weighted by a factor
  // > 4 and pulls the block (a WARNING); below 0.3 it is under-weighted by
  // > 10 and the predicted precision is too pessimistic (a NOTE). Groups
  // with a redundancy below `min_group_redundancy` are not judged: their
  // sigma0 is too uncertain. max > 1 > min > 0; min_group_redundancy >= 1.
  double max_group_sigma0 = 2.0;
  double min_group_sigma0 = 0.3;
  double min_group_redundancy = 10.0;

  // Adjusted attitude versus its GNSS/IMU prior: the angle of
  // R_prior^T R_adjusted, the prior brought to the adjusted mounting first
  // (a boresight misalignment is a calibration result, not an implausible
  // attitude). Absolute, whatever the stated IMU sigma: a metric IMU is
  // good to 0.01 deg, a drone gimbal to about 1 deg in roll and pitch and a
  // few in yaw; above 3 deg the prior was not a usable approximation (the
  // footprint moves by 5 % of the flying height, guided matching and pair
  // selection assumed it) and either the metadata or the adjustment is
  // wrong. rad, > 0.
  double max_rotation_vs_prior_rad = DegToRad(3.0);

  // Share of a group's observations rejected as blunders, rejected / (active
  // + rejected). Automatic tie points carry a few percent of mismatches;
  // above 20 % the matching (or the priors it was guided by) failed in part
  // of the block. A GNSS/IMU system has occasional outliers (cycle slips, a
  // gimbal that had not settled); when more than 30 % of them are rejected
  // the trajectory or its time synchronisation is wrong, not a few epochs.
  // Control (GCP coordinates and their image measurements) as GNSS/IMU. In
  // (0, 1].
  double max_rejected_share_tie = 0.2;
  double max_rejected_share_gnss = 0.3;
  double max_rejected_share_imu = 0.3;
  double max_rejected_share_control = 0.3;
  // Share of the tie points the adjustment dropped for want of two usable
  // rays (summary.num_dropped_points of all tie points): like rejected tie
  // observations, at most a few percent in a healthy block; 20 % means
  // whole images lost their connections. In (0, 1].
  double max_dropped_share = 0.2;

  // Share of two-ray tie points above which the block is weak. A two-ray
  // point has one redundant coordinate (its y-parallax): a mismatch along
  // the epipolar line is not detectable and its height is uncontrolled.
  // With 60 % forward and 20-30 % side overlap a fully matched block has
  // about 3.5 rays per point and 30-40 % two-ray points; above 60 % the
  // multi-image connections (triple overlap, across strips) are missing.
  // Judged with at least `min_tie_points` tie points. In (0, 1].
  double max_two_ray_share = 0.6;
  int min_tie_points = 20;

  // An image is weakly tied with fewer image points (tie and control rays)
  // than this. Six points in the von Gruber positions orient an image;
  // three in each of the six regions keep every region determined when one
  // of its points is a blunder and make that blunder detectable: 18.
  // Automatic matching gives hundreds, so an image below 18 has lost its
  // tie points and its orientation leans on GNSS/IMU. >= 1.
  int min_image_points = 18;
  // ... or when its points fall into fewer than this many cells of a 3 x 3
  // grid over the image format. Points along one band (3 cells) leave the
  // rotation about it open, a quadrant (4) a short lever; an image at the
  // end of a strip in a 60 % overlap block still covers 6. In 1..9.
  int min_grid_cells = 5;

  // Names listed in one message before "... (n in all)"; >= 1.
  int max_named_items = 8;

  bool Check() const;
};

// Checks the adjusted block. `project` is the adjusted project (its GNSS/IMU
// observations, stochastic model and angle unit), `tie_measurements` the tie
// image measurements given to the adjustment (ids as there), `summary` and
// `result` what BundleAdjuster::Solve returned, `prior_orientations` the
// GNSS/IMU priors by direct georeferencing under the a-priori calibration
// (project.calibration), e.g. matching/pairs.h PriorExteriorOrientations;
// images without an attitude observation (has_attitude false) are not
// compared with their prior. Sigmas are the per-observation ones where the
// input has them, else the project's stochastic model, times
// summary.gnss_sigma_factor / imu_sigma_factor (adjustment sigma overrides
// are not seen). Returns the findings in the order of the list at
// the top of this file; empty for a plausible block or an empty result.
// THROW_CHECK(options.Check()).
std::vector<PlausibilityWarning> CheckPlausibility(
    const Project& project,
    const std::vector<ImageMeasurement>& tie_measurements,
    const BundleAdjustmentSummary& summary,
    const BundleAdjustmentResult& result,
    const std::map<ImageId, ExteriorOrientation>& prior_orientations,
    const PlausibilityOptions& options = PlausibilityOptions());

// What --strict makes of `warnings`: a failure message naming the codes
// ("plausibility (--strict): 2 warnings: rotation_vs_prior, imu_residuals")
// when any is of severity WARNING, else std::nullopt (notes never fail).
std::optional<std::string> StrictPlausibilityFailure(
    const std::vector<PlausibilityWarning>& warnings);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Stated precision against a known truth (the simulator's): normalised errors
// z = (estimate - truth) / sigma of every adjusted parameter, grouped so that
// a Monte Carlo over simulation seeds can check that the sigma an adjustment
// states are the scatter it has (bench/precision_monte_carlo.cc and the
// adjustment's statistical tests). With honest sigma, z is close to N(0, 1):
// RMS(z) near 1 and about 95 % of |z| within 2.
//
// Groups are kept apart on purpose: EO positions and EO angles per axis, and
// every calibration parameter by name, so that an error in one kind of sigma
// (say the angles, by a factor 2) is not averaged away by the others.

#include "adjustment/bundle_adjuster.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace aat {

struct NormalisedErrors {
  // Per image: X0, Y0, Z0 and omega, phi, kappa of the images with sigma.
  std::vector<double> position[3];
  std::vector<double> angle[3];
  // Per calibration parameter with sigma > 0, by its summary name
  // ("boresight_roll", "gnss_shift_z", "dc", "strip3.gnss_drift_x", ...).
  std::map<std::string, std::vector<double>> calibration;

  // Appends the values of `other` (pooling seeds).
  void Append(const NormalisedErrors& other);
};

// Normalised errors of an adjustment's images and calibration against the
// true EO (by image id) and the true calibration. Angle differences are
// wrapped to (-pi, pi]; interior parameters compare the estimated
// correction of the certificate with truth.InteriorCorrection. Parameters
// without a truth counterpart (or sigma 0) are left out.
NormalisedErrors NormalisedErrorsAgainstTruth(
    const BundleAdjustmentResult& result,
    const BundleAdjustmentSummary& summary,
    const std::map<ImageId, ExteriorOrientation>& true_eo,
    const SystemCalibration& true_calibration);

// The true value of a calibration parameter named as in the summary, or
// false when the name has no counterpart in `truth`.
bool TrueCalibrationValue(const SystemCalibration& truth,
                          const std::string& name,
                          double* value);

struct NormalisedErrorStatistics {
  int count = 0;
  double mean = 0.0;
  double rms = 0.0;
  double share_within_2 = 0.0;  // share of |z| <= 2, in [0, 1]
};
NormalisedErrorStatistics StatisticsOf(const std::vector<double>& z);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Evaluation of a sensor orientation (DESIGN.md section 4; seed tables 6-8):
//  - accuracy at independent check points (ICPs) by multi-ray least-squares
//    forward intersection with a given, fixed orientation (DSO: EO from
//    GNSS/IMU plus a calibration; or any other EO set);
//  - stereo models: every pair of consecutive images of a strip; two-ray
//    intersection of the ICPs in it, and per model the RMS y-parallax of its
//    tie points in the normal case (evaluation/y_parallax.h);
//  - the direct sensor orientation of a project under a calibration.
// The integrated sensor orientation (ISO) is adjusted by
// adjustment/bundle_adjuster.h; its ICP accuracy comes from the adjusted
// check points (pipeline's `aat evaluate` joins the two).

#include "adjustment/bundle_adjuster.h"
#include "adjustment/intersection.h"
#include "core/scene.h"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace aat {

struct EvaluationOptions {
  IntersectionOptions intersection;
  // Y-parallax thresholds of the share of models above them, um (seed
  // table 7: 10 and 20 um); each > 0.
  std::vector<double> y_parallax_thresholds_um = {10.0, 20.0};
  // A model needs at least this many common tie points for its RMS
  // y-parallax; >= 1.
  int min_model_tie_points = 5;

  bool Check() const;
};

// The error of one check point: estimated minus known, mapping frame.
struct CheckPointError {
  std::string name;
  Eigen::Vector3d known_in_mapping = Eigen::Vector3d::Zero();
  Eigen::Vector3d error_m = Eigen::Vector3d::Zero();
  // Predicted standard deviation of the estimate, m (0 when unknown).
  Eigen::Vector3d predicted_sigma_m = Eigen::Vector3d::Zero();
  int num_rays = 0;
  // Stereo model evaluations: the model's index in StereoModelsReport.
  int model_index = -1;
};

// Statistics over check points.
struct CheckPointAccuracy {
  int num_points = 0;
  Eigen::Vector3d rms_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_abs_m = Eigen::Vector3d::Zero();
  // RMS expected from the covariance: sqrt(mean of predicted variances);
  // zero when no point has a prediction.
  Eigen::Vector3d predicted_rms_m = Eigen::Vector3d::Zero();
  // Pooled a-posteriori sigma0 of the forward intersections (image space,
  // um): sqrt(sum of squared whitened residuals / sum of redundancies) times
  // the image sigma; 0 without redundancy.
  double sigma0_um = 0.0;
  int redundancy = 0;
  int num_failed = 0;  // points measured but not intersectable
  std::vector<CheckPointError> points;
};

// Fills the statistics of `accuracy` from accuracy->points.
void SummarizeCheckPoints(CheckPointAccuracy* accuracy);

// Oriented block under evaluation: EO of every image (by id) and the
// cameras (with any interior corrections applied).
struct OrientedBlock {
  std::map<ImageId, ExteriorOrientation> eos;
  std::map<CameraId, Camera> cameras;
};

// The cameras of `project` with `calibration`'s interior corrections.
std::map<CameraId, Camera> CalibratedCameras(
    const Project& project, const SystemCalibration& calibration);

// Direct sensor orientation: EO of every image with GNSS position and
// attitude from DirectGeoreference under `calibration` (time offset with
// the trajectory velocity), cameras calibrated.
OrientedBlock DirectSensorOrientation(const Project& project,
                                      const SystemCalibration& calibration);

// Multi-ray forward intersection of every check point (role CHECK) of the
// project with the block's EO held fixed; points seen in fewer than two
// oriented images count as failed.
CheckPointAccuracy EvaluateCheckPoints(const Project& project,
                                       const OrientedBlock& block,
                                       const EvaluationOptions& options);

// Check-point accuracy of an adjusted block (ISO, AAT): the check points
// never entered the adjustment; they are forward-intersected with its EO
// and cameras held, exactly as EvaluateCheckPoints does for DSO, and their
// predicted sigma is the adjustment's CheckPointPrediction (the
// intersection's own noise plus the covariance of the EO and interior
// parameters of its rays; zero where none was computed).
CheckPointAccuracy EvaluateAdjustedCheckPoints(
    const Project& project,
    const BundleAdjustmentResult& result,
    const EvaluationOptions& options);

// The oriented block of an adjustment's result.
OrientedBlock BlockOf(const BundleAdjustmentResult& result);

struct StereoModel {
  StripId strip_id = kInvalidStripId;
  ImageId left = kInvalidImageId;
  ImageId right = kInvalidImageId;
  int num_tie_points = 0;
  // RMS y-parallax of the model's tie points, um at the scale of c; empty
  // with fewer than options.min_model_tie_points common tie points.
  std::optional<double> rms_y_parallax_um;
  int num_check_points = 0;
};

struct StereoModelsReport {
  std::vector<StereoModel> models;
  // ICP accuracy over all models (every ICP of every model, two rays each).
  CheckPointAccuracy check_points;
  // sigma0,rel: the average of the models' RMS y-parallaxes, um (seed
  // table 7).
  double sigma0_rel_um = 0.0;
  int num_models_with_parallax = 0;
  // Share (0..1) of the models with a y-parallax whose RMS exceeds each
  // threshold of options.y_parallax_thresholds_um, in that order.
  std::vector<double> share_above;
  std::vector<double> thresholds_um;
};

// Every pair of consecutive images (by time) of a strip is a model.
StereoModelsReport EvaluateStereoModels(
    const Project& project,
    const OrientedBlock& block,
    const std::vector<ImageMeasurement>& tie_measurements,
    const EvaluationOptions& options);

// Ties the calibration groups of `config` to their a-priori values (PRIOR)
// with the given standard deviations, for an ISO that "holds" a calibration
// from a previous adjustment: its predicted accuracy then includes the
// calibration's own uncertainty. `sigma_of` maps parameter names of
// CalibrationParameterEstimate ("boresight_roll", "gnss_shift_x", "dc",
// "dx0", ...) to sigmas in the adjustment's units (rad, m, mm); a group
// with any component missing (or sigma <= 0) stays as it is. Correlations
// between the parameters are not carried over.
void TieCalibrationToPrior(const std::map<std::string, double>& sigma_of,
                           BundleAdjustmentConfig* config);

// Holds a calibration with its full covariance: the groups of
// TieCalibrationToPrior become PRIOR and config->calibration_prior carries
// the covariance sigma_i sigma_j rho_ij of the named parameters (strip
// parameters left out), so that correlated parameters (dc and the GNSS Z
// shift of a single flying height) enter as their joint uncertainty rather
// than as independent sigmas. Units of the adjustment (rad, m, s, mm);
// `correlation` is names.size() square.
void HoldCalibrationWithCovariance(const std::vector<std::string>& names,
                                   const Eigen::VectorXd& sigma,
                                   const Eigen::MatrixXd& correlation,
                                   BundleAdjustmentConfig* config);

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// DIR/summary.yaml of `aat run` (pipeline/run_pipeline.h): the headline
// figures, written at the end of a run and read back when a later run skips
// the adjustment and the stages after it, and the calibration against the
// simulator's truth.

#include "adjustment/bundle_adjuster.h"
#include "core/sensor_orientation.h"
#include "pipeline/run_pipeline.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace aat {

// The text of summary.yaml. Figures that were not computed are null, with
// the reason. `truth`: the simulator's calibration, when there is one;
// `gnss_residuals`: per image name the adjusted projection centre minus the
// GNSS-derived one (mapping frame, m).
std::string SummaryYaml(
    const RunPipelineSummary& s,
    const BundleAdjustmentSummary& adjustment,
    const std::optional<SystemCalibration>& truth,
    const std::vector<std::pair<std::string, Eigen::Vector3d>>& gnss_residuals);

// Reads the headline figures of a summary.yaml into `s` (nulls as zeros;
// num_check_points, has_iso and aat_label say what was computed).
void ReadSummaryYaml(const std::string& path, RunPipelineSummary* s);

}  // namespace aat

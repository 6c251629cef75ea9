// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The hand-made block of the `aat run` tests (run_pipeline_test.cc without
// the simulator's rendered-small preset, fault_test.cc): small enough that a
// whole run takes seconds.

#include <string>

namespace aat::testing {

// Writes DIR/project.yaml, DIR/gnss.csv and DIR/images/img1..8.png: two
// east-west strips of four views each (base 120 m, strip spacing 200 m,
// 500 m above a textured plane), exact GNSS/IMU. `yaw_error_deg` is added
// to the GNSS/IMU yaw of the sixth image (a gross heading error the heading
// check corrects). Returns the project path. `aat run` flags for it:
// kHandMadeBlockFlags.
std::string WriteHandMadeBlock(const std::string& dir,
                               double yaw_error_deg = 0.0);

inline constexpr const char* kHandMadeBlockFlags =
    "--calibration 0 --terrain-height 0 --terrain-range 50";

}  // namespace aat::testing

// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Named simulation presets of `aat simulate --preset NAME` (issue 3).
//
// `fredrikstad`: a replica of the seed paper's test (Wegmann, section 4 and
// table 3; OEEPE test "Integrated Sensor Orientation"): the Fredrikstad test
// field (Norway, field centre and mapping-frame origin 59.2 N 10.95 E, CRS
// EPSG:32632 with ellipsoidal heights) of 5 km (east) x 6 km (north) with 51
// signalised ground points (7 x 7 jittered grid + 2), gentle relief (60 m
// +- 20 m), a film camera c = 153 mm, 230 x 230 mm (scanned at 12.5 um),
// forward and side overlap 60 %, and three flights (B = air base, A = strip
// spacing, both 0.4 * 230 mm * scale):
//   cal5000   1:5000 (765 m above ground, B = A = 460 m): two east-west
//             strips (y = -230, +230 m, x from -2500 to 2500 m) and two
//             north-south strips (x = -230, +230 m, y from -3000 to 3000 m),
//             each flown twice in opposite directions.
//   cal10000  1:10000 (1530 m, B = A = 920 m): four north-south strips
//             (x = -1380, -460, 460, 1380 m, y from -3000 to 3000 m) and one
//             east-west cross strip (y = 0); the cross strip and the strip at
//             x = -460 m are flown twice in opposite directions.
//   test5000  1:5000: nine north-south strips (x = -1840 ... 1840 m every
//             460 m) and two east-west crossing strips (y = -2500, +2500 m).
// Every strip carries one extra exposure beyond each end of its segment.
// The true system calibration is the seed's table 5 (TrueCalibrationOptions
// defaults), the noise the seed's table 3.
//
// Projects written (simulation/simulation_writer.h): cal5000, cal10000,
// cal_both (both calibration flights in one project) with all 51 ground
// points as control, and test5000 with 49 check points (all but the two
// points nearest the field's SW and NE corners, CheckPointRule).

#include <optional>
#include <string>
#include <vector>

#include "simulation/block_simulator.h"
#include "simulation/simulation_writer.h"

namespace aat {

struct SimulationPreset {
  std::string name;
  std::string description;
  SimulationOptions options;
  std::vector<SimulatedProjectSpec> projects;
};

// The `fredrikstad` preset (see above).
SimulationPreset FredrikstadPreset();

// The preset of a name, std::nullopt when unknown.
std::optional<SimulationPreset> MakeSimulationPreset(const std::string& name);
// Names MakeSimulationPreset knows.
std::vector<std::string> SimulationPresetNames();

}  // namespace aat

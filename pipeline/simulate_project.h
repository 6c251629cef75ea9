// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// `aat simulate` (pipeline/simulate_command.cc maps its flags): a simulated
// block with ground truth written as project folders (simulation/
// block_simulator.h, simulation/simulation_writer.h).

#include "simulation/presets.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace aat {

// "a, b, c": names in a message.
std::string JoinNames(const std::vector<std::string>& names);

// Simulates the block of `preset` (named `preset_name`, its options with the
// flags applied) and writes the projects named in `projects` (all when
// empty) into out_dir/<project>; a line per project and the rendering times
// go to `out`. Throws std::runtime_error for invalid options or a project
// the preset does not have.
void WriteSimulatedProjects(const SimulationPreset& preset,
                            const std::string& preset_name,
                            const std::vector<std::string>& projects,
                            const std::string& out_dir,
                            std::ostream& out);

}  // namespace aat

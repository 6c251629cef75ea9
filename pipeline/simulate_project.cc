// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/simulate_project.h"

#include "simulation/block_simulator.h"
#include "simulation/simulation_writer.h"

#include <algorithm>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace aat {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names)
    text += (text.empty() ? "" : ", ") + name;
  return text;
}

void WriteSimulatedProjects(const SimulationPreset& preset,
                            const std::string& preset_name,
                            const std::vector<std::string>& projects,
                            const std::string& out_dir,
                            std::ostream& out) {
  if (!preset.options.Check() ||
      (preset.images.enabled && !preset.images.Check())) {
    throw std::runtime_error("invalid simulation options (see the log)");
  }
  std::vector<SimulatedProjectSpec> specs;
  std::vector<std::string> known;
  for (const SimulatedProjectSpec& spec : preset.projects)
    known.push_back(spec.name);
  for (const std::string& name : projects) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw std::runtime_error("preset " + preset_name + " has no project '" +
                               name + "' (known: " + JoinNames(known) + ")");
    }
  }
  for (const SimulatedProjectSpec& spec : preset.projects) {
    if (projects.empty() ||
        std::find(projects.begin(), projects.end(), spec.name) !=
            projects.end()) {
      specs.push_back(spec);
    }
  }
  const SimulatedBlock block = SimulateBlock(preset.options);
  SimulatedImagesSummary rendering;
  WriteSimulation(
      block, preset.description, specs, out_dir, preset.images, &rendering);
  for (const SimulatedProjectSpec& spec : specs) {
    int images = 0;
    for (const int flight : spec.flight_indices)
      images += block.NumExposures(flight);
    out << "simulate: " << out_dir << "/" << spec.name << ": " << images
        << " images" << std::endl;
  }
  if (rendering.num_images > 0) {
    std::ostringstream line;
    line.setf(std::ios::fixed);
    line.precision(2);
    line << "simulate: rendered " << rendering.num_images << " images ("
         << rendering.megapixels << " MP) in " << rendering.render_seconds
         << " s (" << rendering.megapixels / rendering.render_seconds
         << " MP/s), JPEG encoding and writing " << rendering.write_seconds
         << " s";
    out << line.str() << std::endl;
  }
}

}  // namespace aat

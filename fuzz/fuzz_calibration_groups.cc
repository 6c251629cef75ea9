// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: CalibrationConfig (pipeline/calibration_groups.h) on a calibration-groups
// YAML file.
#include "fuzz/fuzz_util.h"
#include "pipeline/calibration_groups.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("groups.yaml", data, size);
  RunReader("groups.yaml", [&] { CalibrationConfig(path); });
  return 0;
}

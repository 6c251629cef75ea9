// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadCalibrationYaml and ReadCalibrationPrecision (io/project_io.h) on a
// calibration YAML of a project with camera 1.
#include "fuzz/fuzz_util.h"
#include "io/project_io.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("calibration.yaml", data, size);
  RunReader("calibration.yaml", [&] {
    const Project project = SmallProject();
    ReadCalibrationYaml(path, project);
  });
  RunReader("calibration.yaml", [&] { ReadCalibrationPrecision(path); });
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadImageMeasurementsCsv (io/image_measurements_reader.h) on a
// ground-point measurement CSV of images a.jpg, b.jpg and point P1.
#include "fuzz/fuzz_util.h"
#include "io/image_measurements_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("meas.csv", data, size);
  RunReader("meas.csv", [&] {
    const Project project = SmallProject();
    std::vector<ImageMeasurement> measurements;
    ReadImageMeasurementsCsv(path, false, project, &measurements);
  });
  return 0;
}

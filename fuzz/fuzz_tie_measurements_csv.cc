// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadTieMeasurements (io/image_measurements_reader.h) on a tie-point
// CSV of images a.jpg and b.jpg.
#include "fuzz/fuzz_util.h"
#include "io/image_measurements_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("ties.csv", data, size);
  RunReader("ties.csv", [&] {
    const Project project = SmallProject();
    std::vector<std::string> names;
    ReadTieMeasurements(path, project, &names);
  });
  return 0;
}

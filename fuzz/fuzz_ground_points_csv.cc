// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadGroundPointsCsv (io/ground_points_reader.h) on a ground-point CSV,
// project CRS UTM 32N.
#include "fuzz/fuzz_util.h"
#include "io/ground_points_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("gcp.csv", data, size);
  RunReader("gcp.csv", [&] {
    Project project = SmallProject();
    project.ground_points.clear();
    std::vector<PendingPosition> positions;
    ReadGroundPointsCsv(path, ProjectCrs(), &project, &positions);
  });
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadGcpListFile (io/ground_points_reader.h, parsing with io/gcp_list.h) on
// an ODM gcp_list.txt for images a.jpg and b.jpg, project CRS UTM 32N.
#include "fuzz/fuzz_util.h"
#include "io/ground_points_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("gcp_list.txt", data, size);
  RunReader("gcp_list.txt", [&] {
    Project project = SmallProject();
    project.ground_points.clear();
    std::vector<PendingPosition> positions;
    ReadGcpListFile(path, ProjectCrs(), &project, &positions);
  });
  return 0;
}

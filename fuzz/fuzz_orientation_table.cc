// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadOrientationTable (io/project_io.h) on an orientation table of images
// a.jpg and b.jpg, project CRS UTM 32N.
#include "fuzz/fuzz_util.h"
#include "io/project_io.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("orientation.csv", data, size);
  RunReader("orientation.csv", [&] {
    const Project project = SmallProject();
    ReadOrientationTable(path, project);
  });
  return 0;
}

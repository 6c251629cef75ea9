// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadTiePointObjectCsv (io/tie_measurements_io.h) on the tracks stage's
// tiepoints_object.csv.
#include "fuzz/fuzz_util.h"
#include "io/tie_measurements_io.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("tiepoints_object.csv", data, size);
  RunReader("tiepoints_object.csv", [&] { ReadTiePointObjectCsv(path); });
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadGeoFile (io/geo_file.h) on an ODM geo.txt, and RollPitchYawFromGeoFile
// on every row it returns.
#include "fuzz/fuzz_util.h"
#include "io/geo_file.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("geo.txt", data, size);
  RunReader("geo.txt", [&] {
    const GeoFile geo = ReadGeoFile(path);
    for (const GeoFileEntry& entry : geo.entries) {
      if (entry.yaw_pitch_roll_deg) {
        RollPitchYawFromGeoFile(*entry.yaw_pitch_roll_deg);
      }
    }
  });
  return 0;
}

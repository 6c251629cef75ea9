// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadGnssImuCsv (io/gnss_imu_reader.h) on a GNSS/IMU CSV,
// project CRS UTM 32N, default camera 1.
#include "fuzz/fuzz_util.h"
#include "io/gnss_imu_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("gnss.csv", data, size);
  RunReader("gnss.csv", [&] {
    Project project = SmallProject();
    project.images.clear();
    std::vector<PendingPosition> positions;
    ReadGnssImuCsv(path, ProjectCrs(), 1, &project, &positions);
  });
  return 0;
}

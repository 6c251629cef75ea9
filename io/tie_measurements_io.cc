// SPDX-License-Identifier: BSD-3-Clause
#include "io/tie_measurements_io.h"

#include "io/csv.h"

namespace aat {

std::map<std::string, TracksStagePoint> ReadTiePointObjectCsv(
    const std::string& path) {
  const CsvTable table = CsvTable::Read(
      path, {"point", "X_m", "Y_m", "Z_m", "rays", "max_angle_deg", "rms_px"});
  std::map<std::string, TracksStagePoint> points;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    TracksStagePoint p;
    p.position_in_mapping = Eigen::Vector3d(table.GetDouble(r, "X_m"),
                                            table.GetDouble(r, "Y_m"),
                                            table.GetDouble(r, "Z_m"));
    p.rms_px = table.GetDouble(r, "rms_px");
    if (!points.emplace(table.GetString(r, "point"), p).second) {
      table.Fail(r, "point", "repeated point " + table.GetString(r, "point"));
    }
  }
  return points;
}

}  // namespace aat

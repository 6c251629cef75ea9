// SPDX-License-Identifier: BSD-3-Clause
#include "io/gcp_list.h"

#include "core/logging.h"
#include "io/csv.h"

#include <fstream>

namespace aat {

namespace {}  // namespace

std::optional<std::string> CrsFromGcpListHeader(const std::string& header) {
  const std::string text = TrimmedText(header);
  const std::vector<std::string> tokens = SplitWhitespace(text);
  if (tokens.size() == 1 &&
      (tokens[0] == "WGS84" || tokens[0] == "EPSG:4326")) {
    return std::string("EPSG:4979");
  }
  if (tokens.size() == 3 && tokens[0] == "WGS84" && tokens[1] == "UTM") {
    const std::string& zone = tokens[2];
    if (zone.size() < 2) return std::nullopt;
    const char hemisphere = zone.back();
    long long number = 0;
    if (!ParseInteger(zone.substr(0, zone.size() - 1), &number) || number < 1 ||
        number > 60 || (hemisphere != 'N' && hemisphere != 'S')) {
      return std::nullopt;
    }
    return "EPSG:" +
           std::to_string((hemisphere == 'N' ? 32600 : 32700) + number);
  }
  if (!tokens.empty() && tokens[0] == "WGS84") return std::nullopt;
  return text;
}

GcpList ReadGcpList(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, 0, "", "cannot open the file");
  GcpList list;
  list.path = path;
  std::string line;
  int line_number = 0;
  static const char* kFields[5] = {"geo_x", "geo_y", "geo_z", "px", "py"};
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = TrimmedText(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    if (list.crs_line == 0) {
      const std::optional<std::string> crs = CrsFromGcpListHeader(trimmed);
      if (!crs) {
        ThrowInputError(
            path,
            line_number,
            "crs",
            "'" + trimmed +
                "' is not a CRS header "
                "(EPSG:xxxx, WGS84 UTM <zone><N|S>, or a PROJ string)");
      }
      list.crs = *crs;
      list.crs_line = line_number;
      continue;
    }
    const std::vector<std::string> tokens = SplitWhitespace(trimmed);
    if (tokens.size() < 6) {
      ThrowInputError(
          path,
          line_number,
          "",
          "wrong number of fields: " + std::to_string(tokens.size()) +
              " instead of at least 6 (geo_x geo_y geo_z px py "
              "image [name])");
    }
    GcpListEntry entry;
    entry.line = line_number;
    double values[5];
    for (int i = 0; i < 5; ++i) {
      if (!ParseFiniteDouble(tokens[i], &values[i])) {
        ThrowInputError(path,
                        line_number,
                        kFields[i],
                        "'" + tokens[i] + "' is not a finite number");
      }
    }
    entry.position_in_crs = Eigen::Vector3d(values[0], values[1], values[2]);
    entry.col_row_px = Eigen::Vector2d(values[3], values[4]);
    entry.image = tokens[5];
    if (tokens.size() > 6) entry.name = tokens[6];
    list.entries.push_back(entry);
  }
  if (list.crs_line == 0) {
    ThrowInputError(path, 0, "crs", "the file is empty (no CRS header line)");
  }
  return list;
}

}  // namespace aat

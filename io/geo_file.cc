// SPDX-License-Identifier: BSD-3-Clause
#include "io/geo_file.h"

#include "core/logging.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/gcp_list.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>

namespace aat {

namespace {

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) {
    return static_cast<char>(std::tolower(c));
  });
  return text;
}

// Python's float() spelling of NaN, which ODM accepts for the angles.
bool IsNanToken(const std::string& token) {
  std::string t = Lower(token);
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
  return t == "nan";
}

bool IsNumberToken(const std::string& token) {
  double value = 0.0;
  return ParseFiniteDouble(token, &value) || IsNanToken(token);
}

}  // namespace

std::optional<std::string> CrsFromGeoFileHeader(const std::string& header) {
  std::string text = TrimmedText(header);
  // ODM strips single quotes around a PROJ string.
  if (text.size() >= 2 && text.front() == '\'' && text.back() == '\'') {
    text = TrimmedText(text.substr(1, text.size() - 2));
  }
  if (Lower(text.substr(0, 5)) == "epsg:") {
    const std::string code = text.substr(5);
    if (code.empty() ||
        !std::all_of(code.begin(), code.end(), [](unsigned char c) {
          return std::isdigit(c) != 0;
        })) {
      return std::nullopt;
    }
    return CrsFromGcpListHeader("EPSG:" + code);
  }
  const std::vector<std::string> tokens = SplitWhitespace(text);
  if (tokens.size() == 3 && tokens[0] == "WGS84" && tokens[1] == "UTM") {
    std::string zone = tokens[2];
    zone.back() = static_cast<char>(std::toupper(zone.back()));
    return CrsFromGcpListHeader("WGS84 UTM " + zone);
  }
  if (text.find("+proj") != std::string::npos) return text;
  return std::nullopt;
}

GeoFile ReadGeoFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, 0, "", "cannot open the file");
  GeoFile file;
  file.path = path;
  std::map<std::string, int> line_of_image;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) {
      line.erase(0, 3);
    }
    const std::string trimmed = TrimmedText(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const auto fail = [&](const std::string& field, const std::string& what) {
      ThrowInputError(path, line_number, field, what);
    };
    if (file.crs_line == 0) {
      const std::optional<std::string> crs = CrsFromGeoFileHeader(trimmed);
      if (!crs) {
        fail("crs",
             "'" + trimmed +
                 "' is not a CRS header (EPSG:nnnn, WGS84 UTM <zone><N|S>, "
                 "or a PROJ string +proj=...)");
      }
      file.crs = *crs;
      file.crs_line = line_number;
      continue;
    }
    const std::vector<std::string> tokens = SplitWhitespace(trimmed);
    const size_t n = tokens.size();
    if (n < 3) {
      fail("",
           "wrong number of fields: " + std::to_string(n) +
               " instead of at least 3 (image x y [z] [yaw pitch roll] "
               "[horz_accuracy vert_accuracy] [extras])");
    }
    GeoFileEntry entry;
    entry.line = line_number;
    entry.image = tokens[0];
    const auto [it, inserted] = line_of_image.emplace(entry.image, line_number);
    if (!inserted) {
      fail("image",
           "image '" + entry.image + "' listed twice (first on line " +
               std::to_string(it->second) + ")");
    }
    const auto number = [&](size_t index, const char* field) {
      double value = 0.0;
      if (!ParseFiniteDouble(tokens[index], &value)) {
        fail(field, "'" + tokens[index] + "' is not a finite number");
      }
      return value;
    };
    entry.position_in_crs.x() = number(1, "x");
    entry.position_in_crs.y() = number(2, "y");
    if (n >= 4) {
      entry.position_in_crs.z() = number(3, "z");
      entry.has_z = true;
    }
    // ODM reads the angles only from 7 fields up and the accuracies only
    // from 9 up; shorter tails are extras. A numeric short tail is taken as
    // an incomplete group rather than silently ignored.
    size_t extras_begin = std::min<size_t>(n, 4);
    if (n == 5 || n == 6) {
      if (IsNumberToken(tokens[4])) {
        fail("yaw",
             "the camera angles yaw pitch roll are three fields (5 to 7), " +
                 std::to_string(n - 4) + " given");
      }
    } else if (n >= 7) {
      static const char* kAngles[3] = {"yaw", "pitch", "roll"};
      Eigen::Vector3d ypr;
      bool any_nan = false;
      for (int i = 0; i < 3; ++i) {
        const std::string& token = tokens[4 + i];
        if (IsNanToken(token)) {
          any_nan = true;
          ypr[i] = std::numeric_limits<double>::quiet_NaN();
          continue;
        }
        ypr[i] = number(4 + i, kAngles[i]);
        if (std::abs(ypr[i]) > 360.0) {
          fail(kAngles[i], "angle outside [-360, 360] deg");
        }
      }
      if (!any_nan) {
        if (ypr == Eigen::Vector3d::Zero()) {
          ++file.num_zero_angle_placeholders;
        } else {
          entry.yaw_pitch_roll_deg = ypr;
        }
      }
      extras_begin = 7;
      if (n == 8 && IsNumberToken(tokens[7])) {
        fail("vert_accuracy",
             "horz_accuracy is given, vert_accuracy (field 9) is missing");
      }
      if (n >= 9) {
        const double horizontal = number(7, "horz_accuracy");
        const double vertical = number(8, "vert_accuracy");
        if (!(horizontal > 0.0)) fail("horz_accuracy", "must be > 0");
        if (!(vertical > 0.0)) fail("vert_accuracy", "must be > 0");
        entry.horizontal_accuracy_m = horizontal;
        entry.vertical_accuracy_m = vertical;
        extras_begin = 9;
      }
    }
    for (size_t i = extras_begin; i < n; ++i) {
      if (!entry.extras.empty()) entry.extras += ' ';
      entry.extras += tokens[i];
    }
    file.entries.push_back(entry);
  }
  if (file.crs_line == 0) {
    ThrowInputError(path, 0, "crs", "the file is empty (no CRS header line)");
  }
  return file;
}

Eigen::Vector3d RollPitchYawFromGeoFile(
    const Eigen::Vector3d& yaw_pitch_roll_deg) {
  return Eigen::Vector3d(DegToRad(yaw_pitch_roll_deg[2]),
                         DegToRad(yaw_pitch_roll_deg[1]),
                         WrapAngle(DegToRad(yaw_pitch_roll_deg[0])));
}

}  // namespace aat

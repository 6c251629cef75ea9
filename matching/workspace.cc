// SPDX-License-Identifier: BSD-3-Clause
#include "matching/workspace.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <locale>
#include <sstream>
#include <stdexcept>

#include "core/logging.h"

namespace aat {

WorkspacePaths::WorkspacePaths(const std::string& d)
    : dir(d),
      database(d + "/database.db"),
      pairs(d + "/pairs.txt"),
      tiepoints_image(d + "/tiepoints_image.csv"),
      tiepoints_object(d + "/tiepoints_object.csv"),
      tiepoints_json(d + "/tiepoints.json") {}

void WriteTextAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp + ": cannot write");
    out << content;
    out.flush();
    if (!out) throw std::runtime_error(tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path +
                             ": cannot rename temporary file: " + ec.message());
  }
}

void WritePairsFile(
    const std::string& path,
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::ostringstream out;
  for (const auto& [a, b] : pairs) out << a << " " << b << "\n";
  WriteTextAtomically(path, out.str());
}

std::vector<std::pair<std::string, std::string>> ReadPairsFile(
    const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, "", "cannot open pair list");
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string a, b;
    if (!(fields >> a >> b)) {
      ThrowInputError(path, number, "", "expected two image names");
    }
    pairs.emplace_back(a, b);
  }
  return pairs;
}

std::string FormatTiePointImageCsv(
    const std::vector<TriangulatedTrack>& points,
    const std::map<ImageId, TriangulationInput>& images,
    const std::map<ImageId, std::string>& names) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "image,point,col,row\n" << std::fixed << std::setprecision(3);
  for (size_t i = 0; i < points.size(); ++i) {
    for (const TrackElement& e : points[i].track.elements) {
      const Keypoint& kp = (*images.at(e.image_id).keypoints)[e.point2d_index];
      out << names.at(e.image_id) << "," << i + 1 << "," << kp.x_px << ","
          << kp.y_px << "\n";
    }
  }
  return out.str();
}

std::string FormatTiePointObjectCsv(
    const std::vector<TriangulatedTrack>& points) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "point,X_m,Y_m,Z_m,rays,max_angle_deg,rms_px\n" << std::fixed;
  for (size_t i = 0; i < points.size(); ++i) {
    const TriangulatedTrack& p = points[i];
    out << i + 1 << "," << std::setprecision(4) << p.position_in_mapping.x()
        << "," << p.position_in_mapping.y() << "," << p.position_in_mapping.z()
        << "," << p.track.elements.size() << "," << std::setprecision(3)
        << p.max_intersection_angle_deg << "," << p.RmsErrorPx() << "\n";
  }
  return out.str();
}

}  // namespace aat

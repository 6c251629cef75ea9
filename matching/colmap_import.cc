// SPDX-License-Identifier: BSD-3-Clause
#include "matching/colmap_import.h"

#include "core/logging.h"
#include "matching/database.h"

#include <filesystem>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace aat {
namespace {

bool IsVerified(TwoViewConfig config) {
  switch (config) {
    case TwoViewConfig::CALIBRATED:
    case TwoViewConfig::UNCALIBRATED:
    case TwoViewConfig::PLANAR:
    case TwoViewConfig::PANORAMIC:
    case TwoViewConfig::PLANAR_OR_PANORAMIC:
    case TwoViewConfig::MULTIPLE:
      return true;
    default:
      return false;
  }
}

std::string FileName(const std::string& name) {
  const size_t slash = name.find_last_of('/');
  return slash == std::string::npos ? name : name.substr(slash + 1);
}

// Project image of a COLMAP image name (see the header), nullptr if none.
const Image* FindProjectImage(
    const Project& project,
    const std::multimap<std::string, const Image*>& by_file_name,
    const std::string& colmap_name) {
  if (const Image* image = project.FindImage(colmap_name)) return image;
  const auto [begin, end] = by_file_name.equal_range(FileName(colmap_name));
  if (begin == end || std::next(begin) != end) return nullptr;
  return begin->second;
}

}  // namespace

std::string ColmapImportReport::BriefReport() const {
  std::ostringstream s;
  s << num_images << " of " << num_database_images << " database images ("
    << num_unknown_images << " not in the project, "
    << num_project_images_missing << " project images without features), "
    << num_keypoints << " keypoints, " << num_pairs << " verified pairs with "
    << num_matches << " matches (skipped: " << num_pairs_not_verified
    << " not verified, " << num_pairs_unknown_image
    << " with an unknown image)";
  return s.str();
}

ColmapImportReport ImportColmapMatches(const Database& colmap,
                                       const Project& project,
                                       Database* workspace) {
  THROW_CHECK(workspace != nullptr);
  const std::string& path = colmap.path();
  ColmapImportReport report;
  std::multimap<std::string, const Image*> by_file_name;
  for (const Image& image : project.images) {
    by_file_name.emplace(FileName(image.name), &image);
  }

  // Images: COLMAP id -> project id, with the features checked against the
  // project camera.
  std::map<ImageId, ImageId> project_id_of;
  std::map<ImageId, std::string> colmap_name_of;  // by project id
  std::map<ImageId, FeatureSet> features;         // by project id
  for (const auto& [colmap_id, name] : colmap.ReadImages()) {
    ++report.num_database_images;
    const Image* image = FindProjectImage(project, by_file_name, name);
    if (image == nullptr) {
      ++report.num_unknown_images;
      continue;
    }
    const auto [it, inserted] = colmap_name_of.emplace(image->image_id, name);
    if (!inserted) {
      throw InputError(FormatInputError(
          path,
          0,
          "images.name",
          "images '" + it->second + "' and '" + name +
              "' are both the project's image " + image->name));
    }
    std::optional<FeatureSet> f = colmap.ReadFeatures(colmap_id);
    if (!f) {
      // An image without keypoints or descriptors: no tie points.
      colmap_name_of.erase(image->image_id);
      continue;
    }
    const Camera& camera = project.CameraOf(*image);
    if (f->width_px != camera.width_px || f->height_px != camera.height_px) {
      std::ostringstream what;
      what << "image '" << name << "': camera size " << f->width_px << " x "
           << f->height_px << " px, the project's camera " << camera.camera_id
           << " has " << camera.width_px << " x " << camera.height_px << " px";
      throw InputError(
          FormatInputError(path, 0, "cameras.width/height", what.str()));
    }
    project_id_of[colmap_id] = image->image_id;
    report.num_keypoints += static_cast<int64_t>(f->keypoints.size());
    features.emplace(image->image_id, std::move(*f));
  }
  report.num_images = static_cast<int>(features.size());
  report.num_project_images_missing =
      static_cast<int>(project.images.size()) - report.num_images;

  // Verified matches, renumbered; the geometry is written in the project's
  // id order (Database swaps columns and inverts the relative pose).
  struct ImportedPair {
    ImageId id1, id2;
    TwoViewGeometry geometry;
    PairMatchStats stats;
  };
  std::vector<ImportedPair> pairs;
  for (const auto& [c1, c2] : colmap.ReadTwoViewGeometryPairs()) {
    const auto p1 = project_id_of.find(c1);
    const auto p2 = project_id_of.find(c2);
    if (p1 == project_id_of.end() || p2 == project_id_of.end()) {
      ++report.num_pairs_unknown_image;
      continue;
    }
    std::optional<TwoViewGeometry> geometry =
        colmap.ReadTwoViewGeometry(c1, c2);
    if (!geometry || !IsVerified(geometry->config) ||
        geometry->inlier_matches.empty()) {
      ++report.num_pairs_not_verified;
      continue;
    }
    const size_t n1 = features.at(p1->second).keypoints.size();
    const size_t n2 = features.at(p2->second).keypoints.size();
    for (const FeatureMatch& m : geometry->inlier_matches) {
      if (m.index1 >= n1 || m.index2 >= n2) {
        std::ostringstream what;
        what << "pair '" << colmap_name_of.at(p1->second) << "' - '"
             << colmap_name_of.at(p2->second) << "': match (" << m.index1
             << ", " << m.index2 << ") beyond the " << n1 << " / " << n2
             << " keypoints";
        throw InputError(
            FormatInputError(path, 0, "two_view_geometries.data", what.str()));
      }
    }
    ImportedPair pair{p1->second, p2->second, std::move(*geometry), {}};
    pair.stats.num_features1 = static_cast<int>(n1);
    pair.stats.num_features2 = static_cast<int>(n2);
    pair.stats.num_putative =
        static_cast<int>(colmap.ReadMatches(c1, c2).size());
    pair.stats.num_inliers =
        static_cast<int>(pair.geometry.inlier_matches.size());
    report.num_matches += pair.stats.num_inliers;
    pairs.push_back(std::move(pair));
  }
  report.num_pairs = static_cast<int>(pairs.size());

  Database::Transaction transaction(workspace);
  for (const auto& [id, camera] : project.cameras)
    workspace->WriteCamera(camera);
  for (const Image& image : project.images) {
    workspace->WriteImage(image.image_id, image.name, image.camera_id);
  }
  for (const auto& [id, f] : features) workspace->WriteFeatures(id, f);
  for (const ImportedPair& p : pairs) {
    workspace->WriteTwoViewGeometry(p.id1, p.id2, p.geometry);
    workspace->WriteMatchStats(p.id1, p.id2, p.stats);
  }
  transaction.Commit();
  return report;
}

ColmapImportReport ImportColmapDatabase(const std::string& colmap_path,
                                        const Project& project,
                                        const std::string& workspace_path) {
  std::filesystem::remove(workspace_path);
  const Database colmap(colmap_path, Database::OpenMode::kReadOnly);
  Database workspace(workspace_path);
  return ImportColmapMatches(colmap, project, &workspace);
}

}  // namespace aat

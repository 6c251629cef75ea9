// SPDX-License-Identifier: BSD-3-Clause
// `aat extract`: SIFT/RootSIFT features of every project image into the
// workspace database, skipping images whose file and options are unchanged.
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>

#include "core/logging.h"
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/features.h"
#include "matching/parallel.h"
#include "matching/progress.h"
#include "matching/workspace.h"
#include "pipeline/commands.h"

namespace aat {
namespace {


}  // namespace

void AddExtractCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "extract",
      "Features (SIFT, RootSIFT, grid-distributed cap) of every image into "
      "the workspace database");
  auto project_path = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto options = std::make_shared<FeatureExtractionOptions>();
  auto force = std::make_shared<bool>(false);
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--max-features", options->max_num_features,
                  "Keypoints per image (cap over a 3x3 grid)");
  cmd->add_option("--detection-level", options->detection_level,
                  "Pyramid level of detection (0 = full resolution)");
  cmd->add_option("--max-detection-size", options->max_detection_size_px,
                  "Raise the level until the detection image's longer side "
                  "is at most this, px (0: off)");
  cmd->add_option("--contrast-threshold", options->contrast_threshold,
                  "SIFT contrast threshold");
  cmd->add_option("--threads", options->num_threads, "Images in parallel");
  cmd->add_flag(
      "--no-root-sift", [options](int64_t) { options->root_sift = false; },
      "Plain SIFT descriptors");
  cmd->add_flag("--force", *force, "Re-extract unchanged images too");
  cmd->callback([=]() {
    if (!options->Check()) throw std::runtime_error("invalid extract options");
    const Project project = LoadProject(*project_path);
    if (project.images_dir.empty()) {
      throw std::runtime_error(*project_path +
                               ": the project names no images folder");
    }
    std::filesystem::create_directories(*workspace);
    const WorkspacePaths paths(*workspace);
    Database db(paths.database);
    {
      Database::Transaction transaction(&db);
      for (const auto& [id, camera] : project.cameras) db.WriteCamera(camera);
      for (const Image& image : project.images) {
        db.WriteImage(image.image_id, image.name, image.camera_id);
      }
      transaction.Commit();
    }
    std::mutex db_mutex;
    std::vector<std::string> failed;
    int num_skipped = 0, num_extracted = 0;
    int64_t num_keypoints = 0;
    ProgressBar bar("extract", static_cast<int64_t>(project.images.size()),
                    "img", &std::cerr, 1.0);
    ParallelFor(
        static_cast<int64_t>(project.images.size()), options->num_threads,
        [&](int64_t i) {
          const Image& image = project.images[i];
          const std::string path = project.images_dir + "/" + image.name;
          const std::string hash = FeatureExtractionHash(path, *options);
          {
            std::lock_guard<std::mutex> lock(db_mutex);
            if (!*force &&
                db.ReadStageHash("extract", image.image_id) == hash &&
                db.NumKeypoints(image.image_id) > 0) {
              ++num_skipped;
              bar.Increment();
              return;
            }
          }
          try {
            const FeatureSet features =
                ExtractFeatures(ReadImageForExtraction(path), *options);
            std::lock_guard<std::mutex> lock(db_mutex);
            // Features and hash in one transaction: a kill leaves the old
            // state (no hash, so the next run redoes the image).
            Database::Transaction transaction(&db);
            db.WriteFeatures(image.image_id, features);
            db.WriteStageHash("extract", image.image_id, hash);
            transaction.Commit();
            ++num_extracted;
            num_keypoints += static_cast<int64_t>(features.size());
          } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(db_mutex);
            LOG(ERROR) << "image " << image.name << " skipped: " << e.what();
            failed.push_back(image.name);
          }
          bar.Increment();
        });
    bar.Finish();
    std::cout << "extract: " << num_extracted << " images extracted ("
              << (num_extracted > 0 ? num_keypoints / num_extracted : 0)
              << " keypoints/image), " << num_skipped << " unchanged, "
              << failed.size() << " failed, " << bar.ElapsedSeconds()
              << " s -> " << paths.database << std::endl;
    if (!failed.empty()) {
      std::cout << "extract: images without features (the run goes on "
                   "without them):";
      for (const std::string& name : failed) std::cout << " " << name;
      std::cout << std::endl;
    }
  });
}

}  // namespace aat

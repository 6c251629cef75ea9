// SPDX-License-Identifier: BSD-3-Clause
// `aat match`: guided descriptor matching and geometric verification of the
// pairs of pairs.txt; pairs whose inputs did not change are skipped.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/logging.h"
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/matcher.h"
#include "matching/pairs.h"
#include "matching/parallel.h"
#include "matching/progress.h"
#include "matching/workspace.h"
#include "pipeline/commands.h"

namespace aat {
namespace {



}  // namespace

void AddMatchCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "match",
      "Match and verify the pairs of pairs.txt (FLANN, ratio test, mutual "
      "check, prior epipolar band, MAGSAC essential matrix)");
  auto project_path = std::make_shared<std::string>();
  auto workspace = std::make_shared<std::string>();
  auto options = std::make_shared<MatchingOptions>();
  auto terrain_height = std::make_shared<double>(0.0);
  auto terrain_range = std::make_shared<double>(200.0);
  auto boresight_sigma_deg = std::make_shared<double>(0.0);
  auto unguided = std::make_shared<bool>(false);
  auto force = std::make_shared<bool>(false);
  cmd->add_option("project", *project_path, "project.yaml")->required();
  cmd->add_option("--workspace", *workspace, "Workspace folder")->required();
  cmd->add_option("--terrain-height", *terrain_height,
                  "Mean terrain height, mapping frame Z (m)");
  cmd->add_option("--terrain-range", *terrain_range,
                  "Terrain heights within +- this of the mean (m); 0: "
                  "epipolar line only");
  cmd->add_option("--ratio", options->max_ratio, "Lowe ratio");
  cmd->add_option("--min-inliers", options->min_num_inliers,
                  "Minimum verified matches of a pair");
  cmd->add_option("--max-error", options->max_epipolar_error_px,
                  "Maximum Sampson distance of an inlier (px)");
  cmd->add_option("--num-sigmas", options->num_sigmas,
                  "Width of the prior band in sigmas");
  cmd->add_option(
      "--boresight-sigma", *boresight_sigma_deg,
      "Extra attitude uncertainty of an uncalibrated boresight (deg)");
  cmd->add_option("--threads", options->num_threads, "Pairs in parallel");
  cmd->add_flag("--unguided", *unguided, "Do not use the prior epipolar band");
  cmd->add_flag("--force", *force, "Re-match unchanged pairs too");
  cmd->callback([=]() {
    const Project project = LoadProject(*project_path);
    // Prior sigmas from the project's stochastic model (the largest
    // component), plus the boresight allowance.
    options->prior_position_sigma_m =
        project.stochastic.gnss_sigma_m.maxCoeff();
    const double sa = project.stochastic.imu_sigma_rad.maxCoeff();
    const double sb = DegToRad(*boresight_sigma_deg);
    options->prior_attitude_sigma_rad = std::sqrt(sa * sa + sb * sb);
    options->use_prior_guidance = !*unguided;
    if (!options->Check()) throw std::runtime_error("invalid match options");
    const WorkspacePaths paths(*workspace);
    Database db(paths.database);
    std::map<std::string, ImageId> id_of;
    for (const Image& image : project.images)
      id_of[image.name] = image.image_id;
    std::vector<std::pair<ImageId, ImageId>> pairs;
    for (const auto& [a, b] : ReadPairsFile(paths.pairs)) {
      const auto ia = id_of.find(a), ib = id_of.find(b);
      if (ia == id_of.end() || ib == id_of.end()) {
        throw InputError(paths.pairs + ": unknown image in pair " + a + " " +
                         b);
      }
      pairs.emplace_back(std::min(ia->second, ib->second),
                         std::max(ia->second, ib->second));
    }
    const auto eos = PriorExteriorOrientations(project);

    std::mutex mutex;  // database and cache
    std::map<ImageId, std::shared_ptr<const MatchableImage>> cache;
    auto load = [&](ImageId id) -> std::shared_ptr<const MatchableImage> {
      {
        std::lock_guard<std::mutex> lock(mutex);
        const auto it = cache.find(id);
        if (it != cache.end()) return it->second;
      }
      std::optional<FeatureSet> features;
      {
        std::lock_guard<std::mutex> lock(mutex);
        features = db.ReadFeatures(id);
      }
      if (!features) return nullptr;
      const Image& image = project.images[id - 1];
      auto prepared = std::make_shared<const MatchableImage>(PrepareForMatching(
          id, project.CameraOf(image), std::move(*features), *options));
      std::lock_guard<std::mutex> lock(mutex);
      return cache.emplace(id, prepared).first->second;
    };

    int num_skipped = 0, num_verified = 0, num_failed = 0, num_missing = 0;
    int64_t num_inliers = 0;
    double match_seconds = 0.0;
    ProgressBar bar("match", static_cast<int64_t>(pairs.size()), "pair",
                    &std::cerr, 1.0);
    ParallelFor(
        static_cast<int64_t>(pairs.size()), options->num_threads,
        [&](int64_t i) {
          const auto [id1, id2] = pairs[i];
          const auto e1 = eos.find(id1), e2 = eos.find(id2);
          const ExteriorOrientation* eo1 =
              e1 == eos.end() ? nullptr : &e1->second;
          const ExteriorOrientation* eo2 =
              e2 == eos.end() ? nullptr : &e2->second;
          std::string hash;
          {
            std::lock_guard<std::mutex> lock(mutex);
            hash = PairMatchingHash(db.ReadStageHash("extract", id1),
                                db.ReadStageHash("extract", id2), eo1, eo2,
                                *terrain_height, *terrain_range, *options);
            if (!*force &&
                db.ReadStageHash("match", Database::PairId(id1, id2)) == hash) {
              ++num_skipped;
              bar.Increment();
              return;
            }
          }
          const auto m1 = load(id1), m2 = load(id2);
          if (!m1 || !m2) {
            std::lock_guard<std::mutex> lock(mutex);
            ++num_missing;
            bar.Increment();
            return;
          }
          std::optional<EpipolarPrior> prior;
          if (eo1 && eo2) {
            const double distance =
                std::max(1.0, 0.5 * (eo1->center_in_mapping.z() +
                                     eo2->center_in_mapping.z()) -
                                  *terrain_height);
            prior = PredictEpipolarGeometry(
                m1->camera, *eo1, m2->camera, *eo2, distance,
                *terrain_height - *terrain_range,
                *terrain_height + *terrain_range, *options);
          }
          const PairMatchResult result =
              MatchImagePair(*m1, *m2, prior ? &*prior : nullptr, *options);
          std::lock_guard<std::mutex> lock(mutex);
          Database::Transaction transaction(&db);
          db.WriteMatches(id1, id2, result.putative);
          db.WriteTwoViewGeometry(id1, id2, result.geometry);
          db.WriteMatchStats(id1, id2, result.stats);
          db.WriteStageHash("match", Database::PairId(id1, id2), hash);
          transaction.Commit();
          (result.success ? num_verified : num_failed)++;
          num_inliers += result.stats.num_inliers;
          match_seconds += result.stats.seconds;
          VLOG(1) << project.images[id1 - 1].name << " - "
                  << project.images[id2 - 1].name << ": "
                  << result.BriefReport();
          bar.Increment();
        });
    bar.Finish();
    const int matched = num_verified + num_failed;
    std::cout << "match: " << pairs.size() << " pairs: " << num_verified
              << " verified, " << num_failed << " failed verification, "
              << num_skipped << " unchanged, " << num_missing
              << " without features; "
              << (num_verified > 0 ? num_inliers / num_verified : 0)
              << " inliers/verified pair, "
              << (matched > 0 ? match_seconds / matched : 0.0) << " s/pair -> "
              << paths.database << std::endl;
  });
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// Where the matching time of a pair goes (issue 13): the features of an
// `aat run` / `aat extract` workspace (database.db, pairs.txt), each pair of
// pairs.txt matched by every search of matching/matcher.h in turn, one pair
// after the other on one thread:
//  - guided: the spatial search by the prior band (MatchDescriptors with the
//    prior) and its verification;
//  - kd-tree: the guided descriptor search on FLANN's single kd-tree, the
//    fallback of aat before issue 13 (only with --kdtree: seconds per pair);
//  - exhaustive: the brute-force search (MatchDescriptors without prior)
//    and its verification;
//  - pair: MatchImagePair as `aat run` calls it (decision, fallback).
//
//   aat_match_bench PROJECT.yaml WORKSPACE_DIR [--pairs N] [--kdtree]
//                   [--boresight-sigma DEG] [--terrain-range M]
//
// The matching prior is `aat run`'s: the project's GNSS and IMU sigmas with
// the boresight sigma (default 0.15 deg), terrain at the project's mean
// height +- terrain range (default 200 m). Prints one line per pair and the
// means.
#include "core/scene.h"
#include "core/units.h"
#include "io/project_io.h"
#include "matching/database.h"
#include "matching/matcher.h"
#include "matching/pairs.h"
#include "matching/workspace.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iomanip>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

struct Timed {
  double search_s = 0.0, verify_s = 0.0;
  int putative = 0, inliers = 0;
};

Timed Run(const aat::MatchableImage& a,
          const aat::MatchableImage& b,
          const aat::EpipolarPrior* prior,
          const aat::MatchingOptions& o) {
  Timed t;
  Clock::time_point start = Clock::now();
  aat::PairMatchStats stats;
  const std::vector<aat::FeatureMatch> putative =
      aat::MatchDescriptors(a, b, prior, o, &stats);
  t.search_s = Since(start);
  start = Clock::now();
  const aat::TwoViewGeometry g = aat::VerifyMatches(a, b, putative, o);
  t.verify_s = Since(start);
  t.putative = static_cast<int>(putative.size());
  t.inliers = static_cast<int>(g.inlier_matches.size());
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  int max_pairs = -1;
  bool kdtree = false;
  double boresight_sigma_deg = 0.15, terrain_range_m = 200.0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--pairs" && i + 1 < argc) {
      max_pairs = std::atoi(argv[++i]);
    } else if (arg == "--kdtree") {
      kdtree = true;
    } else if (arg == "--boresight-sigma" && i + 1 < argc) {
      boresight_sigma_deg = std::atof(argv[++i]);
    } else if (arg == "--terrain-range" && i + 1 < argc) {
      terrain_range_m = std::atof(argv[++i]);
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) {
    std::cerr << "usage: " << argv[0]
              << " PROJECT.yaml WORKSPACE_DIR [--pairs N] [--kdtree]"
                 " [--boresight-sigma DEG] [--terrain-range M]\n";
    return 2;
  }
  try {
    const aat::Project project = aat::LoadProject(positional[0]);
    const aat::WorkspacePaths paths(positional[1]);
    const aat::Database db(paths.database);
    aat::MatchingOptions options;
    options.prior_position_sigma_m = project.stochastic.gnss_sigma_m.maxCoeff();
    const double sa = project.stochastic.imu_sigma_rad.maxCoeff();
    const double sb = aat::DegToRad(boresight_sigma_deg);
    options.prior_attitude_sigma_rad = std::sqrt(sa * sa + sb * sb);
    const double terrain_m = aat::MeanTerrainHeight(project);
    const auto eos = aat::PriorExteriorOrientations(project);
    std::map<std::string, aat::ImageId> id_of;
    for (const aat::Image& image : project.images) {
      id_of[image.name] = image.image_id;
    }
    std::map<aat::ImageId, aat::MatchableImage> cache;
    double prepare_s = 0.0;
    auto load = [&](aat::ImageId id) -> const aat::MatchableImage& {
      auto it = cache.find(id);
      if (it != cache.end()) return it->second;
      const Clock::time_point start = Clock::now();
      auto features = db.ReadFeatures(id);
      if (!features) throw std::runtime_error("image without features");
      aat::MatchableImage m =
          aat::PrepareForMatching(id,
                                  project.CameraOf(project.images[id - 1]),
                                  std::move(*features),
                                  options);
      prepare_s += Since(start);
      return cache.emplace(id, std::move(m)).first->second;
    };
    std::cout << std::fixed << std::setprecision(3);
    std::cout << "pair features1 features2 band_px applies | guided search_s "
                 "verify_s putative inliers | "
              << (kdtree ? "kdtree search_s verify_s putative inliers | " : "")
              << "exhaustive search_s verify_s putative inliers | pair s "
                 "inliers exhaustive\n";
    Timed sum_guided, sum_kdtree, sum_exhaustive;
    double sum_pair = 0.0;
    int n = 0, n_guided = 0, n_verified = 0;
    int64_t sum_pair_inliers = 0;
    for (const auto& [name1, name2] : aat::ReadPairsFile(paths.pairs)) {
      if (max_pairs >= 0 && n >= max_pairs) break;
      const aat::ImageId id1 = std::min(id_of.at(name1), id_of.at(name2));
      const aat::ImageId id2 = std::max(id_of.at(name1), id_of.at(name2));
      const aat::MatchableImage& m1 = load(id1);
      const aat::MatchableImage& m2 = load(id2);
      const aat::ExteriorOrientation& eo1 = eos.at(id1);
      const aat::ExteriorOrientation& eo2 = eos.at(id2);
      const double distance = std::max(
          1.0,
          0.5 * (eo1.center_in_mapping.z() + eo2.center_in_mapping.z()) -
              terrain_m);
      const aat::EpipolarPrior prior =
          aat::PredictEpipolarGeometry(m1.camera,
                                       eo1,
                                       m2.camera,
                                       eo2,
                                       distance,
                                       terrain_m - terrain_range_m,
                                       terrain_m + terrain_range_m,
                                       options);
      const bool applies =
          aat::PriorGuidanceApplies(prior, m1.camera, m2.camera, options);
      const Timed guided = Run(m1, m2, &prior, options);
      Timed by_kdtree;
      if (kdtree) {
        aat::MatchingOptions o = options;
        o.spatial_guided_search = false;
        by_kdtree = Run(m1, m2, &prior, o);
      }
      const Timed exhaustive = Run(m1, m2, nullptr, options);
      const aat::PairMatchResult pair =
          aat::MatchImagePair(m1, m2, &prior, options);
      std::cout << name1 << "-" << name2 << " " << m1.features.size() << " "
                << m2.features.size() << " " << prior.band_px << " " << applies
                << " | " << guided.search_s << " " << guided.verify_s << " "
                << guided.putative << " " << guided.inliers << " | ";
      if (kdtree) {
        std::cout << by_kdtree.search_s << " " << by_kdtree.verify_s << " "
                  << by_kdtree.putative << " " << by_kdtree.inliers << " | ";
      }
      std::cout << exhaustive.search_s << " " << exhaustive.verify_s << " "
                << exhaustive.putative << " " << exhaustive.inliers << " | "
                << pair.stats.seconds << " " << pair.stats.num_inliers << " "
                << pair.exhaustive << std::endl;
      auto add = [](Timed* s, const Timed& t) {
        s->search_s += t.search_s;
        s->verify_s += t.verify_s;
        s->putative += t.putative;
        s->inliers += t.inliers;
      };
      add(&sum_guided, guided);
      add(&sum_kdtree, by_kdtree);
      add(&sum_exhaustive, exhaustive);
      sum_pair += pair.stats.seconds;
      sum_pair_inliers += pair.stats.num_inliers;
      n_guided += applies;
      n_verified += pair.success;
      ++n;
    }
    if (n == 0) return 0;
    auto mean = [n](const char* name, const Timed& s) {
      std::cout << name << ": search " << s.search_s / n << " s/pair, "
                << "verification " << s.verify_s / n << " s/pair, putative "
                << s.putative / n << ", inliers " << s.inliers / n
                << " per pair\n";
    };
    std::cout << n << " pairs; preparation " << prepare_s / cache.size()
              << " s/image; guidance applies to " << n_guided << "\n";
    mean("guided", sum_guided);
    if (kdtree) mean("kd-tree", sum_kdtree);
    mean("exhaustive", sum_exhaustive);
    std::cout << "MatchImagePair: " << sum_pair / n << " s/pair, " << n_verified
              << " verified, " << sum_pair_inliers / n << " inliers per pair\n";
  } catch (const std::exception& e) {
    std::cerr << "aat_match_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

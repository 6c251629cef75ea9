// SPDX-License-Identifier: BSD-3-Clause
#include "matching/workspace.h"

#include "core/atomic_file.h"
#include "core/distributed.h"
#include "core/logging.h"
#include "matching/area_matching.h"
#include "matching/database.h"
#include "matching/features.h"
#include "matching/progress.h"
#include "matching/remote_stages.h"
#include "matching/tiepoint_quality.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <locale>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace aat {

WorkspacePaths::WorkspacePaths(const std::string& d)
    : dir(d),
      database(d + "/database.db"),
      pairs(d + "/pairs.txt"),
      tiepoints_image(d + "/tiepoints_image.csv"),
      tiepoints_object(d + "/tiepoints_object.csv"),
      tiepoints_json(d + "/tiepoints.json"),
      colmap_import(d + "/colmap_import.db") {}

void WritePairsFile(
    const std::string& path,
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::ostringstream out;
  for (const auto& [a, b] : pairs) out << a << " " << b << "\n";
  WriteFileAtomically(path, out.str());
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

namespace {

// The log line's end after a completion: what the triangulation kept.
std::string TriangulatedAgain(const TriangulationReport& report) {
  return std::to_string(report.num_triangulated) + " of " +
         std::to_string(report.num_tracks) +
         " triangulated again, observations removed " +
         std::to_string(report.num_removed_observations) + "\n";
}

}  // namespace

std::string BuildTiePoints(const Project& project,
                           const std::map<ImageId, ExteriorOrientation>& eos,
                           const Database& database,
                           const TrackBuildingOptions& track_options,
                           const TriangulationOptions& triangulation_options,
                           const TrackCompletionOptions& completion_options,
                           const WorkspacePaths& paths) {
  FilterFunnel funnel;
  for (const auto& [id1, id2] : database.ReadTwoViewGeometryPairs()) {
    const auto stats = database.ReadMatchStats(id1, id2);
    if (stats) funnel.Add(*stats);
  }
  const std::vector<PairMatches> pairs = ReadVerifiedMatches(database);
  const std::vector<FeatureTrack> tracks =
      BuildTracks(pairs, track_options, &funnel.tracks);
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  std::map<ImageId, TriangulationInput> inputs;
  std::map<ImageId, std::string> names;
  for (const Image& image : project.images) {
    names[image.image_id] = image.name;
    const auto eo = eos.find(image.image_id);
    if (eo == eos.end()) continue;
    keypoints[image.image_id] = database.ReadKeypoints(image.image_id);
    inputs[image.image_id] = TriangulationInput{
        &project.CameraOf(image), eo->second, &keypoints[image.image_id]};
  }
  std::vector<TriangulatedTrack> points = TriangulateTracks(
      tracks, inputs, triangulation_options, &funnel.triangulation);
  std::string completion_line;
  const double triangulated_share =
      tracks.empty() ? 1.0 : static_cast<double>(points.size()) / tracks.size();
  if (completion_options.enabled &&
      triangulated_share < completion_options.min_triangulated_share) {
    std::ostringstream line;
    line << std::fixed << std::setprecision(0)
         << "tracks: completion: skipped: the initial EOs triangulate "
         << 100.0 * triangulated_share << " % of the tracks (at least "
         << 100.0 * completion_options.min_triangulated_share
         << " % needed to predict where a feature is)\n";
    completion_line = line.str();
  } else if (completion_options.enabled) {
    TrackCompletionReport completion;
    const std::vector<FeatureTrack> completed = CompleteTracks(
        points,
        inputs,
        [&database](ImageId id) {
          const auto features = database.ReadFeatures(id);
          return features ? features->descriptors : cv::Mat();
        },
        completion_options,
        &completion);
    // The funnel reports the first triangulation's rejections and the
    // second's result.
    TriangulationReport second;
    points =
        TriangulateTracks(completed, inputs, triangulation_options, &second);
    funnel.triangulation.num_triangulated = second.num_triangulated;
    completion_line = "tracks: " + completion.BriefReport() + "; " +
                      TriangulatedAgain(second);
    if (completion_options.area.enabled) {
      AreaMatchingReport area;
      const std::vector<AreaMatch> matches = MatchTracksByArea(
          points,
          inputs,
          [&](ImageId id) {
            try {
              return ReadImageForExtraction(project.images_dir + "/" +
                                            names.at(id));
            } catch (const std::exception&) {
              return cv::Mat();  // counted as unreadable
            }
          },
          completion_options.area,
          &area);
      TriangulationReport third;
      points = TriangulateTracks(AddAreaMatches(points, matches, &keypoints),
                                 inputs,
                                 triangulation_options,
                                 &third);
      funnel.triangulation.num_triangulated = third.num_triangulated;
      completion_line +=
          "tracks: " + area.BriefReport() + "; " + TriangulatedAgain(third);
    }
  }
  const TiePointQuality quality =
      ComputeTiePointQuality(points, inputs, names, funnel);
  WriteFileAtomically(paths.tiepoints_image,
                      FormatTiePointImageCsv(points, inputs, names));
  WriteFileAtomically(paths.tiepoints_object, FormatTiePointObjectCsv(points));
  WriteFileAtomically(paths.tiepoints_json, quality.ToJson());
  return "tracks: " + funnel.tracks.BriefReport() + "\n" +
         "tracks: " + funnel.triangulation.BriefReport() + "\n" +
         completion_line + "tracks: " + quality.BriefReport();
}

void HashEo(InputHasher* h, const ExteriorOrientation& eo) {
  h->Add(eo.center_in_mapping.data(), 3 * sizeof(double));
  h->Add(eo.mapping_from_camera.data(), 9 * sizeof(double));
}

std::vector<PairMatches> ReadVerifiedMatches(const Database& database) {
  std::vector<PairMatches> pairs;
  for (const auto& [id1, id2] : database.ReadTwoViewGeometryPairs()) {
    const auto geometry = database.ReadTwoViewGeometry(id1, id2);
    if (!geometry || geometry->inlier_matches.empty()) continue;
    pairs.push_back({id1, id2, geometry->inlier_matches});
  }
  return pairs;
}

std::string FeatureExtractionHash(const std::string& path,
                                  const FeatureExtractionOptions& o) {
  InputHasher h;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto mtime = std::filesystem::last_write_time(path, ec);
  h.Add(std::filesystem::path(path).filename().string())
      .Add(static_cast<int64_t>(ec ? -1 : static_cast<int64_t>(size)))
      .Add(static_cast<int64_t>(mtime.time_since_epoch().count()))
      .Add(static_cast<int64_t>(o.max_num_features))
      .Add(static_cast<int64_t>(o.grid_cols))
      .Add(static_cast<int64_t>(o.grid_rows))
      .Add(static_cast<int64_t>(o.root_sift))
      .Add(static_cast<int64_t>(o.single_orientation))
      .Add(static_cast<int64_t>(o.detection_level))
      .Add(static_cast<int64_t>(o.max_detection_size_px))
      .Add(static_cast<int64_t>(o.refine_at_full_resolution))
      .Add(o.max_refinement_scale_px)
      .Add(static_cast<int64_t>(o.num_octave_layers))
      .Add(o.contrast_threshold)
      .Add(o.edge_threshold)
      .Add(o.sigma);
  return h.Hex();
}

std::string PairMatchingHash(const std::string& features1,
                             const std::string& features2,
                             const ExteriorOrientation* eo1,
                             const ExteriorOrientation* eo2,
                             double terrain_height_m,
                             double terrain_range_m,
                             const MatchingOptions& o) {
  InputHasher h;
  // Version of the search algorithms: results of an older aat are redone.
  h.Add(std::string("match-v2"));
  h.Add(features1).Add(features2);
  h.Add(o.max_ratio).Add(static_cast<int64_t>(o.mutual_check));
  h.Add(o.max_descriptor_angle_rad).Add(o.max_epipolar_error_px);
  h.Add(o.ransac_confidence).Add(static_cast<int64_t>(o.ransac_max_iterations));
  h.Add(static_cast<int64_t>(o.min_num_inliers));
  const bool guided = eo1 != nullptr && eo2 != nullptr;
  h.Add(static_cast<int64_t>(guided));
  // An exhaustive pair depends on nothing else (neither the EOs nor the
  // options of the guidance): a corrected prior heading leaves it as it is.
  if (!guided) return h.Hex();
  HashEo(&h, *eo1);
  HashEo(&h, *eo2);
  h.Add(terrain_height_m).Add(terrain_range_m);
  h.Add(static_cast<int64_t>(o.randomized_trees))
      .Add(static_cast<int64_t>(o.num_trees))
      .Add(static_cast<int64_t>(o.num_checks));
  h.Add(static_cast<int64_t>(o.use_prior_guidance))
      .Add(static_cast<int64_t>(o.num_guided_neighbours));
  h.Add(static_cast<int64_t>(o.spatial_guided_search))
      .Add(o.spatial_second_band_factor)
      .Add(o.spatial_max_ratio);
  h.Add(o.prior_position_sigma_m).Add(o.prior_attitude_sigma_rad);
  h.Add(o.num_sigmas).Add(o.min_band_px).Add(o.max_guided_band_share);
  return h.Hex();
}

std::string MatchStageReport::BriefReport() const {
  std::ostringstream s;
  s << num_pairs << " pairs: " << num_verified << " verified, " << num_failed
    << " failed verification, " << num_skipped << " unchanged, " << num_missing
    << " without features; "
    << (num_verified > 0 ? num_inliers / num_verified : 0)
    << " inliers/verified pair, "
    << (NumMatched() > 0 ? match_seconds / NumMatched() : 0.0) << " s/pair";
  if (num_on_workers > 0) s << "; " << num_on_workers << " on the workers";
  return s.str();
}

MatchStageReport MatchWorkspacePairs(
    const Project& project,
    const WorkspacePaths& paths,
    const std::map<ImageId, ExteriorOrientation>& eos,
    const MatchingOptions& options,
    double terrain_height_m,
    double terrain_range_m,
    bool force,
    Database* db,
    std::ostream& log) {
  std::map<std::string, ImageId> id_of;
  for (const Image& image : project.images) id_of[image.name] = image.image_id;
  std::vector<std::pair<ImageId, ImageId>> pairs;
  for (const auto& [a, b] : ReadPairsFile(paths.pairs)) {
    const auto ia = id_of.find(a), ib = id_of.find(b);
    if (ia == id_of.end() || ib == id_of.end()) {
      throw InputError(paths.pairs + ": unknown image in pair " + a + " " + b);
    }
    pairs.emplace_back(std::min(ia->second, ib->second),
                       std::max(ia->second, ib->second));
  }
  std::mutex mutex;  // database, cache and counters
  // The images prepared for matching (descriptor index and float
  // descriptors, about 4 MB per image at 8,000 features), each dropped when
  // the last of its pairs is done: in the pair list's order (by image id)
  // only a window of images, not the block, is held at once.
  std::map<ImageId, std::shared_ptr<const MatchableImage>> cache;
  std::map<ImageId, int> pairs_left;
  for (const auto& [id1, id2] : pairs) {
    ++pairs_left[id1];
    ++pairs_left[id2];
  }
  MatchStageReport report;
  // With `mutex` held: a pair is done, wherever it was matched.
  auto release_locked = [&](ImageId id1, ImageId id2) {
    for (const ImageId id : {id1, id2}) {
      if (--pairs_left[id] == 0) cache.erase(id);
    }
  };
  auto load = [&](ImageId id) -> std::shared_ptr<const MatchableImage> {
    std::optional<FeatureSet> features;
    {
      std::lock_guard<std::mutex> lock(mutex);
      const auto it = cache.find(id);
      if (it != cache.end()) return it->second;
      features = db->ReadFeatures(id);
    }
    if (!features) return nullptr;
    const std::shared_ptr<const MatchableImage> prepared =
        PrepareSeeded(id,
                      project.CameraOf(project.images[id - 1]),
                      std::move(*features),
                      options);
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.emplace(id, prepared).first;
    report.max_prepared_images =
        std::max(report.max_prepared_images, static_cast<int>(cache.size()));
    return it->second;
  };
  report.num_pairs = static_cast<int>(pairs.size());
  ProgressBar bar(
      "match", static_cast<int64_t>(pairs.size()), "pair", &log, 1.0);
  // A pair's prior epipolar geometry (where it can guide the pair: known
  // from the cameras and EOs alone, before any feature is read) and its
  // stage hash; nullopt when the pair is unchanged (counted).
  struct PairJob {
    ImageId id1, id2;
    std::optional<EpipolarPrior> prior;
    std::string hash;
  };
  auto prepare = [&](int64_t i) -> std::optional<PairJob> {
    PairJob job{pairs[i].first, pairs[i].second, std::nullopt, ""};
    const auto e1 = eos.find(job.id1), e2 = eos.find(job.id2);
    const ExteriorOrientation* eo1 = e1 == eos.end() ? nullptr : &e1->second;
    const ExteriorOrientation* eo2 = e2 == eos.end() ? nullptr : &e2->second;
    const Camera& camera1 = project.CameraOf(project.images[job.id1 - 1]);
    const Camera& camera2 = project.CameraOf(project.images[job.id2 - 1]);
    if (eo1 && eo2) {
      const double distance = std::max(
          1.0,
          0.5 * (eo1->center_in_mapping.z() + eo2->center_in_mapping.z()) -
              terrain_height_m);
      job.prior = PredictEpipolarGeometry(camera1,
                                          *eo1,
                                          camera2,
                                          *eo2,
                                          distance,
                                          terrain_height_m - terrain_range_m,
                                          terrain_height_m + terrain_range_m,
                                          options);
      if (!PriorGuidanceApplies(*job.prior, camera1, camera2, options)) {
        job.prior.reset();
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    job.hash = PairMatchingHash(db->ReadStageHash("extract", job.id1),
                                db->ReadStageHash("extract", job.id2),
                                job.prior ? eo1 : nullptr,
                                job.prior ? eo2 : nullptr,
                                terrain_height_m,
                                terrain_range_m,
                                options);
    if (!force &&
        db->ReadStageHash("match", Database::PairId(job.id1, job.id2)) ==
            job.hash) {
      ++report.num_skipped;
      release_locked(job.id1, job.id2);
      bar.Increment();
      return std::nullopt;
    }
    return job;
  };
  auto count_missing = [&](const PairJob& job) {
    std::lock_guard<std::mutex> lock(mutex);
    ++report.num_missing;
    release_locked(job.id1, job.id2);
    bar.Increment();
  };
  auto commit = [&](const PairJob& job, const PairMatchResult& result) {
    std::lock_guard<std::mutex> lock(mutex);
    release_locked(job.id1, job.id2);
    // Matches and hash in one transaction: a kill leaves the pair undone.
    Database::Transaction transaction(db);
    db->WriteMatches(job.id1, job.id2, result.putative);
    db->WriteTwoViewGeometry(job.id1, job.id2, result.geometry);
    db->WriteMatchStats(job.id1, job.id2, result.stats);
    db->WriteStageHash("match", Database::PairId(job.id1, job.id2), job.hash);
    transaction.Commit();
    (result.success ? report.num_verified : report.num_failed)++;
    report.num_inliers += result.stats.num_inliers;
    report.match_seconds += result.stats.seconds;
    VLOG(1) << project.images[job.id1 - 1].name << " - "
            << project.images[job.id2 - 1].name << ": " << result.BriefReport();
    bar.Increment();
  };
  // On the workers of a distributed run (matching/remote_stages.h): the
  // pair with the features each worker lacks.
  TaskChannel* workers = ClusterWorkers();
  MatchInputs inputs(workers ? workers->NumWorkers() : 0);
  std::vector<std::optional<PairJob>> remote_jobs(pairs.size());
  RemoteWork remote;
  remote.kind = kMatchTask;
  remote.input = [&](int64_t i, int worker) -> std::optional<std::string> {
    std::optional<PairJob> job = prepare(i);
    if (!job) return std::nullopt;
    bool missing = false;
    std::optional<std::string> input = inputs.Encode(
        worker,
        job->id1,
        job->id2,
        project.CameraOf(project.images[job->id1 - 1]),
        project.CameraOf(project.images[job->id2 - 1]),
        job->prior ? &*job->prior : nullptr,
        options,
        [&](ImageId id) {
          std::lock_guard<std::mutex> lock(mutex);
          return db->ReadFeatures(id);
        },
        &missing);
    if (missing) count_missing(*job);
    if (input) remote_jobs[i] = std::move(job);
    return input;
  };
  remote.done = [&](int64_t i, const std::string& output) {
    commit(*remote_jobs[i], DecodeMatchOutput(output));
    remote_jobs[i].reset();
    std::lock_guard<std::mutex> lock(mutex);
    ++report.num_on_workers;
  };
  DistributedFor(
      static_cast<int64_t>(pairs.size()),
      options.num_threads,
      workers,
      remote,
      [&](int64_t i) {
        const std::optional<PairJob> job = prepare(i);
        if (!job) return;
        const auto m1 = load(job->id1), m2 = load(job->id2);
        if (!m1 || !m2) {
          count_missing(*job);
          return;
        }
        // OpenCV's robust estimators draw from the thread's cv::theRNG():
        // seeded per pair, a pair's result does not depend on which pairs
        // the thread matched before (resumption gives the same matches).
        cv::theRNG().state = PairSeed(job->id1, job->id2);
        commit(*job,
               MatchImagePair(
                   *m1, *m2, job->prior ? &*job->prior : nullptr, options));
      });
  bar.Finish();
  return report;
}

std::string ExtractStageReport::BriefReport() const {
  std::ostringstream s;
  s << num_extracted << " images extracted ("
    << (num_extracted > 0 ? num_keypoints / num_extracted : 0)
    << " keypoints/image), " << num_skipped << " unchanged, " << failed.size()
    << " failed, " << seconds << " s";
  if (num_on_workers > 0) s << "; " << num_on_workers << " on the workers";
  if (!failed.empty()) {
    s << "; images without features (the run goes on without them):";
    for (const std::string& name : failed) s << " " << name;
  }
  return s.str();
}

void ClaimWorkspaceDatabase(Database* db, const Project& project) {
  std::error_code ec;
  std::string images =
      std::filesystem::weakly_canonical(project.images_dir, ec).string();
  if (ec) images = project.images_dir;
  const std::string remedy =
      "; remove it or give the run another output folder";
  const std::optional<std::string> format = db->ReadWorkspaceValue("format");
  if (!format) {
    if (db->NumImages() > 0) {
      throw std::runtime_error(
          db->path() +
          ": a database with images but without aat's workspace record "
          "(made by another program or an aat older than workspace format " +
          std::to_string(kWorkspaceFormat) + ")" + remedy);
    }
    Database::Transaction transaction(db);
    db->WriteWorkspaceValue("format", std::to_string(kWorkspaceFormat));
    db->WriteWorkspaceValue("images_dir", images);
    transaction.Commit();
    return;
  }
  if (*format != std::to_string(kWorkspaceFormat)) {
    throw std::runtime_error(db->path() + ": workspace format " + *format +
                             " (this aat reads format " +
                             std::to_string(kWorkspaceFormat) + ")" + remedy);
  }
  const std::string claimed = db->ReadWorkspaceValue("images_dir").value_or("");
  if (claimed != images) {
    throw std::runtime_error(db->path() +
                             ": the workspace of another project (images "
                             "folder " +
                             claimed + "; this project's: " + images + ")" +
                             remedy);
  }
}

ExtractStageReport ExtractWorkspaceFeatures(
    const Project& project,
    const FeatureExtractionOptions& options,
    bool force,
    Database* db,
    std::ostream& log) {
  {
    Database::Transaction transaction(db);
    for (const auto& [id, camera] : project.cameras) db->WriteCamera(camera);
    for (const Image& image : project.images) {
      db->WriteImage(image.image_id, image.name, image.camera_id);
    }
    transaction.Commit();
  }
  std::mutex mutex;  // database and report
  ExtractStageReport report;
  ProgressBar bar(
      "extract", static_cast<int64_t>(project.images.size()), "img", &log, 1.0);
  auto path_of = [&](int64_t i) {
    return project.images_dir + "/" + project.images[i].name;
  };
  // The image's stage hash; "" when it is unchanged (counted).
  auto changed = [&](int64_t i) -> std::string {
    const Image& image = project.images[i];
    const std::string hash = FeatureExtractionHash(path_of(i), options);
    std::lock_guard<std::mutex> lock(mutex);
    if (!force && db->ReadStageHash("extract", image.image_id) == hash &&
        db->NumKeypoints(image.image_id) > 0) {
      ++report.num_skipped;
      bar.Increment();
      return "";
    }
    return hash;
  };
  auto commit =
      [&](int64_t i, const std::string& hash, const FeatureSet& features) {
        std::lock_guard<std::mutex> lock(mutex);
        // Features and hash in one transaction: a kill leaves the old state (no
        // hash, so the next run redoes the image).
        Database::Transaction transaction(db);
        db->WriteFeatures(project.images[i].image_id, features);
        db->WriteStageHash("extract", project.images[i].image_id, hash);
        transaction.Commit();
        ++report.num_extracted;
        report.num_keypoints += static_cast<int64_t>(features.size());
        bar.Increment();
      };
  auto fail = [&](int64_t i, const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex);
    LOG(ERROR) << "image " << project.images[i].name << " skipped: " << what;
    report.failed.push_back(project.images[i].name);
    bar.Increment();
  };
  // On the workers of a distributed run (matching/remote_stages.h): the
  // image's absolute path on the shared file system.
  std::vector<std::string> remote_hashes(project.images.size());
  RemoteWork remote;
  remote.kind = kExtractTask;
  remote.input = [&](int64_t i, int) -> std::optional<std::string> {
    std::string hash = changed(i);
    if (hash.empty()) return std::nullopt;
    remote_hashes[i] = std::move(hash);
    return EncodeExtractInput(std::filesystem::absolute(path_of(i)).string(),
                              options);
  };
  remote.done = [&](int64_t i, const std::string& output) {
    const ExtractOutput out = DecodeExtractOutput(output);
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++report.num_on_workers;
    }
    if (out.features) {
      commit(i, remote_hashes[i], *out.features);
    } else {
      fail(i, out.error);
    }
  };
  DistributedFor(
      static_cast<int64_t>(project.images.size()),
      options.num_threads,
      ClusterWorkers(),
      remote,
      [&](int64_t i) {
        const std::string hash = changed(i);
        if (hash.empty()) return;
        try {
          commit(i,
                 hash,
                 ExtractFeatures(ReadImageForExtraction(path_of(i)), options));
        } catch (const std::exception& e) {
          fail(i, e.what());
        }
      });
  bar.Finish();
  // In name order, whichever thread finished first.
  std::sort(report.failed.begin(), report.failed.end());
  report.seconds = bar.ElapsedSeconds();
  return report;
}

}  // namespace aat

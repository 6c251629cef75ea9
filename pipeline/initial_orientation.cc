// SPDX-License-Identifier: BSD-3-Clause
#include "pipeline/initial_orientation.h"

#include "core/logging.h"
#include "core/timer.h"
#include "core/units.h"
#include "io/csv.h"
#include "matching/database.h"
#include "matching/workspace.h"
#include "orientation/datum.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <iomanip>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace aat {

InitialOrientationMode ParseInitialOrientationMode(const std::string& text) {
  if (text == "auto") return InitialOrientationMode::kAuto;
  if (text == "gnss-imu") return InitialOrientationMode::kGnssImu;
  if (text == "images") return InitialOrientationMode::kImages;
  throw std::invalid_argument("initial orientation '" + text +
                              "': expected auto, gnss-imu or images");
}

ColmapRouteUse ParseColmapRouteUse(const std::string& text) {
  if (text == "never") return ColmapRouteUse::kNever;
  if (text == "fallback") return ColmapRouteUse::kFallback;
  if (text == "always") return ColmapRouteUse::kAlways;
  throw std::invalid_argument("COLMAP mapper use '" + text +
                              "': expected never, fallback or always");
}

bool HasConsumerGradePriors(const Project& project) {
  return RadToDeg(project.stochastic.imu_sigma_rad.maxCoeff()) >=
         kConsumerAttitudeSigmaDeg;
}

bool UsesImageOrientation(
    InitialOrientationMode mode,
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& prior_eos) {
  switch (mode) {
    case InitialOrientationMode::kGnssImu:
      return false;
    case InitialOrientationMode::kImages:
      return true;
    case InitialOrientationMode::kAuto:
      break;
  }
  for (const Image& image : project.images) {
    if (!prior_eos.count(image.image_id)) return true;
  }
  return HasConsumerGradePriors(project);
}

namespace {

// COLMAP's mapper on the same matches (the second route): replaces `model`
// when it registers more images (with kAlways: at least as many).
void TryColmapRoute(const Database& database,
                    const Project& project,
                    const ColmapRoute& colmap_route,
                    bool refine_camera_constant,
                    ImageOrientationResult* model,
                    std::ostream& log) {
  const Clock::time_point start = Clock::now();
  ColmapMapperOptions mapper = colmap_route.mapper;
  mapper.refine_focal_length = refine_camera_constant;
  std::string why;
  std::optional<ImageOrientationResult> colmap;
  try {
    colmap = OrientWithColmapMapper(database.path(),
                                    colmap_route.image_dir,
                                    colmap_route.work_dir,
                                    project,
                                    mapper,
                                    &why);
  } catch (const std::exception& e) {
    // A second route that fails leaves the run's own result.
    why = e.what();
  }
  const size_t ours = model->Success() ? model->poses.size() : 0;
  if (!colmap) {
    log << "orientation: COLMAP's mapper (second route): " << why << std::endl;
    return;
  }
  const bool better = colmap_route.use == ColmapRouteUse::kAlways
                          ? colmap->poses.size() >= ours
                          : colmap->poses.size() > ours;
  log << "orientation: COLMAP's mapper on the same matches (second route, "
      << FormatFixed(SecondsSince(start), 1) << " s): " << colmap->poses.size()
      << " images registered, " << colmap->points.size()
      << " points, mean track length "
      << FormatFixed(colmap->mean_track_length, 2) << ", RMS "
      << FormatFixed(colmap->rms_reprojection_error_px, 2) << " px; "
      << (better ? "used" : "not used") << " (the run's own: " << ours
      << " images)" << std::endl;
  if (better) *model = std::move(*colmap);
}

// The model of the block in a frame of its own: structure from motion on
// the verified matches, COLMAP's mapper as the second route where the
// colmap_route asks for it. Throws when no model could be made.
ImageOrientationResult ModelFromMatches(
    const Database& database,
    const ImageOrientationOptions& options,
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& eos,
    std::ostream& log,
    const ColmapRoute& colmap_route) {
  const std::vector<PairMatches> pairs = ReadVerifiedMatches(database);
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  std::map<ImageId, OrientationImage> images;
  for (const Image& image : project.images) {
    keypoints[image.image_id] = database.ReadKeypoints(image.image_id);
    images[image.image_id] =
        OrientationImage{&project.CameraOf(image), &keypoints[image.image_id]};
  }
  // c is estimated from the images only where the adjustment will free it
  // too: a block whose datum is its control points. With GNSS as the datum
  // it is held at its a-priori value (not separable from the flying height).
  int num_positions = 0;
  for (const Image& image : project.images)
    num_positions += image.gnss_imu.has_position ? 1 : 0;
  ImageOrientationOptions sfm_options = options;
  sfm_options.refine_camera_constant =
      options.refine_camera_constant && num_positions < 3;
  ImageOrientationResult model =
      OrientImagesFromMatches(images, pairs, sfm_options);
  log << "orientation: from the images: " << model.BriefReport() << std::endl;
  const bool incomplete = !model.Success() || !model.unregistered.empty();
  if (colmap_route.use == ColmapRouteUse::kAlways ||
      (colmap_route.use == ColmapRouteUse::kFallback && incomplete)) {
    TryColmapRoute(database,
                   project,
                   colmap_route,
                   sfm_options.refine_camera_constant,
                   &model,
                   log);
  }
  if (!model.Success()) {
    throw std::runtime_error(
        "the images could not be oriented from their "
        "matches: " +
        model.failure);
  }
  for (const ImageId id : model.unregistered) {
    log << "orientation: " << project.images.at(id - 1).name
        << " not registered from the images"
        << (eos.count(id) ? " (keeps its GNSS/IMU orientation)" : "")
        << std::endl;
  }
  return model;
}

// Datum 1: GNSS antenna positions (the lever arm, centimetres to
// decimetres on drones, is left to the adjustment). Sets `datum` when the
// block has three or more positions.
SimilarityFit GnssDatum(const ImageOrientationResult& model,
                        const Project& project,
                        const std::map<ImageId, ExteriorOrientation>& eos,
                        std::string* datum,
                        std::ostream& log) {
  std::vector<Eigen::Vector3d> from, to;
  std::vector<Eigen::Matrix3d> from_r, to_r;
  double gnss_sigma_m = project.stochastic.gnss_sigma_m.maxCoeff();
  for (const auto& [id, pose] : model.poses) {
    const Image& image = project.images.at(id - 1);
    if (!image.gnss_imu.has_position) continue;
    from.push_back(pose.center_in_mapping);
    to.push_back(image.gnss_imu.position_in_mapping);
    if (image.gnss_imu.position_sigma_m)
      gnss_sigma_m =
          std::max(gnss_sigma_m, image.gnss_imu.position_sigma_m->maxCoeff());
    const auto prior = eos.find(id);
    if (prior != eos.end()) {
      from_r.push_back(pose.mapping_from_camera);
      to_r.push_back(prior->second.mapping_from_camera);
    }
  }
  SimilarityFit fit;
  fit.failure = "no GNSS positions";
  if (from.size() < 3) return fit;
  SimilarityFitOptions fit_options;
  // Five sigma of the positions, at least 1 m: only gross errors go.
  fit_options.max_residual_m = std::max(1.0, 5.0 * gnss_sigma_m);
  fit = FitSimilarity(from, to, fit_options);
  *datum = "GNSS";
  if (!fit.Success() && from_r.size() == from.size()) {
    log << "orientation: GNSS datum: " << fit.failure
        << "; the rotation from the attitudes" << std::endl;
    fit = FitSimilarityWithRotations(from, to, from_r, to_r, fit_options);
    *datum = "GNSS and attitudes";
  }
  if (!fit.Success()) {
    log << "orientation: GNSS datum: " << fit.failure << std::endl;
    return fit;
  }
  size_t i = 0;
  for (const auto& [id, pose] : model.poses) {
    if (!project.images.at(id - 1).gnss_imu.has_position) continue;
    if (!fit.inlier[i] || fit.residual_m[i] > 3.0 * gnss_sigma_m) {
      log << "orientation: GNSS datum: " << project.images.at(id - 1).name
          << " residual " << FormatFixed(fit.residual_m[i], 2) << " m"
          << (fit.inlier[i] ? "" : " (not used)") << std::endl;
    }
    ++i;
  }
  return fit;
}

// Datum 2: control points intersected in the model. Throws when they give
// none either (`gnss_failure`: why the GNSS datum failed).
SimilarityFit ControlPointDatum(
    const ImageOrientationResult& model,
    const Project& project,
    const std::optional<std::set<std::string>>& control,
    const std::string& gnss_failure,
    std::ostream& log) {
  std::set<PointId> ids;
  for (const GroundPoint& g : project.ground_points) {
    if (g.role != GroundPointRole::CONTROL) continue;
    if (control && !control->count(g.name)) continue;
    ids.insert(g.point_id);
  }
  const std::vector<IntersectedGroundPoint> points =
      IntersectGroundPoints(project, ids, model.poses, model.cameras);
  std::vector<Eigen::Vector3d> from, to;
  for (const IntersectedGroundPoint& p : points) {
    from.push_back(p.position);
    to.push_back(project.ground_points.at(p.point_id - 1).position_in_mapping);
  }
  SimilarityFitOptions fit_options;
  fit_options.max_residual_m = 2.0;
  const SimilarityFit fit = FitSimilarity(from, to, fit_options);
  if (!fit.Success()) {
    throw std::runtime_error(
        "the block has no datum: GNSS (" + gnss_failure +
        "); control points: " + std::to_string(ids.size()) + " selected, " +
        std::to_string(points.size()) +
        " with two or more rays in oriented images (" + fit.failure +
        "). Give three or more control points measured in two or more "
        "images each, or GNSS positions");
  }
  for (size_t i = 0; i < points.size(); ++i) {
    log << "orientation: control point "
        << project.ground_points.at(points[i].point_id - 1).name << ": "
        << points[i].num_rays << " rays, residual "
        << FormatFixed(fit.residual_m[i], 3) << " m"
        << (fit.inlier[i] ? "" : " (not used: beyond 2 m)") << std::endl;
  }
  return fit;
}

}  // namespace

InitialOrientationOutcome OrientFromImages(
    const Database& database,
    const std::optional<std::set<std::string>>& control,
    const ImageOrientationOptions& options,
    Project* project,
    std::map<ImageId, ExteriorOrientation>* eos,
    std::ostream& log,
    const ColmapRoute& colmap_route) {
  InitialOrientationOutcome outcome;
  outcome.model =
      ModelFromMatches(database, options, *project, *eos, log, colmap_route);
  const ImageOrientationResult& model = outcome.model;
  SimilarityFit fit = GnssDatum(model, *project, *eos, &outcome.datum, log);
  if (!fit.Success()) {
    fit = ControlPointDatum(model, *project, control, fit.failure, log);
    outcome.datum = "control points";
  }
  outcome.datum_rms_m = fit.rms_m;
  outcome.num_datum_points = fit.num_inliers;
  log << "orientation: datum from " << outcome.datum << ": " << fit.num_inliers
      << " of " << fit.inlier.size() << " points, RMS "
      << FormatFixed(fit.rms_m, 3) << " m, scale "
      << FormatFixed(fit.transform.scale, 6) << std::endl;

  for (const auto& [id, pose] : model.poses)
    (*eos)[id] = fit.transform.Apply(pose);
  std::vector<double> heights;
  for (const ModelPoint& p : model.points)
    heights.push_back(fit.transform.Apply(p.position).z());
  if (!heights.empty()) {
    std::nth_element(
        heights.begin(), heights.begin() + heights.size() / 2, heights.end());
    outcome.terrain_height_m = heights[heights.size() / 2];
  }
  for (auto& [id, camera] : project->cameras) {
    const auto estimated = model.cameras.find(id);
    if (estimated == model.cameras.end() || !camera.nominal) continue;
    log << "orientation: camera " << camera.name << " (nominal): c "
        << FormatFixed(camera.camera_constant_mm, 4) << " -> "
        << FormatFixed(estimated->second.camera_constant_mm, 4) << " mm, k1 "
        << FormatFixed(camera.k1, 4) << " -> "
        << FormatFixed(estimated->second.k1, 4) << ", k2 "
        << FormatFixed(camera.k2, 4) << " -> "
        << FormatFixed(estimated->second.k2, 4)
        << " (initial values of the self-calibration)" << std::endl;
    camera.camera_constant_mm = estimated->second.camera_constant_mm;
    camera.k1 = estimated->second.k1;
    camera.k2 = estimated->second.k2;
  }
  return outcome;
}

std::string FormatImageOrientationState(
    const Project& project,
    const std::map<ImageId, ExteriorOrientation>& eos,
    double terrain_height_m) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << std::setprecision(17);
  s << "terrain_height_m " << terrain_height_m << "\n";
  for (const auto& [id, camera] : project.cameras) {
    s << "camera " << id << " " << camera.camera_constant_mm << " " << camera.k1
      << " " << camera.k2 << "\n";
  }
  for (const auto& [id, eo] : eos) {
    s << "eo " << id;
    for (int i = 0; i < 3; ++i) s << " " << eo.center_in_mapping(i);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) s << " " << eo.mapping_from_camera(r, c);
    }
    s << "\n";
  }
  return s.str();
}

double ApplyImageOrientationState(const std::string& path,
                                  Project* project,
                                  std::map<ImageId, ExteriorOrientation>* eos) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, 0, "", "cannot open");
  std::optional<double> terrain;
  std::map<CameraId, std::array<double, 3>> cameras;
  std::map<ImageId, ExteriorOrientation> read;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream fields(line);
    fields.imbue(std::locale::classic());
    std::string kind;
    if (!(fields >> kind)) continue;
    std::string rest;
    if (kind == "terrain_height_m") {
      double h = 0.0;
      if (!(fields >> h) || (fields >> rest)) {
        ThrowInputError(path, number, kind, "expected one number");
      }
      terrain = h;
    } else if (kind == "camera") {
      CameraId id = 0;
      std::array<double, 3> v{};
      if (!(fields >> id >> v[0] >> v[1] >> v[2]) || (fields >> rest)) {
        ThrowInputError(path, number, kind, "expected ID C_MM K1 K2");
      }
      if (project->cameras.count(id) == 0) {
        ThrowInputError(path,
                        number,
                        kind,
                        "camera " + std::to_string(id) + " not in the project");
      }
      cameras[id] = v;
    } else if (kind == "eo") {
      ImageId id = 0;
      ExteriorOrientation eo;
      bool ok = static_cast<bool>(fields >> id);
      for (int i = 0; i < 3 && ok; ++i)
        ok = static_cast<bool>(fields >> eo.center_in_mapping(i));
      for (int i = 0; i < 9 && ok; ++i) {
        ok = static_cast<bool>(fields >> eo.mapping_from_camera(i / 3, i % 3));
      }
      if (!ok || (fields >> rest)) {
        ThrowInputError(path, number, kind, "expected IMAGE_ID and 12 numbers");
      }
      if (id < 1 || id > project->images.size()) {
        ThrowInputError(path,
                        number,
                        kind,
                        "image " + std::to_string(id) + " not in the project");
      }
      read[id] = eo;
    } else {
      ThrowInputError(path, number, kind, "unknown line");
    }
  }
  if (!terrain) ThrowInputError(path, number, "terrain_height_m", "missing");
  for (const auto& [id, v] : cameras) {
    Camera& camera = project->cameras.at(id);
    camera.camera_constant_mm = v[0];
    camera.k1 = v[1];
    camera.k2 = v[2];
  }
  for (const auto& [id, eo] : read) (*eos)[id] = eo;
  return *terrain;
}

}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/adjustment_setup.h"

#include "adjustment/adjustment_state.h"
#include "adjustment/cost_functors.h"
#include "core/logging.h"
#include "core/sensor_orientation.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include <algorithm>
#include <memory>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace aat {
namespace internal {
namespace {

// Weight vector 1/sigma from a group's sigma list (one or n values) or from
// `fallback` (per component, 0 = none): a component without sigma gets 0.
Eigen::VectorXd PriorWeights(const ParameterGroupConfig& group,
                             const Eigen::VectorXd& fallback) {
  const int n = static_cast<int>(fallback.size());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    double sigma = fallback[i];
    if (group.sigma.size() == 1) sigma = group.sigma[0];
    if (static_cast<int>(group.sigma.size()) == n) sigma = group.sigma[i];
    if (sigma > 0.0) weight[i] = 1.0 / sigma;
  }
  return weight;
}

// The one rule for an observation's sigma: an option's override, else the
// observation's own sigma where options.use_observation_sigmas and it has
// one, else the project's stochastic model.
template <typename T>
T ResolveSigma(const std::optional<T>& override_sigma,
               bool use_own,
               const std::optional<T>& own,
               const T& model) {
  if (override_sigma) return *override_sigma;
  if (use_own && own) return *own;
  return model;
}

// Camera blocks at certificate + a-priori correction; the intrinsics of
// groups not estimated are constant.
void AddCameras(AdjustmentState* state) {
  for (const auto& [id, camera] : state->project.cameras) {
    CameraBlock block;
    block.id = id;
    block.certificate = camera;
    block.a_priori =
        camera.Params() + state->calibration.InteriorCorrection(id);
    for (int i = 0; i < kNumCameraParams; ++i)
      block.params[i] = block.a_priori[i];
    auto fix = [&block](const ParameterGroupConfig& group,
                        std::initializer_list<int> indices) {
      if (group.IsEstimated()) return;
      for (int index : indices) block.constant_indices.push_back(index);
    };
    fix(state->config.camera_constant, {kParamC});
    fix(state->config.principal_point, {kParamX0, kParamY0});
    fix(state->config.radial_distortion, {kParamK1, kParamK2, kParamK3});
    if (state->config.radial_distortion.IsEstimated()) {
      THROW_CHECK(state->config.num_radial_terms >= 1 &&
                  state->config.num_radial_terms <= 3);
      for (int i = state->config.num_radial_terms; i < 3; ++i)
        block.constant_indices.push_back(kParamK1 + i);
    }
    fix(state->config.decentring_distortion, {kParamP1, kParamP2});
    std::sort(block.constant_indices.begin(), block.constant_indices.end());
    if (state->project.cameras.size() > 1)
      block.suffix = "[" + std::to_string(id) + "]";
    state->camera_index[id] = static_cast<int>(state->cameras.size());
    state->cameras.push_back(block);
  }
}

// Strip blocks (t0 is the a-priori calibration's or the strip's mean time)
// and the system calibration blocks at their a-priori values.
void AddStripsAndSystemBlocks(AdjustmentState* state) {
  std::map<StripId, std::vector<double>> strip_times;
  for (const Image& image : state->project.images) {
    strip_times[image.strip_id].push_back(image.time_s);
  }
  for (const auto& [id, times] : strip_times) {
    StripBlock strip;
    strip.id = id;
    const auto it = state->calibration.strips.find(id);
    if (it != state->calibration.strips.end()) {
      strip.a_priori = it->second;
    } else {
      double mean = 0.0;
      for (double t : times) mean += t;
      strip.a_priori.t0_s = mean / times.size();
    }
    strip.t0_s = strip.a_priori.t0_s;
    for (int i = 0; i < 3; ++i) {
      strip.gnss_shift[i] = strip.a_priori.gnss_shift_m[i];
      strip.gnss_drift[i] = strip.a_priori.gnss_drift_m_per_s[i];
      strip.attitude_shift[i] = strip.a_priori.attitude_shift_rad[i];
      strip.attitude_drift[i] = strip.a_priori.attitude_drift_rad_per_s[i];
    }
    state->strip_index[id] = static_cast<int>(state->strips.size());
    state->strips.push_back(strip);
  }

  for (int i = 0; i < 3; ++i) {
    state->lever_arm[i] = state->calibration.lever_arm_correction_m[i];
    state->gnss_shift[i] = state->calibration.gnss_shift_m[i];
  }
  state->time_offset[0] = state->calibration.time_offset_s;
  EigenQuaternionFromRotation(
      BodyFromCameraOf(state->project, state->calibration), state->mounting);
}

// Image blocks; `image_index` maps image ids to them. False (summary.message
// set) for an image with neither GNSS/IMU nor an initial orientation.
bool AddImages(
    AdjustmentState* state,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations,
    std::map<ImageId, int>* image_index_out) {
  std::map<ImageId, int>& image_index = *image_index_out;
  const auto velocities = EstimateVelocities(state->project);
  for (const Image& image : state->project.images) {
    ImageBlock block;
    block.image = &image;
    const auto cam = state->camera_index.find(image.camera_id);
    THROW_CHECK_MSG(cam != state->camera_index.end(),
                    "image " << image.name << " has unknown camera");
    block.camera = cam->second;
    block.strip = state->strip_index.at(image.strip_id);
    const auto v = velocities.find(image.image_id);
    if (v != velocities.end()) block.velocity = v->second;
    block.constant = state->config.constant_images.count(image.image_id) > 0;
    const auto initial = initial_orientations.find(image.image_id);
    const bool has_initial = initial != initial_orientations.end();
    if (has_initial) block.initial = initial->second;
    if (!has_initial &&
        !(image.gnss_imu.has_position && image.gnss_imu.has_attitude)) {
      state->summary.message = "image " + image.name +
                               " has no GNSS position/attitude and no initial "
                               "orientation";
      return false;
    }
    image_index[image.image_id] = static_cast<int>(state->images.size());
    state->images.push_back(block);
  }
  state->summary.num_images = static_cast<int>(state->images.size());
  return true;
}

// Control points, and check points entering as tie points where the
// configuration says so; returns point id -> point index.
std::unordered_map<PointId, int> AddGroundPoints(AdjustmentState* state) {
  if (state->config.control_points) {
    for (const std::string& name : *state->config.control_points) {
      const GroundPoint* point = state->project.FindGroundPoint(name);
      THROW_CHECK_MSG(point != nullptr, "unknown control point " << name);
      THROW_CHECK_MSG(point->role == GroundPointRole::CONTROL,
                      "point " << name << " is a check point");
    }
  }
  std::unordered_map<PointId, int> ground_index;
  for (const GroundPoint& ground : state->project.ground_points) {
    const bool control = ground.role == GroundPointRole::CONTROL &&
                         (!state->config.control_points ||
                          state->config.control_points->count(ground.name));
    if (!control && !state->config.non_control_points_as_tie_points) continue;
    PointBlock point;
    point.kind =
        control ? AdjustedPointKind::CONTROL : AdjustedPointKind::CHECK_AS_TIE;
    point.id = ground.point_id;
    point.name = ground.name;
    point.ground = &ground;
    for (int i = 0; i < 3; ++i) point.xyz[i] = ground.position_in_mapping[i];
    ground_index[ground.point_id] = static_cast<int>(state->points.size());
    state->points.push_back(point);
  }
  return ground_index;
}

// Image observations of control and tie points; the rays of check points
// that do not enter are kept for their prediction only.
void AddImageObservations(
    AdjustmentState* state,
    const std::vector<ImageMeasurement>& tie_measurements,
    const std::map<ImageId, int>& image_index,
    const std::unordered_map<PointId, int>& ground_index) {
  auto image_sigma = [state](const ImageMeasurement& m) {
    return ResolveSigma(
        state->options.image_sigma_mm,
        state->options.use_observation_sigmas,
        m.sigma_mm > 0.0 ? std::optional<double>(m.sigma_mm) : std::nullopt,
        state->project.stochastic.image_sigma_mm);
  };
  // (point, image) pairs seen so far.
  std::unordered_set<uint64_t> seen;
  seen.reserve(state->project.measurements.size() + tie_measurements.size());
  state->observations.reserve(state->project.measurements.size() +
                              tie_measurements.size() + state->points.size() +
                              2 * state->images.size() + 64);
  int duplicates = 0;
  auto add_image_obs =
      [&](const ImageMeasurement& m, int point, ObservationGroup group) {
        const auto img = image_index.find(m.image_id);
        THROW_CHECK_MSG(img != image_index.end(),
                        "measurement of unknown image " << m.image_id);
        const uint64_t key = (static_cast<uint64_t>(point) << 32) |
                             static_cast<uint32_t>(img->second);
        if (!seen.insert(key).second) {
          ++duplicates;
          return;
        }
        Observation obs;
        obs.group = group;
        obs.image = img->second;
        obs.point = point;
        obs.size = 2;
        obs.value.head<2>() = m.xy_mm;
        obs.sigma = Eigen::Vector3d::Constant(image_sigma(m));
        state->observations.push_back(obs);
      };
  // Check points that do not enter (the default): their rays are kept for
  // the prediction only.
  std::unordered_map<PointId, int> check_index;
  if (state->options.predict_check_points) {
    for (const GroundPoint& ground : state->project.ground_points) {
      if (ground.role != GroundPointRole::CHECK ||
          ground_index.count(ground.point_id))
        continue;
      CheckPointBlock check;
      check.ground = &ground;
      check_index[ground.point_id] =
          static_cast<int>(state->check_points.size());
      state->check_points.push_back(check);
    }
  }
  for (const ImageMeasurement& m : state->project.measurements) {
    const auto check = check_index.find(m.point_id);
    if (check != check_index.end()) {
      const auto img = image_index.find(m.image_id);
      if (img != image_index.end()) {
        CheckPointBlock& point = state->check_points[check->second];
        bool seen_image = false;
        for (const CheckRay& ray : point.rays)
          seen_image |= ray.image == img->second;
        if (!seen_image)
          point.rays.push_back({img->second, m.xy_mm, image_sigma(m)});
      }
      continue;
    }
    const auto it = ground_index.find(m.point_id);
    if (it == ground_index.end()) continue;  // ICP or unknown: never enters
    const PointBlock& point = state->points[it->second];
    add_image_obs(m,
                  it->second,
                  point.kind == AdjustedPointKind::CONTROL
                      ? ObservationGroup::CONTROL_IMAGE
                      : ObservationGroup::TIE_IMAGE);
  }
  std::unordered_map<PointId, int> tie_index;
  for (const ImageMeasurement& m : tie_measurements) {
    auto it = tie_index.find(m.point_id);
    if (it == tie_index.end()) {
      PointBlock point;
      point.kind = AdjustedPointKind::TIE;
      point.id = m.point_id;
      it = tie_index.emplace(m.point_id, static_cast<int>(state->points.size()))
               .first;
      state->points.push_back(point);
    }
    add_image_obs(m, it->second, ObservationGroup::TIE_IMAGE);
  }
  if (duplicates > 0) {
    state->summary.warnings.push_back(
        std::to_string(duplicates) +
        " repeated measurements of a point in the "
        "same image ignored");
  }
}

// The coordinates of the control points as observations.
void AddGcpObservations(AdjustmentState* state) {
  const StochasticModel& stochastic = state->project.stochastic;
  const bool use_own = state->options.use_observation_sigmas;
  for (size_t p = 0; p < state->points.size(); ++p) {
    const PointBlock& point = state->points[p];
    if (point.kind != AdjustedPointKind::CONTROL) continue;
    Observation obs;
    obs.group = ObservationGroup::GCP;
    obs.point = static_cast<int>(p);
    obs.size = 3;
    obs.value = point.ground->position_in_mapping;
    const double sxy = ResolveSigma(state->options.gcp_sigma_xy_m,
                                    use_own,
                                    std::optional(point.ground->sigma_xy_m),
                                    stochastic.gcp_sigma_xy_m);
    const double sz = ResolveSigma(state->options.gcp_sigma_z_m,
                                   use_own,
                                   std::optional(point.ground->sigma_z_m),
                                   stochastic.gcp_sigma_z_m);
    obs.sigma = Eigen::Vector3d(sxy, sxy, sz);
    state->observations.push_back(obs);
  }
}

// GNSS positions and IMU attitudes as observations.
void AddGnssImuObservations(AdjustmentState* state) {
  const StochasticModel& stochastic = state->project.stochastic;
  const bool use_own = state->options.use_observation_sigmas;
  for (size_t i = 0; i < state->images.size(); ++i) {
    const GnssImuObservation& g = state->images[i].image->gnss_imu;
    if (state->config.use_gnss && g.has_position) {
      Observation obs;
      obs.group = ObservationGroup::GNSS;
      obs.image = static_cast<int>(i);
      obs.size = 3;
      obs.value = g.position_in_mapping;
      obs.sigma = ResolveSigma(state->options.gnss_sigma_m,
                               use_own,
                               g.position_sigma_m,
                               stochastic.gnss_sigma_m);
      state->observations.push_back(obs);
    }
    if (state->config.use_imu && g.has_attitude) {
      Observation obs;
      obs.group = ObservationGroup::IMU;
      obs.image = static_cast<int>(i);
      obs.size = 3;
      obs.value = g.roll_pitch_yaw_rad;
      obs.sigma = ResolveSigma(state->options.imu_sigma_rad,
                               use_own,
                               g.attitude_sigma_rad,
                               stochastic.imu_sigma_rad);
      state->observations.push_back(obs);
    }
  }
}

}  // namespace

bool BuildState(
    AdjustmentState* state,
    const std::vector<ImageMeasurement>& tie_measurements,
    const std::map<ImageId, ExteriorOrientation>& initial_orientations) {
  state->calibration = state->project.calibration;
  state->image_sigma_mm = state->options.image_sigma_mm.value_or(
      state->project.stochastic.image_sigma_mm);
  state->summary.image_sigma_um = state->image_sigma_mm * 1e3;
  state->summary.tie_sigma_um = state->summary.image_sigma_um;  // as stated
  AddCameras(state);
  AddStripsAndSystemBlocks(state);
  std::map<ImageId, int> image_index;
  if (!AddImages(state, initial_orientations, &image_index)) return false;
  const std::unordered_map<PointId, int> ground_index = AddGroundPoints(state);
  AddImageObservations(state, tie_measurements, image_index, ground_index);
  AddGcpObservations(state);
  AddGnssImuObservations(state);
  AddPriors(state);
  // The passes start from the input sigmas (variance components scale
  // them, blunder_detection.h).
  for (Observation& obs : state->observations) obs.pass.sigma = obs.sigma;
  return true;
}

void AddJointCalibrationPrior(
    AdjustmentState* state, std::set<std::pair<const double*, int>>* covered) {
  const BundleAdjustmentConfig::CalibrationPrior& prior =
      *state->config.calibration_prior;
  const int n = static_cast<int>(prior.names.size());
  THROW_CHECK_EQ(prior.covariance.rows(), n);
  THROW_CHECK_EQ(prior.covariance.cols(), n);
  // Each name: its group, block, component and a-priori value.
  struct Entry {
    int index = 0;  // in prior.names
    double* block = nullptr;
    int block_size = 0;
    int component = 0;
    bool boresight = false;
    double value = 0.0;
  };
  std::vector<Entry> entries;
  auto axis = [](const std::string& name,
                 const std::string& prefix,
                 const char* const* axes) {
    for (int i = 0; i < 3; ++i) {
      if (name == prefix + axes[i]) return i;
    }
    return -1;
  };
  for (int k = 0; k < n; ++k) {
    const std::string& name = prior.names[k];
    THROW_CHECK_MSG(name.rfind("strip", 0) != 0,
                    "calibration_prior: strip parameters are not supported ("
                        << name << ")");
    Entry e;
    const ParameterGroupConfig* group = nullptr;
    int i = -1;
    if ((i = axis(name, "boresight_", kRpy)) >= 0) {
      group = &state->config.boresight;
      e = {k,
           state->mounting,
           4,
           i,
           true,
           state->calibration.boresight_rpy_rad[i]};
    } else if ((i = axis(name, "gnss_shift_", kXyz)) >= 0) {
      group = &state->config.gnss_shift;
      e = {k,
           state->gnss_shift,
           3,
           i,
           false,
           state->calibration.gnss_shift_m[i]};
    } else if ((i = axis(name, "lever_arm_", kXyz)) >= 0) {
      group = &state->config.lever_arm;
      e = {k,
           state->lever_arm,
           3,
           i,
           false,
           state->calibration.lever_arm_correction_m[i]};
    } else if (name == "time_offset") {
      group = &state->config.time_offset;
      e = {
          k, state->time_offset, 1, 0, false, state->calibration.time_offset_s};
    } else {
      for (CameraBlock& camera : state->cameras) {
        for (int p = 0; p < kNumCameraParams; ++p) {
          std::string param = CameraParamName(p);
          if (p <= kParamY0) param = "d" + param;
          if (name != param + camera.suffix) continue;
          group = p == kParamC    ? &state->config.camera_constant
                  : p <= kParamY0 ? &state->config.principal_point
                  : p <= kParamK3 ? &state->config.radial_distortion
                                  : &state->config.decentring_distortion;
          e = {
              k, camera.params, kNumCameraParams, p, false, camera.a_priori[p]};
        }
      }
    }
    THROW_CHECK_MSG(group != nullptr,
                    "calibration_prior: unknown parameter " << name);
    if (group->mode == ParameterMode::PRIOR) entries.push_back(e);
  }
  if (entries.empty()) return;
  // The covariance of the entries kept, and its whitening W = L^-1.
  const int m = static_cast<int>(entries.size());
  Eigen::MatrixXd sigma(m, m);
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b)
      sigma(a, b) = prior.covariance(entries[a].index, entries[b].index);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  THROW_CHECK_MSG(llt.info() == Eigen::Success,
                  "calibration_prior: the covariance is not positive definite");
  auto functor = std::make_shared<CorrelatedPriorFunctor>();
  functor->whitening = llt.matrixL().solve(Eigen::MatrixXd::Identity(m, m));
  functor->prior.resize(m);
  functor->nominal = state->project.nominal_body_from_camera;
  Observation obs;
  obs.group = ObservationGroup::PRIOR;
  obs.size = m;
  obs.prior_weight = Eigen::VectorXd::Ones(m);
  obs.label = "calibration (joint)";
  for (int a = 0; a < m; ++a) {
    const Entry& e = entries[a];
    auto it =
        std::find(obs.prior_blocks.begin(), obs.prior_blocks.end(), e.block);
    if (it == obs.prior_blocks.end()) {
      obs.prior_blocks.push_back(e.block);
      obs.prior_block_sizes.push_back(e.block_size);
      it = obs.prior_blocks.end() - 1;
    }
    functor->components.push_back(
        {static_cast<int>(it - obs.prior_blocks.begin()),
         e.component,
         e.boresight});
    functor->prior[a] = e.value;
    covered->insert({e.block, e.component});
  }
  obs.prior_value = functor->prior;
  obs.joint_prior = functor;
  state->observations.push_back(obs);
}

void AddPriors(AdjustmentState* state) {
  // The joint prior of BundleAdjustmentConfig::calibration_prior first; the
  // components it covers get no independent prior below.
  std::set<std::pair<const double*, int>> covered;
  if (state->config.calibration_prior)
    AddJointCalibrationPrior(state, &covered);
  auto add = [state, &covered](const ParameterGroupConfig& group,
                               double* block,
                               int size,
                               const Eigen::VectorXd& value,
                               const Eigen::VectorXd& fallback_sigma,
                               const std::string& label,
                               bool boresight = false) {
    if (group.mode != ParameterMode::PRIOR) return;
    Observation obs;
    obs.group = ObservationGroup::PRIOR;
    obs.size = size;
    obs.prior_block = block;
    obs.prior_value = value;
    obs.prior_weight = PriorWeights(group, fallback_sigma);
    for (int i = 0; i < size; ++i) {
      if (covered.count({block, i})) obs.prior_weight[i] = 0.0;
    }
    obs.prior_is_boresight = boresight;
    obs.label = label;
    if (obs.prior_weight.maxCoeff() > 0.0) state->observations.push_back(obs);
  };
  add(state->config.boresight,
      state->mounting,
      3,
      state->calibration.boresight_rpy_rad,
      Eigen::VectorXd::Zero(3),
      "boresight",
      true);
  add(state->config.gnss_shift,
      state->gnss_shift,
      3,
      state->calibration.gnss_shift_m,
      Eigen::VectorXd::Zero(3),
      "gnss_shift");
  add(state->config.lever_arm,
      state->lever_arm,
      3,
      state->calibration.lever_arm_correction_m,
      state->project.lever_arm.sigma_m,
      "lever_arm");
  add(state->config.time_offset,
      state->time_offset,
      1,
      Eigen::VectorXd::Constant(1, state->calibration.time_offset_s),
      Eigen::VectorXd::Zero(1),
      "time_offset");
  for (CameraBlock& camera : state->cameras) {
    // One prior over all 8 intrinsics, each component weighted by its own
    // group's sigma (or the certificate's); fixed components get weight 0.
    Eigen::VectorXd weight = Eigen::VectorXd::Zero(kNumCameraParams);
    auto fill = [&](const ParameterGroupConfig& group,
                    std::initializer_list<int> indices) {
      if (group.mode != ParameterMode::PRIOR) return;
      Eigen::VectorXd fallback(indices.size());
      int k = 0;
      for (int index : indices) fallback[k++] = camera.certificate.sigma[index];
      const Eigen::VectorXd w = PriorWeights(group, fallback);
      k = 0;
      for (int index : indices) weight[index] = w[k++];
    };
    fill(state->config.camera_constant, {kParamC});
    fill(state->config.principal_point, {kParamX0, kParamY0});
    fill(state->config.radial_distortion, {kParamK1, kParamK2, kParamK3});
    fill(state->config.decentring_distortion, {kParamP1, kParamP2});
    for (int i = 0; i < kNumCameraParams; ++i) {
      if (covered.count({camera.params, i})) weight[i] = 0.0;
    }
    if (weight.maxCoeff() <= 0.0) continue;
    Observation obs;
    obs.group = ObservationGroup::PRIOR;
    obs.size = kNumCameraParams;
    obs.prior_block = camera.params;
    obs.prior_value = camera.a_priori;
    obs.prior_weight = weight;
    obs.label = "interior" + camera.suffix;
    state->observations.push_back(obs);
  }
  for (ImageBlock& image : state->images) {
    const double readout = state->ReadoutOf(image);
    if (readout > 0.0 && !image.constant) {
      add(state->config.rolling_shutter,
          image.rate,
          3,
          Eigen::VectorXd::Zero(3),
          Eigen::VectorXd::Constant(3, 0.1 / readout),
          image.image->name + ".shutter_rate");
    }
  }
  for (StripBlock& strip : state->strips) {
    const std::string s = "strip" + std::to_string(strip.id);
    add(state->config.strip_gnss_shift,
        strip.gnss_shift,
        3,
        strip.a_priori.gnss_shift_m,
        Eigen::VectorXd::Zero(3),
        s + ".gnss_shift");
    add(state->config.strip_gnss_drift,
        strip.gnss_drift,
        3,
        strip.a_priori.gnss_drift_m_per_s,
        Eigen::VectorXd::Zero(3),
        s + ".gnss_drift");
    add(state->config.strip_attitude_shift,
        strip.attitude_shift,
        3,
        strip.a_priori.attitude_shift_rad,
        Eigen::VectorXd::Zero(3),
        s + ".attitude_shift");
    add(state->config.strip_attitude_drift,
        strip.attitude_drift,
        3,
        strip.a_priori.attitude_drift_rad_per_s,
        Eigen::VectorXd::Zero(3),
        s + ".attitude_drift");
  }
}

}  // namespace internal
}  // namespace aat

// SPDX-License-Identifier: BSD-3-Clause
// The BAL "Ladybug" problem (issue 4, "Benchmark") solved (a) by a plain Ceres
// bundle adjuster (Snavely reprojection error as in Ceres'
// examples/snavely_reprojection_error.h, SPARSE_SCHUR, squared loss) and (b)
// by our adjustment engine (BundleAdjuster), with the final cost in BAL's
// units (0.5 * sum of squared pixel residuals) and the time of both.
//
//   aat_bal_bench [--file PATH] [--threads N] [--gauge-sigma S]
//                 [--max-iterations N]
// --file: default ../shared/data/bal/problem-49-7776-pre.txt (relative to the
//   working directory, the repository); a missing
//   file is reported and the program exits 0.
// --gauge-sigma: sigma of the weak position priors that give (b) a datum,
//   in the problem's length unit (default 1000).
// --max-iterations: of both solvers (default 100, the adjuster's default).
//
// Mapping of BAL onto our model (core/camera.h): BAL P = R X + t,
// p = -P / P.z, x = f (1 + k1 |p|^2 + k2 |p|^4) p is our collinearity
// projection with R_c^m = R^T, X0 = -R^T t, c = f, x0 = y0 = 0, the image
// "millimetres" being pixels (pixel pitch 1), k1, k2 ours, k3 = p1 = p2 = 0.
// One Camera per BAL camera. BAL has no datum (7 gauge freedoms); the
// adjuster refuses a block without GNSS positions and fewer than three
// control points, so (b) first tries without any datum (reported), then adds
// a GNSS position prior at every initial camera centre with a large sigma
// (a weak gauge, negligible in the cost).
#include "adjustment/bundle_adjuster.h"
#include "core/camera.h"
#include "core/scene.h"
#include "core/sensor_orientation.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct BalProblem {
  int num_cameras = 0;
  int num_points = 0;
  struct Observation {
    int camera = 0;
    int point = 0;
    double x = 0.0, y = 0.0;
  };
  std::vector<Observation> observations;
  std::vector<double> cameras;  // 9 per camera: r, t, f, k1, k2
  std::vector<double> points;   // 3 per point
};

BalProblem ReadBal(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  BalProblem problem;
  int num_observations = 0;
  file >> problem.num_cameras >> problem.num_points >> num_observations;
  problem.observations.resize(num_observations);
  for (BalProblem::Observation& obs : problem.observations)
    file >> obs.camera >> obs.point >> obs.x >> obs.y;
  problem.cameras.resize(9 * problem.num_cameras);
  for (double& v : problem.cameras) file >> v;
  problem.points.resize(3 * problem.num_points);
  for (double& v : problem.points) file >> v;
  if (!file) throw std::runtime_error("truncated BAL file " + path);
  return problem;
}

// Snavely's reprojection error. Parameter blocks: camera (9: Rodrigues r,
// t, f, k1, k2), point (3). Residual: predicted - observed, pixels.
struct SnavelyReprojectionCostFunctor {
  SnavelyReprojectionCostFunctor(double x, double y) : x_(x), y_(y) {}

  template <typename T>
  bool operator()(const T* camera, const T* point, T* residual) const {
    T p[3];
    ceres::AngleAxisRotatePoint(camera, point, p);
    p[0] += camera[3];
    p[1] += camera[4];
    p[2] += camera[5];
    const T xp = -p[0] / p[2];
    const T yp = -p[1] / p[2];
    const T r2 = xp * xp + yp * yp;
    const T distortion = T(1) + r2 * (camera[7] + camera[8] * r2);
    residual[0] = camera[6] * distortion * xp - T(x_);
    residual[1] = camera[6] * distortion * yp - T(y_);
    return true;
  }

  static ceres::CostFunction* Create(double x, double y) {
    return new ceres::
        AutoDiffCostFunction<SnavelyReprojectionCostFunctor, 2, 9, 3>(
            new SnavelyReprojectionCostFunctor(x, y));
  }

  double x_, y_;
};

// 0.5 * sum of squared pixel residuals of every observation.
double BalCost(const BalProblem& problem,
               const std::vector<double>& cameras,
               const std::vector<double>& points) {
  double cost = 0.0;
  for (const BalProblem::Observation& obs : problem.observations) {
    double r[2];
    SnavelyReprojectionCostFunctor(obs.x, obs.y)(
        &cameras[9 * obs.camera], &points[3 * obs.point], r);
    cost += 0.5 * (r[0] * r[0] + r[1] * r[1]);
  }
  return cost;
}

// Cameras and points of a solution.
struct BalSolution {
  std::vector<double> cameras;
  std::vector<double> points;
};

// (a) Plain Ceres.
BalSolution SolvePlainCeres(const BalProblem& bal,
                            const ceres::Solver::Options& tolerances,
                            int num_threads) {
  std::vector<double> cameras = bal.cameras;
  std::vector<double> points = bal.points;
  ceres::Problem problem;
  for (const BalProblem::Observation& obs : bal.observations) {
    problem.AddResidualBlock(
        SnavelyReprojectionCostFunctor::Create(obs.x, obs.y),
        nullptr,
        &cameras[9 * obs.camera],
        &points[3 * obs.point]);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_SCHUR;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.function_tolerance = tolerances.function_tolerance;
  options.gradient_tolerance = tolerances.gradient_tolerance;
  options.parameter_tolerance = tolerances.parameter_tolerance;
  options.max_num_iterations = tolerances.max_num_iterations;
  options.num_threads = num_threads;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (int i = 0; i < bal.num_points; ++i)
    ordering->AddElementToGroup(&points[3 * i], 0);
  for (int i = 0; i < bal.num_cameras; ++i)
    ordering->AddElementToGroup(&cameras[9 * i], 1);
  options.linear_solver_ordering = ordering;
  ceres::Solver::Summary summary;
  const auto start = Clock::now();
  ceres::Solve(options, &problem, &summary);
  const double wall_s = SecondsSince(start);
  std::printf("(a) plain Ceres (SPARSE_SCHUR, squared loss): %s\n",
              summary.termination_type == ceres::CONVERGENCE ? "converged"
                                                             : "NOT converged");
  std::printf(
      "    initial cost %.6e, final cost %.6e (check %.6e), "
      "RMS %.3f px\n",
      summary.initial_cost,
      summary.final_cost,
      BalCost(bal, cameras, points),
      std::sqrt(2.0 * summary.final_cost / (2.0 * bal.observations.size())));
  std::printf("    iterations %d, time %.2f s (Ceres total %.2f s)\n",
              static_cast<int>(summary.iterations.size()) - 1,
              wall_s,
              summary.total_time_in_seconds);
  std::printf("    %s\n", summary.message.c_str());
  return {cameras, points};
}

// The BAL problem as our project: cameras, images with initial EO and
// (optionally) a GNSS position at the initial centre, tie measurements.
struct OurBlock {
  aat::Project project;
  std::vector<aat::ImageMeasurement> ties;
  std::map<aat::ImageId, aat::ExteriorOrientation> initial;
};

OurBlock MakeOurBlock(const BalProblem& bal) {
  OurBlock block;
  aat::Project& project = block.project;
  for (int i = 0; i < bal.num_cameras; ++i) {
    const double* cam = &bal.cameras[9 * i];
    aat::Camera camera;
    camera.camera_id = i + 1;
    camera.name = "bal" + std::to_string(i);
    camera.camera_constant_mm = cam[6];
    camera.pixel_pitch_mm = 1.0;
    camera.width_px = 100000;
    camera.height_px = 100000;
    camera.k1 = cam[7];
    camera.k2 = cam[8];
    project.cameras[camera.camera_id] = camera;

    Eigen::Matrix3d camera_from_world;  // BAL R, column-major
    ceres::AngleAxisToRotationMatrix(cam, camera_from_world.data());
    const Eigen::Vector3d t(cam[3], cam[4], cam[5]);
    aat::ExteriorOrientation eo;
    eo.mapping_from_camera = camera_from_world.transpose();
    eo.center_in_mapping = -camera_from_world.transpose() * t;

    aat::Image image;
    image.image_id = i + 1;
    image.name = "cam" + std::to_string(i);
    image.camera_id = camera.camera_id;
    image.time_s = i;
    image.strip_id = 1;
    image.gnss_imu.has_position = true;
    image.gnss_imu.position_in_mapping = eo.center_in_mapping;
    image.gnss_imu.position_in_crs = eo.center_in_mapping;
    // BundleAdjuster::Solve does not apply `initial_orientations` (it only
    // checks that they exist; InitializeOrientations direct-georeferences
    // every image with position and attitude, else leaves the identity), so
    // the initial EO is also given as an attitude that direct
    // georeferencing turns back into it (R_n^m = R_c^b = I, no lever arm);
    // use_imu = false keeps it out of the adjustment.
    image.gnss_imu.has_attitude = true;
    image.gnss_imu.roll_pitch_yaw_rad =
        aat::RollPitchYawFromCamera(Eigen::Matrix3d::Identity(),
                                    eo.mapping_from_camera,
                                    Eigen::Matrix3d::Identity());
    project.images.push_back(image);
    block.initial[image.image_id] = eo;
  }
  for (const BalProblem::Observation& obs : bal.observations) {
    aat::ImageMeasurement m;
    m.image_id = obs.camera + 1;
    m.point_id = obs.point + 1;
    m.xy_mm = Eigen::Vector2d(obs.x, obs.y);
    block.ties.push_back(m);
  }
  return block;
}

// (b) Our adjustment engine.
void SolveOurs(const BalProblem& bal,
               int num_threads,
               double gauge_sigma,
               int max_iterations,
               const BalSolution& plain) {
  OurBlock block = MakeOurBlock(bal);
  aat::BundleAdjustmentConfig config =
      *aat::BundleAdjustmentConfig::FromCalibrationSet("0");
  config.camera_constant.mode = aat::ParameterMode::FREE;
  // k1, k2 free; k3 (not in BAL's model) tied to 0.
  config.radial_distortion.mode = aat::ParameterMode::PRIOR;
  config.radial_distortion.sigma = {1e6, 1e6, 1e-9};
  config.use_imu = false;

  aat::BundleAdjustmentOptions options;
  options.num_threads = num_threads;
  options.solver_options.max_num_iterations = max_iterations;
  options.tie_point_loss = aat::LossType::TRIVIAL;
  options.data_snooping = false;
  options.compute_covariance = false;
  options.boresight_yaw_search = false;
  options.min_intersection_angle_rad = 0.0;
  options.image_sigma_mm = 1.0;  // 1 px: Ceres cost in BAL's units

  // 1. No datum at all, one camera held constant.
  {
    aat::BundleAdjustmentConfig no_datum = config;
    no_datum.use_gnss = false;
    no_datum.constant_images = {1};
    aat::BundleAdjustmentResult result;
    const aat::BundleAdjustmentSummary summary =
        aat::BundleAdjuster(options, no_datum)
            .Solve(block.project, block.ties, &result, block.initial);
    std::printf("(b1) ours, use_gnss=false, image 1 constant: %s%s%s\n",
                summary.success ? "success" : "FAILED",
                summary.message.empty() ? "" : ": ",
                summary.message.c_str());
  }

  // 2. Weak GNSS position priors at the initial centres as the gauge.
  config.use_gnss = true;
  options.gnss_sigma_m = Eigen::Vector3d::Constant(gauge_sigma);
  aat::BundleAdjustmentResult result;
  const auto start = Clock::now();
  const aat::BundleAdjustmentSummary summary =
      aat::BundleAdjuster(options, config)
          .Solve(block.project, block.ties, &result, block.initial);
  const double wall_s = SecondsSince(start);
  std::printf("(b2) ours, weak position priors (sigma %g): %s%s%s\n",
              gauge_sigma,
              summary.success ? "success" : "FAILED",
              summary.message.empty() ? "" : ": ",
              summary.message.c_str());
  std::cout << summary.BriefReport() << "\n";
  if (result.images.empty()) return;

  // Back to BAL parameters; cost of every observation whose point entered.
  std::vector<double> cameras = bal.cameras;
  std::vector<double> points = bal.points;
  for (const aat::AdjustedImage& image : result.images) {
    const int i = static_cast<int>(image.image_id) - 1;
    const Eigen::Matrix3d camera_from_world =
        image.eo.mapping_from_camera.transpose();
    ceres::RotationMatrixToAngleAxis(camera_from_world.data(), &cameras[9 * i]);
    const Eigen::Vector3d t = -camera_from_world * image.eo.center_in_mapping;
    for (int k = 0; k < 3; ++k) cameras[9 * i + 3 + k] = t[k];
    const aat::Camera& camera = result.cameras.at(image.image_id);
    cameras[9 * i + 6] = camera.camera_constant_mm;
    cameras[9 * i + 7] = camera.k1;
    cameras[9 * i + 8] = camera.k2;
  }
  std::vector<bool> entered(bal.num_points, false);
  for (const aat::AdjustedPoint& point : result.points) {
    const int j = static_cast<int>(point.point_id) - 1;
    for (int k = 0; k < 3; ++k)
      points[3 * j + k] = point.position_in_mapping[k];
    entered[j] = true;
  }
  BalProblem kept = bal;
  kept.observations.clear();
  for (const BalProblem::Observation& obs : bal.observations) {
    if (entered[obs.point]) kept.observations.push_back(obs);
  }
  const double cost = BalCost(kept, cameras, points);
  std::printf(
      "     BAL cost of the result %.6e over %zu of %zu "
      "observations (%d of %d points entered), RMS %.3f px per "
      "coordinate\n",
      cost,
      kept.observations.size(),
      bal.observations.size(),
      static_cast<int>(result.points.size()),
      bal.num_points,
      std::sqrt(cost / kept.observations.size()));
  std::printf(
      "     (the adjuster re-intersected the points; BAL's initial "
      "points are not used)\n");
  std::printf(
      "     plain Ceres (a) over the same %zu observations: BAL cost "
      "%.6e\n",
      kept.observations.size(),
      BalCost(kept, plain.cameras, plain.points));
  std::printf(
      "     Ceres cost of the final pass %.6e (incl. priors), "
      "iterations %d, passes %d, time %.2f s (solve %.2f s)\n",
      summary.final_cost,
      summary.num_iterations,
      summary.num_passes,
      wall_s,
      summary.solve_time_s);
  double max_k3 = 0.0;
  for (const auto& [id, camera] : result.cameras)
    max_k3 = std::max(max_k3, std::abs(camera.k3));
  std::printf("     max |k3| %.3g (held at 0 by its prior)\n", max_k3);
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "../shared/data/bal/problem-49-7776-pre.txt";
  int num_threads = 2;
  double gauge_sigma = 1000.0;
  int max_iterations = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : ""; };
    if (arg == "--file") {
      path = next();
    } else if (arg == "--threads") {
      num_threads = std::atoi(next().c_str());
    } else if (arg == "--gauge-sigma") {
      gauge_sigma = std::atof(next().c_str());
    } else if (arg == "--max-iterations") {
      max_iterations = std::atoi(next().c_str());
    } else {
      std::cerr << "unknown argument " << arg << "\n";
      return 2;
    }
  }
  if (!std::filesystem::exists(path)) {
    std::printf(
        "BAL file %s not found (shared data absent): nothing to "
        "benchmark\n",
        path.c_str());
    return 0;
  }
  try {
    std::printf("cores (hardware_concurrency): %u, threads %d\n",
                std::thread::hardware_concurrency(),
                num_threads);
    const BalProblem bal = ReadBal(path);
    std::printf(
        "%s: %d cameras, %d points, %zu observations; initial "
        "cost %.6e\n",
        path.c_str(),
        bal.num_cameras,
        bal.num_points,
        bal.observations.size(),
        BalCost(bal, bal.cameras, bal.points));
    aat::BundleAdjustmentOptions defaults;
    defaults.solver_options.max_num_iterations = max_iterations;
    const BalSolution plain =
        SolvePlainCeres(bal, defaults.solver_options, num_threads);
    SolveOurs(bal, num_threads, gauge_sigma, max_iterations, plain);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

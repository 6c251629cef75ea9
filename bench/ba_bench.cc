// SPDX-License-Identifier: BSD-3-Clause
// Bundle adjustment benchmark (issue 4, "Benchmark"): a simulated 1:5000
// block of about 1,000 images (25 strips x 40 images, 60 % / 60 % overlap)
// with about 200,000 tie points in the von Gruber positions, GNSS/IMU with
// the seed's noise, written as a project and read back with LoadProject (the
// route of adjustment/fredrikstad_test.cc), adjusted with BundleAdjuster.
// Prints the wall time to converge, iterations, passes, sigma0, the peak
// memory, the covariance time, the core count and the load average.
//
//   aat_ba_bench [--images N] [--strips S] [--tie-points-per-position P]
//                [--threads T] [--no-covariance] [--calibration-set 9|6|0]
//                [--iterative-schur] [--eigen-sparse] [--function-tolerance F]
//                [--trivial-loss] [--no-snooping] [--one-per-round]
//                [--preliminary-tolerance F] [--verbose] [--out DIR]
// --images: total images (default 1000), spread over --strips (default 25).
// --eigen-sparse: Eigen's sparse Cholesky for the reduced camera system
//   instead of SuiteSparse's.
// --iterative-schur: ITERATIVE_SCHUR with SCHUR_JACOBI instead of
//   SPARSE_SCHUR. --trivial-loss: no robust pass (one least-squares pass).
// --no-snooping: no data snooping. --one-per-round: the classical data
// snooping, one GCP / GNSS / IMU observation per round.
// --preliminary-tolerance: relative cost change that ends the preliminary
// passes (BundleAdjustmentOptions::preliminary_function_tolerance).
// --verbose: the adjuster's pass and
//   analysis timings on stderr. --out: project folder (default a folder
//   under /tmp, removed at the end).
#include "adjustment/bundle_adjuster.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "simulation/block_simulator.h"
#include "simulation/simulation_writer.h"

#include <glog/logging.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string LoadAverage() {
  std::ifstream file("/proc/loadavg");
  std::string line;
  std::getline(file, line);
  return line;
}

// VmHWM and VmRSS of /proc/self/status, MiB.
double StatusMib(const std::string& key) {
  std::ifstream file("/proc/self/status");
  std::string line;
  while (std::getline(file, line)) {
    if (line.rfind(key + ":", 0) == 0)
      return std::atof(line.c_str() + key.size() + 1) / 1024.0;
  }
  return 0.0;
}

double MaxRssMib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kB on Linux
}

// The project's tie points, else tie_measurements.csv beside project.yaml;
// tie point "T000123" gets id 123 (as adjustment/fredrikstad_test.cc).
std::vector<aat::ImageMeasurement> ReadTies(const aat::Project& project) {
  if (!project.tie_measurements.empty()) return project.tie_measurements;
  const aat::CsvTable table =
      aat::CsvTable::Read(project.base_dir + "/tie_measurements.csv",
                          {"image", "point", "col", "row"});
  std::vector<aat::ImageMeasurement> ties;
  ties.reserve(table.NumRows());
  for (size_t r = 0; r < table.NumRows(); ++r) {
    const aat::Image* image = project.FindImage(table.GetString(r, "image"));
    if (image == nullptr)
      throw std::runtime_error("unknown image in tie_measurements.csv");
    aat::ImageMeasurement m;
    m.image_id = image->image_id;
    m.point_id = std::stoull(table.GetString(r, "point").substr(1));
    m.xy_mm = project.CameraOf(*image).ImageFromPixel(
        Eigen::Vector2d(table.GetDouble(r, "col"), table.GetDouble(r, "row")));
    ties.push_back(m);
  }
  return ties;
}

// A 1:5000 block of `num_strips` east-west strips of about
// `images_per_strip` exposures, alternating directions, over the default
// relief; ground points on a grid over the block.
aat::SimulationOptions BlockOptions(int num_strips,
                                    int images_per_strip,
                                    int points_per_position) {
  aat::SimulationOptions options;
  aat::FlightSpec flight;
  flight.name = "b";
  flight.scale_number = 5000.0;
  flight.forward_overlap = 0.6;
  flight.extra_exposures_per_end = 1;
  const double format_m = options.camera.WidthMm() * 1e-3;
  const double base_m = (1.0 - flight.forward_overlap) * format_m * 5000.0;
  const double spacing_m = 0.4 * format_m * 5000.0;
  // N = ceil(L / B) + 1 + 2 (extra exposures): L = (N - 3) B.
  const double length_m = std::max(1, images_per_strip - 3) * base_m;
  const double width_m = (num_strips - 1) * spacing_m;
  for (int k = 0; k < num_strips; ++k) {
    aat::StripSpec strip;
    const double y = -0.5 * width_m + k * spacing_m;
    const bool east = k % 2 == 0;
    strip.start_xy_m = Eigen::Vector2d(east ? -0.5 : 0.5, 0.0) * length_m;
    strip.start_xy_m.y() = y;
    strip.end_xy_m = Eigen::Vector2d(east ? 0.5 : -0.5, 0.0) * length_m;
    strip.end_xy_m.y() = y;
    flight.strips.push_back(strip);
  }
  options.flights = {flight};
  options.ground_points.field_min_xy_m =
      Eigen::Vector2d(-0.5 * length_m, -0.5 * width_m);
  options.ground_points.field_max_xy_m =
      Eigen::Vector2d(0.5 * length_m, 0.5 * width_m);
  options.ground_points.inset_m = 100.0;
  options.ground_points.grid_columns = 9;
  options.ground_points.grid_rows = 7;
  options.ground_points.extra_points_xy_m.clear();
  options.tie_points.points_per_position = points_per_position;
  return options;
}

// The command line (see the top of this file).
struct BenchArgs {
  int num_images = 1000;
  int num_strips = 25;
  int points_per_position = 34;
  int num_threads = 2;
  bool covariance = true;
  bool iterative_schur = false;
  bool eigen_sparse = false;
  bool trivial_loss = false;
  bool snooping = true;
  double function_tolerance = 0.0;     // 0: the adjuster's default
  double preliminary_tolerance = 0.0;  // 0: the adjuster's default
  bool one_per_round = false;
  std::string calibration_set = "9";
  std::string out_dir;
};

// The arguments, or std::nullopt after the message on stderr (exit code 2).
// --verbose turns glog's verbose output to stderr on here.
std::optional<BenchArgs> ParseArgs(int argc, char** argv) {
  BenchArgs args;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : ""; };
    if (arg == "--images") {
      args.num_images = std::atoi(next().c_str());
    } else if (arg == "--strips") {
      args.num_strips = std::atoi(next().c_str());
    } else if (arg == "--tie-points-per-position") {
      args.points_per_position = std::atoi(next().c_str());
    } else if (arg == "--threads") {
      args.num_threads = std::atoi(next().c_str());
    } else if (arg == "--no-covariance") {
      args.covariance = false;
    } else if (arg == "--calibration-set") {
      args.calibration_set = next();
    } else if (arg == "--iterative-schur") {
      args.iterative_schur = true;
    } else if (arg == "--eigen-sparse") {
      args.eigen_sparse = true;
    } else if (arg == "--function-tolerance") {
      args.function_tolerance = std::atof(next().c_str());
    } else if (arg == "--preliminary-tolerance") {
      args.preliminary_tolerance = std::atof(next().c_str());
    } else if (arg == "--one-per-round") {
      args.one_per_round = true;
    } else if (arg == "--trivial-loss") {
      args.trivial_loss = true;
    } else if (arg == "--no-snooping") {
      args.snooping = false;
    } else if (arg == "--verbose") {
      FLAGS_logtostderr = true;
      FLAGS_v = 1;
    } else if (arg == "--out") {
      args.out_dir = next();
    } else {
      std::cerr << "unknown argument " << arg << "\n";
      return std::nullopt;
    }
  }
  if (args.num_strips < 1 || args.num_images < args.num_strips ||
      args.points_per_position < 1) {
    std::cerr << "need --strips >= 1, --images >= strips, "
                 "--tie-points-per-position >= 1\n";
    return std::nullopt;
  }
  return args;
}

// The simulated block as the adjustment gets it, written and read back.
struct LoadedBlock {
  // Kept through the adjustment: the memory figures of docs/benchmarks.md
  // were measured with it in memory.
  aat::SimulatedBlock block;
  aat::Project project;
  std::vector<aat::ImageMeasurement> ties;
};

// Simulates the block, writes it to args.out_dir (or a temporary folder,
// removed again) and loads it; prints its size, the times and the memory.
LoadedBlock SimulateAndLoad(const BenchArgs& args) {
  const auto sim_start = Clock::now();
  const aat::SimulationOptions options =
      BlockOptions(args.num_strips,
                   args.num_images / args.num_strips,
                   args.points_per_position);
  LoadedBlock loaded;
  loaded.block = aat::SimulateBlock(options);
  const aat::SimulatedBlock& block = loaded.block;
  const double sim_s = SecondsSince(sim_start);

  std::string out_dir = args.out_dir;
  const bool remove_dir = out_dir.empty();
  if (out_dir.empty()) {
    out_dir = (std::filesystem::temp_directory_path() /
               ("aat_ba_bench_" + std::to_string(::getpid())))
                  .string();
  }
  aat::SimulatedProjectSpec spec;
  spec.name = "bench";
  spec.description = "aat_ba_bench block";
  spec.flight_indices = {0};
  const auto io_start = Clock::now();
  aat::WriteSimulatedProject(block, spec, out_dir);
  loaded.project = aat::LoadProject(out_dir + "/project.yaml");
  loaded.ties = ReadTies(loaded.project);
  const double io_s = SecondsSince(io_start);
  if (remove_dir) std::filesystem::remove_all(out_dir);

  std::printf(
      "block: %zu images, %d strips, %d tie points, %d ground points, "
      "%zu tie observations, %zu GCP observations\n",
      loaded.project.images.size(),
      args.num_strips,
      block.NumTiePoints(),
      block.NumGroundPoints(),
      loaded.ties.size(),
      loaded.project.measurements.size());
  std::printf(
      "simulation %.1f s, write + load %.1f s; memory before "
      "adjustment: VmRSS %.0f MiB, VmHWM %.0f MiB\n",
      sim_s,
      io_s,
      StatusMib("VmRSS"),
      StatusMib("VmHWM"));
  return loaded;
}

// The adjuster's options the arguments ask for, printed.
aat::BundleAdjustmentOptions AdjustmentOptions(const BenchArgs& args) {
  aat::BundleAdjustmentOptions ba_options;
  ba_options.num_threads = args.num_threads;
  ba_options.compute_covariance = args.covariance;
  ba_options.max_covariance_parameters = 20000;
  ba_options.data_snooping = args.snooping;
  if (args.trivial_loss) ba_options.tie_point_loss = aat::LossType::TRIVIAL;
  if (args.eigen_sparse) {
    ba_options.solver_options.sparse_linear_algebra_library_type =
        ceres::EIGEN_SPARSE;
  }
  if (args.iterative_schur) {
    ba_options.solver_options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    ba_options.solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  }
  if (args.function_tolerance > 0.0)
    ba_options.solver_options.function_tolerance = args.function_tolerance;
  if (args.preliminary_tolerance > 0.0)
    ba_options.preliminary_function_tolerance = args.preliminary_tolerance;
  ba_options.snoop_several_per_round = !args.one_per_round;
  std::printf(
      "calibration set %s, linear solver %s, function tolerance "
      "%g (preliminary passes %g), loss %s, snooping %s, covariance %s, "
      "threads %d\n",
      args.calibration_set.c_str(),
      args.iterative_schur ? "ITERATIVE_SCHUR+SCHUR_JACOBI" : "SPARSE_SCHUR",
      ba_options.solver_options.function_tolerance,
      ba_options.preliminary_function_tolerance,
      args.trivial_loss ? "trivial" : "cauchy (robust pass)",
      !args.snooping       ? "off"
      : args.one_per_round ? "on (one per round)"
                           : "on (several per round)",
      args.covariance ? "on" : "off",
      args.num_threads);
  std::fflush(stdout);
  return ba_options;
}

// The adjustment's figures, the peak memory and the load at the end.
void PrintResults(const aat::BundleAdjustmentSummary& summary,
                  double ba_wall_s) {
  std::cout << summary.BriefReport() << "\n";
  std::printf("success: %s %s\n",
              summary.success ? "yes" : "no",
              summary.message.c_str());
  std::printf("parameters %d, residuals %d, redundancy %d\n",
              summary.num_parameters,
              summary.num_residuals,
              summary.redundancy);
  std::printf(
      "wall time of Solve(): %.1f s (solve %.1f s, covariance "
      "%.1f s, total %.1f s)\n",
      ba_wall_s,
      summary.solve_time_s,
      summary.covariance_time_s,
      summary.total_time_s);
  std::printf("iterations %d, passes %d, sigma0 %.3f (%.2f um)\n",
              summary.num_iterations,
              summary.num_passes,
              summary.sigma0,
              summary.sigma0_um);
  std::printf("covariance computed: %s\n",
              summary.covariance_computed ? "yes" : "no");
  for (const std::string& warning : summary.warnings)
    std::printf("warning: %s\n", warning.c_str());
  for (const std::string& degeneracy : summary.degeneracies)
    std::printf("degeneracy: %s\n", degeneracy.c_str());
  std::printf("peak memory: ru_maxrss %.0f MiB, VmHWM %.0f MiB\n",
              MaxRssMib(),
              StatusMib("VmHWM"));
  std::printf("load average at end: %s\n", LoadAverage().c_str());
}

// Simulation, adjustment and report; the exit code.
int Run(const BenchArgs& args) {
  const LoadedBlock loaded = SimulateAndLoad(args);
  auto config =
      aat::BundleAdjustmentConfig::FromCalibrationSet(args.calibration_set);
  if (!config) {
    std::cerr << "unknown calibration set " << args.calibration_set << "\n";
    return 2;
  }
  const aat::BundleAdjuster adjuster(AdjustmentOptions(args), *config);
  aat::BundleAdjustmentResult result;
  const auto ba_start = Clock::now();
  const aat::BundleAdjustmentSummary summary =
      adjuster.Solve(loaded.project, loaded.ties, &result);
  PrintResults(summary, SecondsSince(ba_start));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<BenchArgs> args = ParseArgs(argc, argv);
  if (!args) return 2;
  std::printf("cores (hardware_concurrency): %u\n",
              std::thread::hardware_concurrency());
  std::printf("load average at start: %s\n", LoadAverage().c_str());
  try {
    return Run(*args);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

// SPDX-License-Identifier: BSD-3-Clause
// Monte Carlo of the stated precision (issue 12, "Must show"): simulates the
// Fredrikstad preset under many seeds, adjusts a project of it as `aat
// adjust` would (written, read back with LoadProject) and compares every
// estimate with the simulator's truth: per calibration parameter and for the
// EO positions and angles separately, the RMS of z = (estimate - truth) /
// sigma and the share of |z| <= 2 over all seeds. Honest sigma give RMS
// near 1 and a share near 0.95.
//
//   aat_precision_monte_carlo [--seeds N] [--first-seed S] [--variant V]
//                             [--threads T]
//   V: set9  (cal_both, calibration set 9; the default)
//      drift (cal_both with true per-strip GNSS and attitude drifts and a
//             GNSS/camera time offset; set 9 + strip GNSS and attitude
//             drift + dt free)
//      iso   (the seed's table 8: calibrations of cal5000 with sets 6 and 9
//             and of cal_both with set 9, each held with its covariance in
//             the test block's ISO without GCPs; check points never enter,
//             they are intersected with the adjusted orientation. Prints
//             the mean over seeds of empirical / predicted ICP RMS per axis,
//             the same with the calibration held with sigma only, and the
//             DSO / ISO / AAT-with-2-GCPs table)
//      iso6  (as iso for the 1:5000 flight's set 6 only, on a truth without
//             interior-orientation errors: the model set 6 holds. With the
//             default truth (dy0 = 65.6 um) set 6 is an incomplete model and
//             the prediction cannot cover the unmodelled error)
//
// Not a test: it takes minutes (about 5 s per seed on 2 cores).
#include "adjustment/bundle_adjuster.h"
#include "core/units.h"
#include "evaluation/precision_against_truth.h"
#include "evaluation/sensor_orientation_evaluation.h"
#include "io/project_io.h"
#include "simulation/block_simulator.h"
#include "simulation/presets.h"
#include "simulation/simulation_writer.h"
#include "simulation/truth.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using namespace aat;

namespace {

struct Args {
  int seeds = 30;
  int first_seed = 1;
  std::string variant = "set9";
  int threads = 2;
};

Args ParseArgs(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "missing value after " << a << "\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds") {
      args.seeds = std::stoi(next());
    } else if (a == "--first-seed") {
      args.first_seed = std::stoi(next());
    } else if (a == "--variant") {
      args.variant = next();
    } else if (a == "--threads") {
      args.threads = std::stoi(next());
    } else {
      std::cerr
          << "usage: aat_precision_monte_carlo [--seeds N] "
             "[--first-seed S] [--variant set9|drift|iso|iso6] [--threads T]\n";
      std::exit(2);
    }
  }
  if (args.variant != "set9" && args.variant != "drift" &&
      args.variant != "iso" && args.variant != "iso6") {
    std::cerr << "unknown variant " << args.variant << "\n";
    std::exit(2);
  }
  return args;
}

std::vector<ImageMeasurement> TiesOf(const SimulatedBlock& block,
                                     const Project& project) {
  return SimulatedTieMeasurements(block, project);
}

void PrintRow(const std::string& name, const std::vector<double>& z) {
  const NormalisedErrorStatistics s = StatisticsOf(z);
  const bool ok = s.rms >= 0.8 && s.rms <= 1.2 && s.share_within_2 >= 0.9 &&
                  s.share_within_2 <= 0.98;
  std::printf("| %-26s | %6d | %+6.2f | %5.2f | %5.3f | %s |\n",
              name.c_str(),
              s.count,
              s.mean,
              s.rms,
              s.share_within_2,
              ok ? "ok" : "OUT");
}

// Per calibration source and column: RMS and predicted RMS per axis, and
// their ratio, accumulated over seeds.
struct Column {
  Eigen::Vector3d sum_rms = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_predicted = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ratio = Eigen::Vector3d::Zero();
  int seeds = 0;
  void Add(const CheckPointAccuracy& a) {
    sum_rms += a.rms_m;
    sum_predicted += a.predicted_rms_m;
    if (a.predicted_rms_m.minCoeff() > 0)
      sum_ratio += a.rms_m.cwiseQuotient(a.predicted_rms_m);
    ++seeds;
  }
};

int RunIso(const Args& args) {
  const auto start = std::chrono::steady_clock::now();
  struct Source {
    std::string project, set;
  };
  const bool set6_model = args.variant == "iso6";
  std::vector<Source> sources;
  sources.push_back({"cal5000", "6"});
  if (!set6_model) {
    sources.push_back({"cal5000", "9"});
    sources.push_back({"cal_both", "9"});
  }
  std::map<std::string, std::map<std::string, Column>> table;
  int failed = 0;
  for (int seed = args.first_seed; seed < args.first_seed + args.seeds;
       ++seed) {
    SimulationPreset preset = FredrikstadPreset();
    preset.options.seed = static_cast<uint64_t>(seed);
    if (set6_model) {
      TrueCalibrationOptions& t = preset.options.truth;
      t.dc_mm = t.dx0_mm = t.dy0_mm = 0.0;
    }
    const SimulatedBlock block = SimulateBlock(preset.options);
    const fs::path dir = fs::temp_directory_path() /
                         ("aat_precision_mc_iso_" + std::to_string(::getpid()) +
                          "_" + std::to_string(seed));
    std::map<std::string, Project> projects;
    for (const SimulatedProjectSpec& spec : preset.projects) {
      if (spec.name == "cal10000") continue;
      WriteSimulatedProject(block, spec, (dir / spec.name).string());
      projects[spec.name] =
          LoadProject((dir / spec.name / "project.yaml").string());
    }
    fs::remove_all(dir);
    BundleAdjustmentOptions options;
    options.num_threads = args.threads;
    const EvaluationOptions evaluation;
    bool ok = true;
    for (const Source& source : sources) {
      const Project& cal = projects.at(source.project);
      BundleAdjustmentResult cal_result;
      const BundleAdjustmentSummary cal_summary =
          BundleAdjuster(
              options, *BundleAdjustmentConfig::FromCalibrationSet(source.set))
              .Solve(cal, TiesOf(block, cal), &cal_result);
      if (!cal_summary.success) {
        ok = false;
        break;
      }
      std::map<std::string, double> sigma_of;
      for (const CalibrationParameterEstimate& c : cal_summary.calibration)
        sigma_of[c.name] = c.sigma;
      const std::vector<std::string>& names =
          cal_summary.calibration_correlation_names;
      Eigen::VectorXd sigma(static_cast<int>(names.size()));
      for (size_t i = 0; i < names.size(); ++i)
        sigma[i] = sigma_of.at(names[i]);

      Project test = projects.at("test5000");
      test.calibration = cal_result.calibration;
      const std::vector<ImageMeasurement> ties = TiesOf(block, test);
      const std::string key = source.project + " set " + source.set;
      table[key]["DSO"].Add(EvaluateCheckPoints(
          test, DirectSensorOrientation(test, test.calibration), evaluation));
      auto adjust = [&](const BundleAdjustmentConfig& config,
                        const std::string& column) {
        BundleAdjustmentResult result;
        const BundleAdjustmentSummary summary =
            BundleAdjuster(options, config).Solve(test, ties, &result);
        if (!summary.success) {
          ok = false;
          return;
        }
        table[key][column].Add(
            EvaluateAdjustedCheckPoints(test, result, evaluation));
      };
      BundleAdjustmentConfig held;  // set 0, then held with the covariance
      HoldCalibrationWithCovariance(
          names, sigma, cal_summary.calibration_correlation, &held);
      BundleAdjustmentConfig iso = held;
      iso.control_points = std::set<std::string>();
      adjust(iso, "ISO (no GCPs)");
      adjust(held, "AAT with 2 GCPs");
      if (source.project == "cal5000" && source.set == "9") {
        BundleAdjustmentConfig sigma_only;
        TieCalibrationToPrior(sigma_of, &sigma_only);
        sigma_only.control_points = std::set<std::string>();
        adjust(sigma_only, "ISO, sigma only");
      }
    }
    if (!ok) ++failed;
    std::fprintf(stderr, "seed %d done\n", seed);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf(
      "Fredrikstad test block 1:5000 (49 ICPs), seeds %d..%d (%d "
      "failed), %.0f s%s\n\n",
      args.first_seed,
      args.first_seed + args.seeds - 1,
      failed,
      seconds,
      set6_model ? "; truth without interior-orientation errors" : "");
  std::printf(
      "Mean over seeds; ratio = empirical / predicted ICP RMS "
      "(bound [0.8, 1.25]); RMS in m.\n\n");
  std::printf(
      "| calibration | orientation | seeds | RMS X | RMS Y | RMS Z | "
      "pred. X | pred. Y | pred. Z | ratio X | ratio Y | ratio Z |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [source, columns] : table) {
    for (const char* name :
         {"DSO", "ISO (no GCPs)", "ISO, sigma only", "AAT with 2 GCPs"}) {
      const auto it = columns.find(name);
      if (it == columns.end()) continue;
      const Column& c = it->second;
      const Eigen::Vector3d rms = c.sum_rms / c.seeds;
      std::printf("| %s | %s | %d | %.3f | %.3f | %.3f |",
                  source.c_str(),
                  name,
                  c.seeds,
                  rms.x(),
                  rms.y(),
                  rms.z());
      if (std::string(name) == "DSO") {
        std::printf(" - | - | - | - | - | - |\n");
        continue;
      }
      const Eigen::Vector3d predicted = c.sum_predicted / c.seeds;
      const Eigen::Vector3d ratio = c.sum_ratio / c.seeds;
      std::printf(" %.3f | %.3f | %.3f | %.2f | %.2f | %.2f |\n",
                  predicted.x(),
                  predicted.y(),
                  predicted.z(),
                  ratio.x(),
                  ratio.y(),
                  ratio.z());
    }
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = ParseArgs(argc, argv);
  if (args.variant == "iso" || args.variant == "iso6") return RunIso(args);
  const auto start = std::chrono::steady_clock::now();
  NormalisedErrors pooled;
  int failed = 0;
  int degenerate = 0;  // seeds with a degeneracy reported
  for (int seed = args.first_seed; seed < args.first_seed + args.seeds;
       ++seed) {
    SimulationPreset preset = FredrikstadPreset();
    preset.options.seed = static_cast<uint64_t>(seed);
    BundleAdjustmentConfig config =
        *BundleAdjustmentConfig::FromCalibrationSet("9");
    if (args.variant == "drift") {
      TrueCalibrationOptions& t = preset.options.truth;
      // Drifts only: per-strip shifts are not separable from the block-wide
      // GNSS shift and boresight (the adjustment reports that rank defect).
      t.strip_gnss_drift_sigma_m_per_s = 0.0005;
      t.strip_attitude_drift_sigma_rad_per_s = MgonToRad(0.05);
      t.time_offset_s = 0.002;
      config.strip_gnss_drift.mode = ParameterMode::FREE;
      config.strip_attitude_drift.mode = ParameterMode::FREE;
      config.time_offset.mode = ParameterMode::FREE;
    }
    const SimulatedBlock block = SimulateBlock(preset.options);
    const fs::path dir = fs::temp_directory_path() /
                         ("aat_precision_mc_" + std::to_string(::getpid()) +
                          "_" + std::to_string(seed));
    const SimulatedProjectSpec* spec = nullptr;
    for (const SimulatedProjectSpec& s : preset.projects) {
      if (s.name == "cal_both") spec = &s;
    }
    WriteSimulatedProject(block, *spec, dir.string());
    const Project project = LoadProject((dir / "project.yaml").string());
    const SystemCalibration truth = ReadCalibrationYaml(
        (dir / "truth" / "calibration.yaml").string(), project);
    std::map<ImageId, ExteriorOrientation> true_eo;
    for (const SimulatedExposure& e : block.exposures) {
      const Image* image = project.FindImage(e.image.name);
      if (image != nullptr) true_eo[image->image_id] = e.true_eo;
    }
    BundleAdjustmentOptions options;
    options.num_threads = args.threads;
    BundleAdjuster adjuster(options, config);
    BundleAdjustmentResult result;
    const BundleAdjustmentSummary summary =
        adjuster.Solve(project, TiesOf(block, project), &result);
    fs::remove_all(dir);
    if (!summary.success) {
      std::cerr << "seed " << seed << ": " << summary.message << "\n";
      ++failed;
      continue;
    }
    if (!summary.degeneracies.empty()) {
      ++degenerate;
      std::cerr << "seed " << seed
                << ": degenerate: " << summary.degeneracies.front() << "\n";
    }
    const NormalisedErrors errors =
        NormalisedErrorsAgainstTruth(result, summary, true_eo, truth);
    pooled.Append(errors);
    std::fprintf(stderr,
                 "seed %d: sigma0 %.3f, %zu images\n",
                 seed,
                 summary.sigma0,
                 result.images.size());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf(
      "Fredrikstad cal_both, variant %s, seeds %d..%d (%d failed, %d "
      "with a degeneracy reported), %.0f s\n\n",
      args.variant.c_str(),
      args.first_seed,
      args.first_seed + args.seeds - 1,
      failed,
      degenerate,
      seconds);
  std::printf(
      "z = (estimate - truth) / sigma; bounds: RMS in [0.8, 1.2], "
      "share |z| <= 2 in [0.90, 0.98]\n\n");
  std::printf("| %-26s | %6s | %6s | %5s | %5s | %s |\n",
              "parameter",
              "n",
              "mean",
              "RMS",
              "<=2",
              "");
  std::printf("|%s|%s|%s|%s|%s|%s|\n",
              std::string(28, '-').c_str(),
              std::string(8, '-').c_str(),
              std::string(8, '-').c_str(),
              std::string(7, '-').c_str(),
              std::string(7, '-').c_str(),
              std::string(4, '-').c_str());
  const char* const pos[3] = {"EO X0", "EO Y0", "EO Z0"};
  const char* const ang[3] = {"EO omega", "EO phi", "EO kappa"};
  for (int i = 0; i < 3; ++i) PrintRow(pos[i], pooled.position[i]);
  for (int i = 0; i < 3; ++i) PrintRow(ang[i], pooled.angle[i]);
  // Strip parameters pooled per kind (one value per strip and seed).
  std::map<std::string, std::vector<double>> strip_kinds;
  for (const auto& [name, z] : pooled.calibration) {
    if (name.rfind("strip", 0) == 0) {
      std::vector<double>& v =
          strip_kinds["strips: " + name.substr(name.find('.') + 1)];
      v.insert(v.end(), z.begin(), z.end());
    } else {
      PrintRow(name, z);
    }
  }
  for (const auto& [name, z] : strip_kinds) PrintRow(name, z);
  return failed == 0 ? 0 : 1;
}

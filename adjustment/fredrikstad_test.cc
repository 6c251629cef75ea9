// SPDX-License-Identifier: BSD-3-Clause
// Acceptance tests of the integrated adjustment (issue 4, "Must show") on the
// simulator's `fredrikstad` preset (simulation/presets.h): the projects are
// simulated with the preset's fixed seed, written with the simulation writer
// and read back with io's LoadProject, as `aat adjust` would.
#include "adjustment/bundle_adjuster.h"
#include "core/units.h"
#include "io/csv.h"
#include "io/project_io.h"
#include "simulation/block_simulator.h"
#include "simulation/presets.h"
#include "simulation/simulation_writer.h"
#include "tests/test_utils.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>

namespace aat {
namespace {

// The project's tie points (`tie_points` in project.yaml), else
// tie_measurements.csv beside project.yaml (docs/project-file.md, "Simulated
// tie points"); tie point "T000123" gets id 123.
std::vector<ImageMeasurement> ReadTies(const Project& project) {
  if (!project.tie_measurements.empty()) return project.tie_measurements;
  const CsvTable table =
      CsvTable::Read(project.base_dir + "/tie_measurements.csv",
                     {"image", "point", "col", "row"});
  std::vector<ImageMeasurement> ties;
  for (size_t r = 0; r < table.NumRows(); ++r) {
    const Image* image = project.FindImage(table.GetString(r, "image"));
    EXPECT_NE(image, nullptr);
    ImageMeasurement m;
    m.image_id = image->image_id;
    m.point_id = std::stoull(table.GetString(r, "point").substr(1));
    m.xy_mm = project.CameraOf(*image).ImageFromPixel(
        Eigen::Vector2d(table.GetDouble(r, "col"), table.GetDouble(r, "row")));
    ties.push_back(m);
  }
  return ties;
}

struct Simulated {
  SimulatedBlock block;
  std::unique_ptr<testing::TempDir> dir;
  std::map<std::string, Project> projects;
  std::map<std::string, std::vector<ImageMeasurement>> ties;
};

const Simulated& Fredrikstad() {
  static const Simulated* simulated = [] {
    auto* s = new Simulated;
    const SimulationPreset preset = FredrikstadPreset();
    s->block = SimulateBlock(preset.options);
    s->dir = std::make_unique<testing::TempDir>();
    for (const SimulatedProjectSpec& spec : preset.projects) {
      if (spec.name != "cal_both" && spec.name != "cal5000") continue;
      const std::string folder = *s->dir / spec.name;
      WriteSimulatedProject(s->block, spec, folder);
      s->projects[spec.name] = LoadProject(folder + "/project.yaml");
      s->ties[spec.name] = ReadTies(s->projects[spec.name]);
    }
    return s;
  }();
  return *simulated;
}

const CalibrationParameterEstimate* Find(const BundleAdjustmentSummary& summary,
                                         const std::string& name) {
  for (const CalibrationParameterEstimate& c : summary.calibration) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

BundleAdjustmentOptions Options() {
  BundleAdjustmentOptions options;
  options.num_threads = 2;
  return options;
}

TEST(Fredrikstad, BothCalibrationFlightsSetNine) {
  const Simulated& sim = Fredrikstad();
  const Project& project = sim.projects.at("cal_both");
  const BundleAdjuster adjuster(
      Options(), *BundleAdjustmentConfig::FromCalibrationSet("9"));
  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      adjuster.Solve(project, sim.ties.at("cal_both"), &result);
  std::cout << summary.BriefReport();
  ASSERT_TRUE(summary.success) << summary.message;
  ASSERT_TRUE(summary.covariance_computed);

  const SystemCalibration& truth = sim.block.true_calibration;
  const auto interior = truth.InteriorCorrection(1);
  const std::map<std::string, double> expected = {
      {"boresight_roll", truth.boresight_rpy_rad.x()},
      {"boresight_pitch", truth.boresight_rpy_rad.y()},
      {"boresight_yaw", truth.boresight_rpy_rad.z()},
      {"gnss_shift_x", truth.gnss_shift_m.x()},
      {"gnss_shift_y", truth.gnss_shift_m.y()},
      {"gnss_shift_z", truth.gnss_shift_m.z()},
      {"dc", interior[kParamC]},
      {"dx0", interior[kParamX0]},
      {"dy0", interior[kParamY0]}};
  for (const auto& [name, value] : expected) {
    const CalibrationParameterEstimate* c = Find(summary, name);
    ASSERT_NE(c, nullptr) << name;
    ASSERT_GT(c->sigma, 0.0) << name;
    const double error =
        c->unit == "rad" ? WrapAngle(c->value - value) : c->value - value;
    EXPECT_LT(std::abs(error), 3.0 * c->sigma)
        << name << ": estimate " << c->value << " truth " << value << " sigma "
        << c->sigma;
  }
  // The seed's table 5: boresight sigma 0.5-1.2 mgon on its real flights;
  // this block gives 0.4-0.7 mgon. Both sides: a sigma off by a factor 2 in
  // either direction leaves [0.3, 1.2] (that sigma equal the scatter is shown
  // over many seeds by evaluation/precision_monte_carlo_test and
  // bench/precision_monte_carlo).
  for (const char* name :
       {"boresight_roll", "boresight_pitch", "boresight_yaw"}) {
    EXPECT_GE(RadToMgon(Find(summary, name)->sigma), 0.3) << name;
    EXPECT_LE(RadToMgon(Find(summary, name)->sigma), 1.2) << name;
  }
  // sigma0 within 10 % of the simulated 6 um.
  EXPECT_NEAR(summary.sigma0_um, 6.0, 0.6);
}

TEST(Fredrikstad, SingleFlyingHeightDcVersusGnssShiftZNotSeparable) {
  const Simulated& sim = Fredrikstad();
  const BundleAdjuster adjuster(
      Options(), *BundleAdjustmentConfig::FromCalibrationSet("9"));
  const BundleAdjustmentSummary summary = adjuster.Solve(
      sim.projects.at("cal5000"), sim.ties.at("cal5000"), nullptr);
  std::cout << summary.BriefReport();
  bool reported = false;
  for (const std::string& d : summary.degeneracies) {
    reported |= d.find("dc") != std::string::npos &&
                d.find("gnss_shift_z") != std::string::npos;
  }
  EXPECT_TRUE(reported) << summary.BriefReport();
}

// RMS (3D, m) of the adjusted check points against their true coordinates.
double CheckPointRms(const Simulated& sim,
                     const BundleAdjustmentResult& result) {
  std::map<std::string, Eigen::Vector3d> truth;
  for (const SimulatedPoint& p : sim.block.points) {
    if (p.kind == SimulatedPointKind::GROUND) truth[p.name] = p.true_in_mapping;
  }
  double sum = 0.0;
  int n = 0;
  for (const AdjustedPoint& p : result.points) {
    if (p.kind != AdjustedPointKind::CHECK_AS_TIE) continue;
    sum += (p.position_in_mapping - truth.at(p.name)).squaredNorm();
    ++n;
  }
  EXPECT_GT(n, 20);
  return std::sqrt(sum / std::max(1, n));
}

TEST(Fredrikstad, BlundersFlaggedAndCheckPointsUnaffected) {
  const Simulated& sim = Fredrikstad();
  Project project = sim.projects.at("cal_both");
  std::vector<ImageMeasurement> ties = sim.ties.at("cal_both");

  // 12 control points, the other ground points are check points that enter
  // as tie points only.
  BundleAdjustmentConfig config =
      *BundleAdjustmentConfig::FromCalibrationSet("9");
  std::set<std::string> control;
  for (size_t i = 0; i < project.ground_points.size(); i += 4) {
    control.insert(project.ground_points[i].name);
  }
  config.control_points = control;
  config.non_control_points_as_tie_points = true;
  const BundleAdjuster adjuster(Options(), config);

  BundleAdjustmentResult clean_result;
  const BundleAdjustmentSummary clean =
      adjuster.Solve(project, ties, &clean_result);
  ASSERT_TRUE(clean.success) << clean.message;
  const double clean_rms = CheckPointRms(sim, clean_result);

  // Gross errors: 2 % of the tie observations (10-100 sigma, random
  // direction), one GCP moved by 1 m, one GNSS epoch by 2 m.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> size(10.0, 100.0), angle(0.0, 2 * kPi);
  std::set<std::pair<ImageId, PointId>> planted_ties;
  std::map<std::pair<ImageId, PointId>, double> planted_size;
  const double sigma_mm = project.stochastic.image_sigma_mm;
  for (size_t k = 25; k < ties.size(); k += 50) {
    const double e = size(rng) * sigma_mm, a = angle(rng);
    ties[k].xy_mm += e * Eigen::Vector2d(std::cos(a), std::sin(a));
    planted_ties.insert({ties[k].image_id, ties[k].point_id});
    planted_size[{ties[k].image_id, ties[k].point_id}] = e / sigma_mm;
  }
  GroundPoint& moved_gcp = project.ground_points[8];  // a control point
  ASSERT_TRUE(control.count(moved_gcp.name));
  moved_gcp.position_in_mapping.x() += 1.0;
  Image& bad_epoch = project.images[40];
  bad_epoch.gnss_imu.position_in_mapping.z() += 2.0;

  BundleAdjustmentResult result;
  const BundleAdjustmentSummary summary =
      adjuster.Solve(project, ties, &result);
  std::cout << summary.BriefReport();
  ASSERT_TRUE(summary.success) << summary.message;

  std::set<std::pair<ImageId, PointId>> caught;
  std::map<std::string, ImageId> image_ids;
  for (const Image& image : project.images)
    image_ids[image.name] = image.image_id;
  int ties_caught = 0, tie_false_alarms = 0, clean_flagged = 0;
  bool gcp_caught = false, gnss_caught = false;
  for (const RejectedObservation& r : summary.rejected) {
    switch (r.group) {
      case ObservationGroup::TIE_IMAGE: {
        if (r.point.rfind("tie ", 0) != 0) break;  // a check point's ray
        const PointId id = std::stoull(r.point.substr(4));
        if (planted_ties.count({image_ids.at(r.image), id})) {
          ++ties_caught;
          caught.insert({image_ids.at(r.image), id});
        } else {
          ++tie_false_alarms;
        }
        break;
      }
      case ObservationGroup::GCP:
        if (r.point == moved_gcp.name) {
          gcp_caught = true;
        } else {
          ++clean_flagged;
        }
        break;
      case ObservationGroup::GNSS:
        if (r.image == bad_epoch.name) {
          gnss_caught = true;
        } else {
          ++clean_flagged;
        }
        break;
      case ObservationGroup::IMU:
        ++clean_flagged;
        break;
      default:
        break;
    }
  }
  const int num_clean =
      static_cast<int>(control.size() + 2 * project.images.size()) - 2;
  std::cout << "planted tie blunders " << planted_ties.size() << ", caught "
            << ties_caught << ", tie false alarms " << tie_false_alarms
            << ", clean GCP/GNSS/IMU flagged " << clean_flagged << " of "
            << num_clean << ", ICP RMS clean " << clean_rms << " m\n";
  std::map<PointId, int> rays;
  for (const ImageMeasurement& m : ties) ++rays[m.point_id];
  for (const auto& [key, e] : planted_size) {
    if (!caught.count(key)) {
      int active_rays = -1;
      for (const AdjustedPoint& p : result.points) {
        if (p.kind == AdjustedPointKind::TIE && p.point_id == key.second) {
          active_rays = p.num_rays;
        }
      }
      std::cout << "missed: image " << key.first << " point " << key.second
                << " error " << e << " sigma, rays " << rays[key.second]
                << ", active rays after adjustment " << active_rays << "\n";
    }
  }
  EXPECT_TRUE(gcp_caught);
  EXPECT_TRUE(gnss_caught);
  EXPECT_EQ(ties_caught, static_cast<int>(planted_ties.size()));
  EXPECT_LE(clean_flagged, 0.01 * num_clean);
  const double rms = CheckPointRms(sim, result);
  std::cout << "ICP RMS with blunders " << rms << " m\n";
  EXPECT_LT(std::abs(rms - clean_rms), 0.1 * clean_rms);
}

}  // namespace
}  // namespace aat

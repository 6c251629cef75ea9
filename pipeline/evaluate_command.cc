// SPDX-License-Identifier: BSD-3-Clause
// `aat evaluate`: direct versus integrated sensor orientation of a block under
// a system calibration (DESIGN.md section 4, seed tables 4-8), written as
// report.json and report.html (pipeline/run_evaluation.h). The flags become
// an EvaluationRequest here and nowhere else.
#include "pipeline/commands.h"
#include "pipeline/run_evaluation.h"

#include <iostream>
#include <memory>
#include <string>

namespace aat {
namespace {

struct EvaluateArgs {
  EvaluationRequest request;
  std::string out_dir;
  bool no_html = false;
};

}  // namespace

void AddEvaluateCommand(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "evaluate",
      "Direct vs integrated sensor orientation at check points, stereo-model "
      "y-parallaxes, calibration vs truth (report.json, report.html)");
  auto args = std::make_shared<EvaluateArgs>();
  EvaluationRequest& request = args->request;
  cmd->add_option("project", request.project_path, "project.yaml")->required();
  cmd->add_option("--calibration",
                  request.calibration_path,
                  "System calibration YAML (e.g. from `aat adjust` on "
                  "calibration flights); default: the project's");
  cmd->add_option("--out", args->out_dir, "Output folder")->required();
  cmd->add_option("--iso-calibration",
                  request.iso_calibration,
                  "ISO: 0 holds the calibration, 6 or 9 re-estimates that set")
      ->check(CLI::IsMember({"0", "6", "9"}));
  cmd->add_option("--control",
                  request.control,
                  "Control points of the 'AAT with n GCPs' column: all "
                  "(default), none (no such column) or comma-separated "
                  "names; the ISO column never uses any (the seed's table 8)");
  cmd->add_flag("--strict",
                request.strict,
                "Degenerate calibration parameters or a plausibility warning "
                "(evaluation/plausibility.h) are an error; the report is "
                "kept");
  cmd->add_flag("--no-html", args->no_html, "Write report.json only");
  cmd->callback([args]() {
    args->request.write_html = !args->no_html;
    EvaluateProject(args->request, args->out_dir, std::cout, std::cerr);
  });
}

}  // namespace aat

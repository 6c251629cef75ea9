// SPDX-License-Identifier: BSD-3-Clause
// The `aat` command-line tool: one executable, one subcommand per stage.
#include "pipeline/commands.h"

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <exception>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;

  CLI::App app{
      "aat: automatic aerial triangulation with GNSS/IMU (integrated sensor "
      "orientation)"};
  app.require_subcommand(1);
  std::string log_level = "warning";
  app.add_option(
         "--log-level", log_level, "Log level: error, warning, info, debug")
      ->check(CLI::IsMember({"error", "warning", "info", "debug"}));
  app.parse_complete_callback([&log_level]() {
    if (log_level == "error") {
      FLAGS_minloglevel = google::GLOG_ERROR;
    } else if (log_level == "warning") {
      FLAGS_minloglevel = google::GLOG_WARNING;
    } else {
      FLAGS_minloglevel = google::GLOG_INFO;
      if (log_level == "debug") FLAGS_v = 2;
    }
  });

  aat::AddGeorefCommand(&app);
  aat::AddEvaluateCommand(&app);
  aat::AddAdjustCommand(&app);
  aat::AddSimulateCommand(&app);
  aat::AddExtractCommand(&app);
  aat::AddPairsCommand(&app);
  aat::AddMatchCommand(&app);
  aat::AddTracksCommand(&app);
  aat::AddRunCommand(&app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "aat: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}

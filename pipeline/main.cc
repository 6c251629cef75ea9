// SPDX-License-Identifier: BSD-3-Clause
// The `aat` command-line tool: one executable, one subcommand per stage.
#include "pipeline/commands.h"

#ifdef AAT_WITH_MPI
#include "core/distributed.h"
#include "matching/remote_stages.h"
#include "pipeline/mpi_cluster.h"
#endif

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include <exception>
#include <iostream>
#include <memory>
#include <string>

namespace {

int RunCommandLine(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
#ifdef AAT_WITH_MPI
  // Under mpirun (docs/cluster.md): rank 0 runs the command with the other
  // ranks as the workers of its extract and match stages; they serve until
  // rank 0 is done.
  if (aat::LaunchedByMpi()) {
    std::unique_ptr<aat::MpiCluster> cluster;
    try {
      cluster = std::make_unique<aat::MpiCluster>(&argc, &argv);
    } catch (const std::exception& e) {
      std::cerr << "aat: error: " << e.what() << std::endl;
      return 1;
    }
    if (cluster->rank() != 0) {
      aat::TaskRegistry registry;
      aat::AddWorkspaceTasks(&registry);
      try {
        cluster->Serve(registry);
      } catch (const std::exception& e) {
        std::cerr << "aat: worker " << cluster->rank()
                  << ": error: " << e.what() << std::endl;
        return 1;
      }
      return 0;
    }
    aat::SetClusterWorkers(cluster->channel());
    const int code = RunCommandLine(argc, argv);
    aat::SetClusterWorkers(nullptr);
    return code;
  }
#endif
  return RunCommandLine(argc, argv);
}

namespace {

int RunCommandLine(int argc, char** argv) {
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

}  // namespace

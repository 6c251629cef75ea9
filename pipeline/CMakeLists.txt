# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_pipeline
  SRCS
    commands.h georef_command.cc
    evaluate_command.cc
    adjustment_output.h adjustment_output.cc
    adjust_command.cc adjust_project.h adjust_project.cc
    calibration_groups.h calibration_groups.cc
    simulate_command.cc simulate_project.h simulate_project.cc
    extract_command.cc pairs_command.cc match_command.cc tracks_command.cc
    stage_commands.h stage_commands.cc
    prior_check.h prior_check.cc
    initial_orientation.h initial_orientation.cc
    colmap_mapper.h colmap_mapper.cc
    plausibility_output.h plausibility_output.cc
    terrain_probe.h terrain_probe.cc
    retrack.h retrack.cc
    run_command.cc run_pipeline.h run_pipeline.cc run_evaluation.h run_evaluation.cc
    geopackage.h geopackage.cc
    run_stages.h tie_point_stages.cc run_summary.h run_summary.cc
    stage_runner.h stage_runner.cc
  DEPS
    aat_core
    aat_io
    aat_adjustment
    aat_evaluation
    aat_matching
    aat_orientation
    aat_simulation
    CLI11::CLI11
)

# `aat evaluate` runs scripts/make_report.py for report.html.
target_compile_definitions(aat_pipeline PRIVATE
  AAT_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")

add_executable(aat main.cc)
target_compile_options(aat PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat PRIVATE aat_pipeline)
if(MPI_CXX_FOUND)
  target_sources(aat PRIVATE mpi_cluster.h mpi_cluster.cc)
  target_compile_options(aat PRIVATE ${AAT_WARNING_FLAGS})
  target_link_libraries(aat PRIVATE MPI::MPI_CXX)
  target_compile_definitions(aat PRIVATE AAT_WITH_MPI)
endif()

aat_add_test(NAME pipeline/retrack_test SRCS retrack_test.cc DEPS aat_pipeline)
aat_add_test(NAME pipeline/initial_orientation_test SRCS initial_orientation_test.cc DEPS aat_pipeline)
aat_add_test(NAME pipeline/calibration_groups_test SRCS calibration_groups_test.cc DEPS aat_pipeline)
aat_add_test(NAME pipeline/stage_runner_test SRCS stage_runner_test.cc DEPS aat_pipeline)
aat_add_test(NAME pipeline/adjustment_output_test SRCS adjustment_output_test.cc DEPS aat_pipeline)
aat_add_test(NAME pipeline/stage_commands_test SRCS stage_commands_test.cc DEPS aat_pipeline)
aat_add_test(NAME pipeline/geopackage_test SRCS geopackage_test.cc DEPS aat_pipeline)

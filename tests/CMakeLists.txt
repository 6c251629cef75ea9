# SPDX-License-Identifier: BSD-3-Clause
# aat_testing is defined in the top-level CMakeLists (before the modules) so
# that every module's tests can link it. End-to-end tests of the `aat` CLI
# live in integration/; they run the built executable (env AAT_EXE).
aat_add_test(NAME integration/georef_cli_test
             SRCS integration/georef_cli_test.cc DEPS aat_io)
if(TARGET integration_georef_cli_test)
  add_dependencies(integration_georef_cli_test aat)
endif()
aat_add_test(NAME integration/georef_handmade_test
             SRCS integration/georef_handmade_test.cc DEPS aat_io)
if(TARGET integration_georef_handmade_test)
  add_dependencies(integration_georef_handmade_test aat)
endif()
aat_add_test(NAME integration/run_pipeline_test
             SRCS integration/run_pipeline_test.cc integration/handmade_block.cc DEPS aat_io aat_matching aat_simulation
             TIMEOUT 900)
if(TARGET integration_run_pipeline_test)
  add_dependencies(integration_run_pipeline_test aat)
endif()
aat_add_test(NAME integration/fault_test
             SRCS integration/fault_test.cc integration/handmade_block.cc
             DEPS aat_io aat_matching SQLite::SQLite3
             TIMEOUT 900)
if(TARGET integration_fault_test)
  add_dependencies(integration_fault_test aat)
endif()
aat_add_test(NAME integration/brighton_beach_test
             SRCS integration/brighton_beach_test.cc DEPS aat_io aat_matching
             TIMEOUT 600)
if(TARGET integration_brighton_beach_test)
  add_dependencies(integration_brighton_beach_test aat)
endif()
aat_add_test(NAME integration/plausibility_cli_test
             SRCS integration/plausibility_cli_test.cc DEPS aat_io)
if(TARGET integration_plausibility_cli_test)
  add_dependencies(integration_plausibility_cli_test aat)
endif()
aat_add_test(NAME integration/report_test
             SRCS integration/report_test.cc DEPS aat_io yaml-cpp)
if(TARGET integration_report_test)
  add_dependencies(integration_report_test aat)
endif()
# The real folders of ../shared/data against COLMAP's reconstructions made
# by scripts/colmap_reference.sh (issue 13); skipped without the data.
aat_add_test(NAME integration/real_folders_test
             SRCS integration/real_folders_test.cc
             DEPS aat_io aat_matching aat_orientation yaml-cpp
             TIMEOUT 1200)
if(TARGET integration_real_folders_test)
  add_dependencies(integration_real_folders_test aat)
  target_compile_definitions(integration_real_folders_test PRIVATE
    AAT_COLMAP_REFERENCE_DEFAULT="${CMAKE_BINARY_DIR}/colmap_reference")
endif()
# `mpirun -n 2/3 aat run` against one process (issue 16, docs/cluster.md);
# only where aat is built with MPI.
if(MPI_CXX_FOUND)
  aat_add_test(NAME integration/mpi_run_test
               SRCS integration/mpi_run_test.cc integration/handmade_block.cc
               DEPS aat_io aat_matching aat_simulation)
  if(TARGET integration_mpi_run_test)
    add_dependencies(integration_mpi_run_test aat)
    set_property(TEST integration/mpi_run_test APPEND PROPERTY
      ENVIRONMENT "AAT_MPIEXEC=${MPIEXEC_EXECUTABLE}")
  endif()
endif()

# SPDX-License-Identifier: BSD-3-Clause
# Block simulator with ground truth (aat simulate) and the image renderer.

aat_add_library(NAME aat_simulation
  SRCS
    block_simulator.h block_simulator.cc
    presets.h presets.cc
    random.h random.cc
    simulation_writer.h simulation_writer.cc
    renderer.h renderer.cc
    terrain.h terrain.cc
    texture.h texture.cc
    truth.h truth.cc
  DEPS
    aat_core
    aat_io
    aat_matching
    ${OpenCV_LIBS}
    Threads::Threads
)
# The shipped ground texture (simulation/data/README.md) is read from the
# source tree.
set_source_files_properties(texture.cc PROPERTIES COMPILE_DEFINITIONS
  AAT_SIMULATION_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

aat_add_test(NAME simulation/renderer_test SRCS renderer_test.cc DEPS aat_simulation)

# Block simulator (issue 3, preset fredrikstad).
aat_add_test(NAME simulation/block_simulator_test SRCS block_simulator_test.cc DEPS aat_simulation)
aat_add_test(NAME simulation/simulation_writer_test SRCS simulation_writer_test.cc DEPS aat_simulation aat_io)
aat_add_test(NAME simulation/simulate_cli_test SRCS simulate_cli_test.cc DEPS aat_simulation aat_io)

# Rendered presets (issue 3 item 2): images, project, GCPs where the truth
# says (renders rendered-small, about 20 s on 2 cores).
aat_add_test(NAME simulation/rendered_preset_test SRCS rendered_preset_test.cc DEPS aat_simulation aat_io TIMEOUT 300)
aat_add_test(NAME simulation/truth_test SRCS truth_test.cc DEPS aat_simulation aat_io)

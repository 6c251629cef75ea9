# SPDX-License-Identifier: BSD-3-Clause
aat_add_library(NAME aat_pipeline
  SRCS
    commands.h georef_command.cc
  DEPS
    aat_core
    aat_io
    CLI11::CLI11
)

add_executable(aat main.cc)
target_compile_options(aat PRIVATE ${AAT_WARNING_FLAGS})
target_link_libraries(aat PRIVATE aat_pipeline)
